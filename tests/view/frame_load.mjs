// Times the page's load of one run's frames in headless Chromium: the fetch of each
// binary frame (server conversion on first request, then the transfer), its decoding, and
// the first WebGL or canvas draw. Usage: node frame_load.mjs URL [RUN] [SHOT.png]
// (URL as `granseg view` prints it). Prints one line per load.
import { chromium } from "playwright-core";

const [url, run = "", shot] = process.argv.slice(2);
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium", headless: true,
  args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"],
});
const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
const t0 = Date.now();
await page.goto(`${url}#run=${encodeURIComponent(run)}`);
await page.waitForFunction(() => window.granseg.shown, null, { timeout: 120000 });
const first = await page.evaluate(() => window.granseg.stats);
console.log(`page open to first frame drawn: ${Date.now() - t0} ms; frame fetch+decode ${first.frameMs.toFixed(0)} ms, ${first.frameBytes} bytes`);
for (let k = 0; k < 3; k++) {
  const s = await page.evaluate(async () => {
    const g = window.granseg;
    g.frames.clear();
    const t = performance.now();
    await g.loadFrame(g.info.snapshots[g.index]);
    const fetched = performance.now();
    g.shown = g.frames.get(g.info.snapshots[g.index]);
    g.draw();
    if (g.gl) g.gl.readPixels(0, 0, 1, 1, g.gl.RGBA, g.gl.UNSIGNED_BYTE, new Uint8Array(4));  // waits for the draw
    return { fetch: fetched - t, draw: performance.now() - fetched, n: g.shown.n };
  });
  console.log(`reload ${k + 1}: ${s.n} grains, fetch+decode ${s.fetch.toFixed(0)} ms, draw ${s.draw.toFixed(0)} ms`);
}
if (shot) await page.screenshot({ path: shot, timeout: 300000 });
await browser.close();
