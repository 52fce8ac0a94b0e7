// Interactive rate of `scrim serve` in Chromium: node bench/serve_interactive.mjs SCRIM [--ranks 1,4]
//     [--size 512x512] [--seconds 4] [--driver page|cdp] VOLUME...
//
// For each volume and rank count: starts the server, opens the page (playwright-core from
// study/web/node_modules), and drags across the image at 60 events a second for --seconds, as a
// user would: --driver page (the default) dispatches the pointer moves inside the page on a 16 ms
// timer; --driver cdp sends each through Playwright's page.mouse.move, whose round trip on a loaded
// machine caps the events at a few a second (the figures in BENCHMARKS.md before this option
// were taken so). Prints the frames per second the page showed while dragging (reduced-resolution
// frames) and the input-to-pixels latency — from the moment the page sent a view to the moment
// the frame answering it was on the page — as median and 90th percentile. Also what limits the
// rate: the frames the server rendered (some were never taken: a newer one replaced them), the
// median server time per frame (X-Scrim-Meta frame_s: change, render, composite, encode) and
// the share of the time the server was busy. Not a test: timings.
import { spawn } from "node:child_process";
import { createRequire } from "node:module";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "..");
const { chromium } = createRequire(path.join(root, "study", "web", "package.json"))("playwright-core");
const argv = process.argv.slice(2);
const option = (name, fallback) => (argv.includes(name) ? argv.splice(argv.indexOf(name), 2)[1] : fallback);
const ranksList = option("--ranks", "1,4").split(",").map(Number);
const size = option("--size", "512x512");
const seconds = Number(option("--seconds", "4"));
const driver = option("--driver", "page");
const [scrim, ...volumes] = argv;
const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));
const quantile = (v, q) => { const s = [...v].sort((a, b) => a - b); return s[Math.min(s.length - 1, Math.floor(q * s.length))]; };

async function measure(browser, volume, ranks) {
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "scrim-serve-bench-"));
  const urlFile = path.join(tmp, "url");
  const serve = [scrim, "serve", volume, "--size", size, "--port", "0", "--url-file", urlFile];
  const cmd = ranks > 1 ? ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", String(ranks), ...serve] : serve;
  const env = { ...process.env, OMP_NUM_THREADS: process.env.OMP_NUM_THREADS || String(Math.max(1, Math.floor(2 / ranks))),
                OMPI_ALLOW_RUN_AS_ROOT: "1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM: "1", OMPI_MCA_mpi_yield_when_idle: "1" };
  const proc = spawn(cmd[0], cmd.slice(1), { env, stdio: "ignore", detached: true });
  try {
    for (let i = 0; i < 600 && !fs.existsSync(urlFile); i++) await sleep(100);
    const page = await browser.newPage({ viewport: { width: 1100, height: 800 } });
    const metas = [];
    let views = 0;
    page.on("request", (r) => { if (r.url().includes("/view?")) views++; });
    page.on("response", (r) => {
      const m = r.url().includes("/frame?") && r.headers()["x-scrim-meta"];
      if (m) metas.push(JSON.parse(m));
    });
    await page.goto(fs.readFileSync(urlFile, "utf8").trim());
    await page.waitForFunction(() => window.scrim && window.scrim.frames > 0, null, { timeout: 60000 });
    const box = await (await page.$("#frame")).boundingBox();
    const x = box.x + box.width / 2, y = box.y + box.height / 2;
    await page.mouse.move(x, y);
    await page.mouse.down();
    await page.mouse.move(x + 5, y);
    await sleep(300);  // the first reduced frame: the session's buffers for the half size
    const start = await page.evaluate(() => ({ frames: window.scrim.frames, latencies: window.scrim.latencies.length }));
    const seenBefore = metas.length, viewsBefore = views;
    let moves = 0;
    const t0 = Date.now();
    if (driver === "cdp") {
      for (let i = 0; Date.now() - t0 < seconds * 1000; i++) {
        await page.mouse.move(x + 5 + 3 * Math.sin(i / 10) * 40, y + 20 * Math.cos(i / 15));
        moves++;
        await sleep(16);
      }
    } else {
      moves = await page.evaluate(([x, y, ms]) => new Promise((done) => {
        const img = document.getElementById("frame"), start = performance.now();
        let i = 0;
        const timer = setInterval(() => {
          if (performance.now() - start > ms) { clearInterval(timer); done(i); return; }
          img.dispatchEvent(new PointerEvent("pointermove", { clientX: x + 5 + 3 * Math.sin(i / 10) * 40,
                                                               clientY: y + 20 * Math.cos(i / 15), pointerId: 1, bubbles: true }));
          i++;
        }, 16);
      }), [x, y, seconds * 1000]);
    }
    const elapsed = (Date.now() - t0) / 1000;
    const end = await page.evaluate(() => ({ frames: window.scrim.frames, latencies: window.scrim.latencies }));
    await page.mouse.up();
    await page.close();
    const lat = end.latencies.slice(start.latencies);
    const seen = metas.slice(seenBefore).filter((m) => !m.error);
    const rendered = seen.length ? seen[seen.length - 1].frame - seen[0].frame + 1 : 0;
    const frameMs = seen.length ? 1000 * quantile(seen.map((m) => m.frame_s), 0.5) : 0;
    return { volume, ranks, size, fps: (end.frames - start.frames) / elapsed, latency_median_ms: quantile(lat, 0.5),
             latency_p90_ms: quantile(lat, 0.9), frames: end.frames - start.frames, server_frames: rendered,
             server_frame_ms: frameMs, server_busy: rendered * frameMs / 1000 / elapsed,
             format: seen.length ? seen[seen.length - 1].format : "", events_per_s: moves / elapsed,
             views_per_s: (views - viewsBefore) / elapsed };
  } finally {
    try { process.kill(-proc.pid, "SIGTERM"); } catch (e) { /* gone */ }
    await sleep(500);
  }
}

const exe = ["/usr/lib/chromium/chromium", "/usr/bin/chromium"].find((p) => fs.existsSync(p));
const browser = await chromium.launch({ executablePath: exe, headless: true, args: ["--no-sandbox"] });
try {
  for (const volume of volumes)
    for (const ranks of ranksList) {
      const r = await measure(browser, volume, ranks);
      console.log(`${volume.padEnd(28)} ${ranks} rank${ranks > 1 ? "s" : " "} ${size}: ${r.fps.toFixed(1)} fps while ` +
                  `dragging, input-to-pixels median ${r.latency_median_ms.toFixed(0)} ms, p90 ` +
                  `${r.latency_p90_ms.toFixed(0)} ms (${r.frames} frames shown, ${r.server_frames} rendered, ` +
                  `${r.server_frame_ms.toFixed(0)} ms each, server busy ${(100 * r.server_busy).toFixed(0)}%, ${r.format}; ` +
                  `${r.events_per_s.toFixed(0)} drag events/s, ${r.views_per_s.toFixed(0)} views/s sent)`);
      console.log(JSON.stringify(r));
    }
} finally {
  await browser.close();
}
