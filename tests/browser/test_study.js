// The study page of a real 3-run study with kept logs in headless chromium (docs/viewer.md's test
// hooks): it loads from file:// with no console error and no failed request; each metric has one
// point per run of study.json; every point links to its run's replay page, which exists and
// loads. The screenshot is kept in WORK_DIR.
//   node test_study.js FFMPC SOURCE_DIR WORK_DIR
'use strict';

const assert = require('node:assert/strict');
const fs = require('node:fs');
const path = require('node:path');
const { fileURLToPath } = require('node:url');
const harness = require('./harness');

const [ffmpcBinary, sourceDir, workDir] = process.argv.slice(2);

function writeStudyConfig(file) {
  const run = path.join(sourceDir, 'configs/polishing_force_feedback.toml');
  fs.writeFileSync(file, `[study]
pid = [false]
seeds = [19]
tilts_deg = [2.0, 0.0, -2.0]
set = ["plant.duration=3.2"]

[[study.variant]]
name = "force_feedback"
config = ${JSON.stringify(run)}
`);
}

async function checkPoints(page, runs) {
  const points = await page.evaluate(() => window.ffmpc.points);
  assert.ok(Array.isArray(points) && points.length > 0, 'ffmpc.points is empty');
  const byMetric = new Map();
  for (const point of points) {
    if (!byMetric.has(point.metric)) byMetric.set(point.metric, []);
    byMetric.get(point.metric).push(point.run);
  }
  for (const [metric, drawn] of byMetric) {
    assert.deepEqual([...drawn].sort(), [...runs].sort(),
                     `metric ${metric}: the runs drawn are not study.json's, one point each`);
  }
  console.log(`${points.length} points: ${[...byMetric.keys()].join(', ')}, one per run each ` +
              `(${runs.length} runs)`);
  return points;
}

// Every href is a replay page that exists; the first one opens in the browser and is a replay.
async function checkLinks(browser, pageUrl, points) {
  const pages = new Set();
  for (const point of points) {
    assert.ok(point.href, `run ${point.run} kept its log but its ${point.metric} point has no link`);
    const url = new URL(point.href, pageUrl);
    assert.equal(url.protocol, 'file:', `run ${point.run}'s link ${point.href} is not a file`);
    const file = fileURLToPath(url);
    assert.ok(fs.existsSync(file), `run ${point.run}'s link ${point.href}: ${file} does not exist`);
    pages.add(file);
  }
  const [first] = pages;
  const replay = await harness.openPage(browser, first);
  const isReplay = await replay.page.evaluate(
      () => Boolean(window.ffmpc.scene && window.ffmpc.scene.getObjectByName('end_effector')));
  assert.ok(isReplay, `${first} has no end-effector marker: not a replay page`);
  assert.deepEqual(replay.problems, [], `${first} reported problems:\n${replay.problems.join('\n')}`);
  console.log(`${pages.size} replay pages linked, all exist; ${first} loads in ${replay.loadMs} ms`);
}

// Every plot's bitmap is the size of its box on screen: a plot drawn before its neighbours were
// laid out keeps the bitmap of a wider box and is shown squeezed.
async function checkPlotsFitTheirBoxes(page) {
  const sizes = await page.evaluate(() => [...document.querySelectorAll('canvas.plot')].map((c) => {
    const ratio = window.devicePixelRatio || 1;
    return { id: c.id, bitmap: [c.width, c.height],
             box: [Math.round(c.clientWidth * ratio), Math.round(c.clientHeight * ratio)] };
  }));
  assert.ok(sizes.length > 0, 'no canvas.plot on the study page');
  for (const s of sizes) {
    assert.deepEqual(s.bitmap, s.box,
                     `${s.id} is drawn squeezed: a ${s.bitmap.join('x')} bitmap in a ${s.box.join('x')} box`);
  }
  console.log(`${sizes.length} plots, each drawn at its box's size`);
}

async function main() {
  const studyDir = path.join(workDir, 'study');
  fs.rmSync(workDir, { recursive: true, force: true });
  fs.mkdirSync(workDir, { recursive: true });
  writeStudyConfig(path.join(workDir, 'study.toml'));
  harness.ffmpc(ffmpcBinary, ['study', path.join(workDir, 'study.toml'), '--keep-logs',
                              '--out', studyDir, '--progress', 'none']);
  harness.ffmpc(ffmpcBinary, ['view', studyDir]);
  const study = JSON.parse(fs.readFileSync(path.join(studyDir, 'study.json'), 'utf8'));
  const runs = study.runs.map((run) => run.name);
  assert.equal(runs.length, 3, 'study.json should have the 3 runs of the config');

  const browser = await harness.launch();
  try {
    const { page, problems, url, loadMs } =
        await harness.openPage(browser, path.join(studyDir, 'view/index.html'));
    console.log(`${url}: loaded, first frame after ${loadMs} ms`);
    const points = await checkPoints(page, runs);
    await checkPlotsFitTheirBoxes(page);
    await checkLinks(browser, url, points);
    await harness.keepScreenshot(browser, await page.screenshot(), path.join(workDir, 'study.png'));
    assert.deepEqual(problems, [], `the page reported problems:\n${problems.join('\n')}`);
    console.log(`study page load ${loadMs} ms`);
  } finally {
    await browser.close();
  }
}

main().catch((error) => {
  console.error(`FAILED: ${error.message}`);
  process.exit(1);
});
