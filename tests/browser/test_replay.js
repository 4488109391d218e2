// The replay page of a real run in headless chromium (docs/viewer.md's test hooks): it loads from
// file:// with no console error and no failed request; the drawn end-effector position at three
// times is log.csv's p to 1e-6 m; a click on the time slider moves every plot's cursor; the
// screenshot (kept in WORK_DIR) is not blank. Prints the page load and frame times.
//   node test_replay.js FFMPC SOURCE_DIR WORK_DIR
'use strict';

const assert = require('node:assert/strict');
const fs = require('node:fs');
const path = require('node:path');
const harness = require('./harness');

const [ffmpcBinary, sourceDir, workDir] = process.argv.slice(2);
const tolerance = 1e-6;  // m, the drawn position against log.csv's
const frameTimeWindowMs = 3000;

function readLog(file) {
  const [header, ...rows] = fs.readFileSync(file, 'utf8').trim().split('\n');
  const columns = header.split(',');
  const at = (name) => {
    const i = columns.indexOf(name);
    assert.notEqual(i, -1, `${file}: no column ${name}`);
    return i;
  };
  const [t, x, y, z] = ['t', 'p_x', 'p_y', 'p_z'].map(at);
  return rows.map((row) => {
    const v = row.split(',').map(Number);
    return { t: v[t], p: [v[x], v[y], v[z]] };
  });
}

// The row whose time is nearest to t.
function rowNear(log, t) {
  return log.reduce((best, row) => (Math.abs(row.t - t) < Math.abs(best.t - t) ? row : best));
}

// Resolves once the page has rendered `count` more frames.
async function nextFrames(page, count = 2) {
  const from = await page.evaluate(() => window.ffmpc.frames);
  await page.waitForFunction((target) => window.ffmpc.frames >= target, from + count,
                             { timeout: 10000 });
}

async function drawnEndEffector(page) {
  return page.evaluate(() => {
    const marker = window.ffmpc.scene.getObjectByName('end_effector');
    if (!marker) return null;
    const p = marker.getWorldPosition(new window.ffmpc.THREE.Vector3());
    return { time: window.ffmpc.time, p: [p.x, p.y, p.z] };
  });
}

async function checkEndEffector(page, log) {
  for (const target of [1.0, 2.0, 3.5]) {
    const row = rowNear(log, target);
    await page.evaluate((t) => window.ffmpc.setTime(t), row.t);
    await nextFrames(page);
    const drawn = await drawnEndEffector(page);
    assert.ok(drawn, 'the scene has no object named "end_effector"');
    assert.equal(drawn.time, row.t, `ffmpc.time after setTime(${row.t})`);
    const error = Math.max(...drawn.p.map((v, i) => Math.abs(v - row.p[i])));
    assert.ok(error <= tolerance,
              `at t = ${row.t} s the end effector is drawn at [${drawn.p}], log.csv has ` +
              `[${row.p}] (${error.toExponential(2)} m apart, tolerance ${tolerance} m)`);
    console.log(`end effector at t = ${row.t} s: ${error.toExponential(2)} m from log.csv`);
  }
}

async function cursors(page) {
  return page.$$eval('canvas.plot', (plots) =>
    plots.map((plot) => Number(plot.getAttribute('data-cursor-time'))));
}

// Clicks the slider at two places (real mouse events, so the browser fires the input event):
// each time the replay moves to the slider's time (within a log sample: a page may show the
// sample at or before it) and every plot's cursor moves there.
async function checkSlider(page, log) {
  const sample = log[1].t - log[0].t;
  const slider = page.locator('#time-slider');
  const box = await slider.boundingBox();
  assert.ok(box, 'no visible #time-slider');
  assert.ok((await cursors(page)).length > 0, 'the page has no canvas.plot');
  for (const fraction of [0.25, 0.75]) {
    const before = await cursors(page);
    await page.mouse.click(box.x + fraction * box.width, box.y + box.height / 2);
    await nextFrames(page);
    const value = Number(await slider.inputValue());
    const time = await page.evaluate(() => window.ffmpc.time);
    const after = await cursors(page);
    assert.ok(Math.abs(time - value) <= sample * (1 + 1e-9),
              `slider at ${value} s but ffmpc.time is ${time} s after the click`);
    after.forEach((cursor, i) => {
      assert.notEqual(cursor, before[i], `plot ${i}'s cursor did not move (still ${cursor} s)`);
      assert.ok(Math.abs(cursor - time) < 1e-6,
                `plot ${i}'s cursor at ${cursor} s, the replay at ${time} s`);
    });
    console.log(`slider clicked at ${fraction * 100} %: t = ${time} s, ${after.length} plot ` +
                'cursors there');
  }
}

// The mean time between rendered frames while the replay time changes on every frame.
async function frameTime(page, log) {
  const end = log[log.length - 1].t;
  return page.evaluate(async ({ windowMs, end }) => {
    const api = window.ffmpc;
    const frames0 = api.frames;
    const start = performance.now();
    let worst = 0;
    let t = 0;
    while (performance.now() - start < windowMs) {
      const seen = api.frames;
      const before = performance.now();
      t = (t + end / 97) % end;
      api.setTime(t);
      while (api.frames === seen) {
        await new Promise((resolve) => requestAnimationFrame(resolve));
        if (performance.now() - before > 10000) throw new Error('no frame within 10 s');
      }
      worst = Math.max(worst, performance.now() - before);
    }
    const frames = api.frames - frames0;
    return { frames, meanMs: (performance.now() - start) / frames, worstMs: worst };
  }, { windowMs: frameTimeWindowMs, end });
}

// The largest canvas that is not a plot: the 3D view.
async function sceneCanvas(page) {
  const handles = await page.$$('canvas:not(.plot)');
  let best = null;
  let bestArea = 0;
  for (const handle of handles) {
    const box = await handle.boundingBox();
    if (box && box.width * box.height > bestArea) {
      best = handle;
      bestArea = box.width * box.height;
    }
  }
  return best;
}

async function checkScreenshots(browser, page) {
  const shots = { 'replay.png': await page.screenshot() };
  const canvas = await sceneCanvas(page);
  assert.ok(canvas, 'the page has no 3D view (a canvas that is not a plot)');
  shots['replay-3d.png'] = await canvas.screenshot();
  for (const [name, png] of Object.entries(shots)) {
    await harness.keepScreenshot(browser, png, path.join(workDir, name));
  }
}

async function main() {
  const runDir = path.join(workDir, 'run');
  fs.rmSync(workDir, { recursive: true, force: true });
  fs.mkdirSync(workDir, { recursive: true });
  harness.ffmpc(ffmpcBinary, ['run', path.join(sourceDir, 'configs/polishing_force_feedback.toml'),
                              '--set', 'plant.duration=4.0', '--set', 'log.plans=true',
                              '--out', runDir, '--progress', 'none']);
  harness.ffmpc(ffmpcBinary, ['view', runDir]);
  const log = readLog(path.join(runDir, 'log.csv'));

  const browser = await harness.launch();
  try {
    const { page, problems, url, loadMs } =
        await harness.openPage(browser, path.join(runDir, 'view/index.html'));
    console.log(`${url}: loaded, first frame after ${loadMs} ms`);
    await checkEndEffector(page, log);
    await checkSlider(page, log);
    const frames = await frameTime(page, log);
    await checkScreenshots(browser, page);
    assert.deepEqual(problems, [], `the page reported problems:\n${problems.join('\n')}`);
    console.log(`page load ${loadMs} ms; frame time ${frames.meanMs.toFixed(1)} ms mean, ` +
                `${frames.worstMs.toFixed(1)} ms worst over ${frames.frames} frames`);
  } finally {
    await browser.close();
  }
}

main().catch((error) => {
  console.error(`FAILED: ${error.message}`);
  process.exit(1);
});
