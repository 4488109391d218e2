// A screenshot of a replay page at one replay time, through the browser tests' harness (so the
// page must load without a problem, and the picture must not be blank).
//   node screenshot.js PAGE.html TIME OUT.png
'use strict';

const harness = require('./harness');

const [file, time, out] = process.argv.slice(2);

async function main() {
  const browser = await harness.launch({ width: 1280, height: 720 });
  try {
    const { page, problems } = await harness.openPage(browser, file);
    await page.evaluate((t) => window.ffmpc.setTime(t), Number(time));
    const from = await page.evaluate(() => window.ffmpc.frames);
    await page.waitForFunction((target) => window.ffmpc.frames >= target, from + 2,
                               { timeout: 10000 });
    if (problems.length) throw new Error(`the page reported problems:\n${problems.join('\n')}`);
    await harness.keepScreenshot(browser, await page.screenshot(), out);
  } finally {
    await browser.close();
  }
}

main().catch((error) => {
  console.error(`screenshot: ${error.message}`);
  process.exit(1);
});
