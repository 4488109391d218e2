// The headless browser of the browser tests and of scripts/screenshot: Debian's chromium driven by
// playwright-core (tests/browser/package.json), WebGL on SwiftShader, every page problem recorded.
'use strict';

const { execFileSync } = require('node:child_process');
const fs = require('node:fs');
const os = require('node:os');
const path = require('node:path');
const { pathToFileURL } = require('node:url');
const { chromium } = require('playwright-core');

const chromiumPath = process.env.FFMPC_CHROMIUM || '/usr/bin/chromium';

// No network, no first-run or background services; there is no GPU, so WebGL runs on SwiftShader.
const launchFlags = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--enable-unsafe-swiftshader',
  '--use-angle=swiftshader',
];

// A browser with a new empty profile in a temporary folder, removed by close().
async function launch({ width = 1280, height = 800 } = {}) {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'ffmpc-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: chromiumPath,
    headless: true,
    args: launchFlags,
    viewport: { width, height },
    offline: true,
  });
  return {
    context,
    async close() {
      await context.close();
      fs.rmSync(profile, { recursive: true, force: true });
    },
  };
}

// Opens a page file and records every console error, uncaught exception and failed request; the
// page's load time is from navigation until `window.ffmpc.ready` (its first rendered frame).
async function openPage(browser, file, { timeoutMs = 10000 } = {}) {
  const page = await browser.context.newPage();
  const problems = [];
  page.on('console', (message) => {
    if (message.type() === 'error') {
      problems.push(`console error: ${message.text()} (${message.location().url || 'no url'})`);
    }
  });
  page.on('pageerror', (error) => problems.push(`uncaught exception: ${error.message}`));
  page.on('requestfailed', (request) =>
    problems.push(`failed request: ${request.url()} (${request.failure()?.errorText})`));
  page.on('response', (response) => {
    if (response.status() >= 400) {
      problems.push(`failed request: ${response.url()} (HTTP ${response.status()})`);
    }
  });
  const url = pathToFileURL(path.resolve(file)).href;
  const start = Date.now();
  await page.goto(url, { waitUntil: 'load', timeout: timeoutMs });
  try {
    await page.waitForFunction(() => window.ffmpc && window.ffmpc.ready === true, null, {
      timeout: Math.max(1, timeoutMs - (Date.now() - start)),
    });
  } catch (error) {
    throw new Error(`${url}: no frame within ${timeoutMs / 1000} s (window.ffmpc.ready never ` +
                    `became true)${problems.length ? '; ' + problems.join('; ') : ''}`);
  }
  return { page, problems, url, loadMs: Date.now() - start };
}

// The screenshot's pixel statistics, decoded by the browser in a page of its own (the tested
// page is left as it was): the standard deviation of the grey level and the number of distinct
// colours, both 0 and 1 for a blank image.
async function pixelStatistics(browser, png) {
  const page = await browser.context.newPage();
  try {
    return await page.evaluate(async (base64) => {
      const image = new Image();
      image.src = `data:image/png;base64,${base64}`;
      await image.decode();
      const canvas = document.createElement('canvas');
      canvas.width = image.width;
      canvas.height = image.height;
      const context = canvas.getContext('2d');
      context.drawImage(image, 0, 0);
      const pixels = context.getImageData(0, 0, image.width, image.height).data;
      let sum = 0;
      let sumSquares = 0;
      const colours = new Set();
      for (let i = 0; i < pixels.length; i += 4) {
        const grey = (pixels[i] + pixels[i + 1] + pixels[i + 2]) / 3;
        sum += grey;
        sumSquares += grey * grey;
        colours.add((pixels[i] << 16) | (pixels[i + 1] << 8) | pixels[i + 2]);
      }
      const n = pixels.length / 4;
      const mean = sum / n;
      return { width: image.width, height: image.height,
               greyStd: Math.sqrt(Math.max(0, sumSquares / n - mean * mean)),
               colours: colours.size };
    }, png.toString('base64'));
  } finally {
    await page.close();
  }
}

// Writes the screenshot to file and fails when it is blank: one colour, or colours too close to
// tell apart.
async function keepScreenshot(browser, png, file) {
  fs.writeFileSync(file, png);
  const stats = await pixelStatistics(browser, png);
  console.log(`${file}: ${stats.width}x${stats.height}, grey level std ` +
              `${stats.greyStd.toFixed(1)}, ${stats.colours} colours`);
  if (!(stats.greyStd > 2 && stats.colours >= 3)) throw new Error(`${file} is blank`);
}

// Runs `ffmpc ARGS...`, throwing with its output when it fails.
function ffmpc(binary, args, options = {}) {
  try {
    return execFileSync(binary, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'],
                                         ...options });
  } catch (error) {
    throw new Error(`ffmpc ${args.join(' ')} exited with ${error.status}:\n` +
                    `${error.stdout || ''}${error.stderr || ''}`);
  }
}

module.exports = { launch, openPage, keepScreenshot, ffmpc, chromiumPath };
