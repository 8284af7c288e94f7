// Browser test of `granseg view`: a short 3D cylinder run, then a 2D run started in the
// background; `granseg view` on their folder; headless Chromium (Debian's, driven by
// playwright-core) opens the page and checks, by reading pixels rather than the DOM, that
// the 2D canvas shows grains of both species, that the scrubber changes the frame, that
// the curves gain points while the run is still writing, and that the 3D page draws the
// cylinder run with WebGL. Usage: node view_test.mjs GRANSEG_BINARY
// (VIEW_SHOTS=DIR also saves a screenshot of each page there).
import { spawn, spawnSync } from "node:child_process";
import { mkdtempSync, rmSync, mkdirSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { chromium } from "playwright-core";

const binary = process.argv[2];
const browserPath = process.env.CHROMIUM || "/usr/bin/chromium";
const shots = process.env.VIEW_SHOTS || "";
const dir = mkdtempSync(join(tmpdir(), "granseg-view-test-"));
const children = [];
let failures = 0;

function check(ok, what) {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures++;
}

function cleanup() {
  for (const c of children) if (c.exitCode === null) c.kill("SIGKILL");
  rmSync(dir, { recursive: true, force: true });
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function waitFor(what, fn, ms) {
  const end = Date.now() + ms;
  for (;;) {
    const v = await fn();
    if (v) return v;
    if (Date.now() > end) throw new Error(`timed out waiting for ${what}`);
    await sleep(100);
  }
}

// Pixels of a canvas (2D or WebGL) copied into a 2D canvas, classified by hue: blue
// large grains, orange small grains; and a hash of all of them.
const PIXELS = (id) => {
  const src = document.getElementById(id);
  const c = document.createElement("canvas");
  c.width = src.width;
  c.height = src.height;
  const ctx = c.getContext("2d");
  ctx.drawImage(src, 0, 0);
  const d = ctx.getImageData(0, 0, c.width, c.height).data;
  let large = 0, small = 0, hash = 0;
  for (let i = 0; i < d.length; i += 4) {
    const r = d[i], g = d[i + 1], b = d[i + 2];
    if (b > r + 40 && b > g + 20) large++;
    if (r > b + 80 && g > b + 40) small++;
    hash = (hash * 31 + r * 7 + g * 3 + b) | 0;
  }
  return { large, small, hash, width: c.width, height: c.height };
};

async function main() {
  const common = ["--set", "system.width=12", "--set", "base.teeth=2", "--threads", "1", "--quiet"];
  // A small cylinder run, finished before the page opens.
  const t3 = Date.now();
  const r3 = spawnSync(binary, ["run", "--out", join(dir, "cyl3d"), "--set", "system.dimension=3",
    "--set", "system.geometry=cylinder", "--set", "grains.layers=2", "--set", "run.cycles=4",
    "--set", "run.settle_cycles=5", "--set", "output.snapshot_every=2", "--set", "output.series_every=1",
    "--set", "output.profile_every=2", ...common], { encoding: "utf8" });
  check(r3.status === 0, `3D cylinder run (${((Date.now() - t3) / 1000).toFixed(1)} s) ${r3.stderr || ""}`);

  // A 2D run that is still writing while the page watches it.
  const run2d = spawn(binary, ["run", "--out", join(dir, "box2d"), "--set", "system.width=40", "--set", "base.teeth=4",
    "--set", "run.cycles=20000", "--set", "run.settle_cycles=5", "--set", "output.snapshot_every=10",
    "--set", "output.series_every=1", "--set", "output.profile_every=10", "--set", "output.checkpoint_every=1000",
    "--threads", "1", "--quiet"], { stdio: "ignore" });
  children.push(run2d);

  const view = spawn(binary, ["view", dir, "--port", "0"], { stdio: ["ignore", "pipe", "inherit"] });
  children.push(view);
  let out = "";
  view.stdout.on("data", (b) => { out += b; });
  const url = await waitFor("the URL", () => (out.match(/http:\/\/127\.0\.0\.1:\d+\//) || [])[0], 10000);
  check(true, `granseg view printed ${url}`);

  const browser = await chromium.launch({
    executablePath: browserPath, headless: true,
    args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
    const errors = [];
    page.on("pageerror", (e) => errors.push(String(e)));

    // 2D: grains on the canvas.
    await waitFor("the 2D run's third snapshot", async () => {
      const r = await fetch(`${url}api/run?run=box2d`);
      return r.ok && (await r.json()).snapshots.length >= 3;
    }, 30000);
    await page.goto(`${url}#run=box2d`);
    await page.waitForFunction(() => window.granseg.shown && window.granseg.info, null, { timeout: 15000 });
    const px = await page.evaluate(PIXELS, "view2d");
    check(px.large > 200 && px.small > 1000, `2D canvas shows grains: ${px.large} large, ${px.small} small pixels`);
    check(Math.abs(px.width / px.height - 40 / 14) < 1.2, `2D canvas ${px.width}x${px.height} at about the container's aspect`);

    // The scrubber changes the frame.
    const scrub = async (i) => {
      await page.evaluate((k) => {
        const s = document.getElementById("scrub");
        s.value = k;
        s.dispatchEvent(new Event("input"));
      }, i);
      await page.waitForFunction((k) => window.granseg.shown && window.granseg.shown.cycle === window.granseg.info.snapshots[k] && !window.granseg.loading, i, { timeout: 10000 });
      return { cycle: await page.evaluate(() => window.granseg.shown.cycle), px: await page.evaluate(PIXELS, "view2d") };
    };
    await page.uncheck("#follow");  // a new snapshot would otherwise move the player on
    const first = await scrub(0);
    const later = await scrub(await page.evaluate(() => window.granseg.info.snapshots.length - 1));
    check(first.cycle !== later.cycle && first.px.hash !== later.px.hash,
      `scrubber: cycle ${first.cycle} -> ${later.cycle}, pixels changed`);
    await page.check("#follow");

    // The curves gain points while the run writes (no reload).
    const before = await page.evaluate(() => ({
      points: Number(document.getElementById("plot-com").dataset.points || 0),
      status: window.granseg.info.status.status, snaps: window.granseg.info.snapshots.length,
    }));
    const hashBefore = (await page.evaluate(PIXELS, "plot-com")).hash;
    const after = await page.waitForFunction((b) => {
      const p = Number(document.getElementById("plot-com").dataset.points || 0);
      return p > b.points + 4 && window.granseg.info.snapshots.length > b.snaps ? { points: p, snaps: window.granseg.info.snapshots.length } : null;
    }, before, { timeout: 20000 }).then((h) => h.jsonValue());
    const hashAfter = (await page.evaluate(PIXELS, "plot-com")).hash;
    check(before.status === "running" && after.points > before.points && hashAfter !== hashBefore,
      `live: curve points ${before.points} -> ${after.points}, snapshots ${before.snaps} -> ${after.snaps} while ${before.status}`);
    const progress = await page.textContent("#progress-text");
    check(/\d+ \/ 20000 cycles/.test(progress), `progress shows cycles: "${progress}"`);
    if (shots) {
      await page.evaluate(() => { window.granseg.playing = false; });
      await page.screenshot({ path: join(shots, "view-2d.png"), fullPage: true });
    }

    // 3D: the cylinder drawn with WebGL.
    await page.goto(`${url}#run=cyl3d`);
    await page.reload();
    await page.waitForFunction(() => window.granseg.shown && window.granseg.info && window.granseg.info.geometry.dimension === 3, null, { timeout: 15000 });
    await sleep(300);
    const p3 = await page.evaluate(PIXELS, "view3d");
    check(p3.large > 100 && p3.small > 500, `3D WebGL canvas shows spheres: ${p3.large} large, ${p3.small} small pixels`);
    await page.evaluate(() => { document.getElementById("wedge").click(); });
    await sleep(300);
    const p3whole = await page.evaluate(PIXELS, "view3d");
    check(p3whole.hash !== p3.hash, "3D: the wedge cut changes the picture");
    await page.evaluate(() => { document.getElementById("wedge").click(); });
    await sleep(200);
    if (shots) await page.screenshot({ path: join(shots, "view-3d.png"), fullPage: true });
    check(errors.length === 0, `no page errors ${errors.join("; ")}`);
  } finally {
    await browser.close();
  }

  view.kill("SIGINT");
  const code = await new Promise((r) => view.on("exit", (c) => r(c)));
  check(code === 0 && /stopped/.test(out), `granseg view ends on SIGINT (exit ${code})`);
}

if (shots) mkdirSync(shots, { recursive: true });
const timer = setTimeout(() => { console.log("FAIL the browser test took over 100 s"); cleanup(); process.exit(1); }, 100000);
main().then(() => {
  clearTimeout(timer);
  cleanup();
  console.log(failures ? `${failures} check(s) failed` : "all browser checks passed");
  process.exit(failures ? 1 : 0);
}, (e) => {
  clearTimeout(timer);
  console.log(`FAIL ${e.stack || e}`);
  cleanup();
  process.exit(1);
});
