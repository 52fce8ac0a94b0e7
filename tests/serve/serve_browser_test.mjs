// scrim serve in a real browser: node tests/serve/serve_browser_test.mjs SCRIM [--screenshot FILE]
//
// Starts `scrim serve` (one rank, then four under mpirun) and drives Debian's Chromium through
// playwright-core (study/web/node_modules; no browser is downloaded). Checks: the page and its
// requests are refused without the token (401) or with another (403), and from another origin;
// the page loads and an image appears; a drag changes it (drag frames are half-size JPEGs) and
// the still frame that follows has exactly the pixels of the PNG `scrim render` writes for the
// same view; a transfer-function change and a focus click likewise; 100 rapid drag events do not queue up (the last view's still frame
// comes within a bound, and far fewer than 100 frames are rendered); a client that disconnects
// mid-request and a second client leave the server working; a 4-rank server's still frame is
// the 1-rank one (within one 8-bit step: the ranks' floats differ by ≤ 5e-6); on a time series the
// slider's still frames are `scrim render SERIES --time T`'s, on 1 rank and 2. Every wait has a
// timeout; the servers are stopped at the end whatever happens. Exit status 0 only if all pass.
import { spawn, execFileSync } from "node:child_process";
import { createRequire } from "node:module";
import fs from "node:fs";
import net from "node:net";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, "..", "..");
const require = createRequire(path.join(root, "study", "web", "package.json"));
let chromium;
try {
  ({ chromium } = require("playwright-core"));
} catch (e) {
  console.error("serve_browser_test: playwright-core is missing: cd study/web && npm ci");
  process.exit(2);
}
const args = process.argv.slice(2);
const scrim = path.resolve(args[0] || path.join(root, "build", "bin", "scrim"));
const screenshot = args.includes("--screenshot") ? path.resolve(args[args.indexOf("--screenshot") + 1]) : null;
const VOLUME = "synthetic:combustion:64";
const SIZE = "256x256";

let passed = 0, failed = 0;
function check(cond, what) {
  if (cond) passed++;
  else { failed++; console.error(`FAIL: ${what}`); }
}
const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "scrim-serve-test-"));
const servers = [];

async function startServer(ranks, name, volume = VOLUME) {
  const urlFile = path.join(tmp, name + ".url");
  const env = { ...process.env, OMP_NUM_THREADS: "1", OMPI_ALLOW_RUN_AS_ROOT: "1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM: "1",
                OMPI_MCA_rmaps_base_oversubscribe: "1", OMPI_MCA_mpi_yield_when_idle: "1" };
  const serve = [scrim, "serve", volume, "--size", SIZE, "--exact", "--port", "0", "--url-file", urlFile];
  const cmd = ranks > 1 ? ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", String(ranks), ...serve] : serve;
  const proc = spawn(cmd[0], cmd.slice(1), { env, stdio: ["ignore", "pipe", "pipe"], detached: true });
  let log = "";
  proc.stdout.on("data", (d) => (log += d));
  proc.stderr.on("data", (d) => (log += d));
  servers.push(proc);
  for (let i = 0; i < 300 && !fs.existsSync(urlFile); i++) await sleep(100);
  if (!fs.existsSync(urlFile)) throw new Error(`${name}: no URL after 30 s:\n${log}`);
  const url = fs.readFileSync(urlFile, "utf8").trim();
  return { proc, url, base: url.slice(0, url.indexOf("/?")), token: new URL(url).searchParams.get("token"), log: () => log };
}
function stopServers() {
  for (const p of servers) stopServer(p);
}
function stopServer(p) {
  try { process.kill(-p.pid, "SIGTERM"); } catch (e) { /* gone already */ }
}

// `scrim render` for a served frame's view: the PNG's bytes.
function freshRender(meta, extra = [], volume = VOLUME) {
  const out = path.join(tmp, `fresh-${meta.frame}-${Math.random().toString(36).slice(2)}.png`);
  execFileSync(scrim, ["render", volume, "--exact", ...meta.args, ...extra, "-o", out],
               { env: { ...process.env, OMP_NUM_THREADS: "1" }, stdio: "pipe", timeout: 60000 });
  return fs.readFileSync(out);
}

// The page's newest frame whose view is `request` or later and, unless `reduced`, still.
async function waitForFrame(page, request, { reduced = false, timeout = 45000 } = {}) {
  try {
    await page.waitForFunction(([r, red]) => {
      const m = window.scrim && window.scrim.lastMeta;
      return m && !m.error && m.request >= r && m.reduced === red;
    }, [request, reduced], { timeout });
  } catch (e) {
    const m = await page.evaluate(() => JSON.stringify(window.scrim && window.scrim.lastMeta));
    throw new Error(`no frame for view ${request} within ${timeout} ms; the last: ${m}`);
  }
  return page.evaluate(async () => {
    const img = document.getElementById("frame");
    await img.decode();
    const bytes = new Uint8Array(await window.scrim.lastImage.arrayBuffer());
    let s = "";
    for (const b of bytes) s += String.fromCharCode(b);
    return { meta: window.scrim.lastMeta, png: btoa(s), type: window.scrim.lastImage.type, frames: window.scrim.frames };
  });
}
const pngOf = (f) => Buffer.from(f.png, "base64");
// A served still frame against `scrim render`'s PNG: the same pixels, exactly (the server encodes
// its PNGs faster, so their bytes differ).
const samePixels = async (page, frame, png) => (await maxDifference(page, frame.png, png.toString("base64"))) === 0;
const lastFrameNumber = (page) => page.evaluate(() => window.scrim.lastMeta ? window.scrim.lastMeta.frame : 0);
const lastRequest = (page) => page.evaluate(() => window.scrim.lastMeta ? window.scrim.lastMeta.request : 0);

// Every frame the page receives, with its type and meta (until stop()).
function recordFrames(page) {
  const frames = [];
  const listen = (r) => {
    if (!r.url().includes("/frame?") || r.status() !== 200) return;
    try {
      frames.push({ type: r.headers()["content-type"], meta: JSON.parse(r.headers()["x-scrim-meta"]) });
    } catch (e) { /* the page went on */ }
  };
  page.on("response", listen);
  return { frames, stop: () => page.off("response", listen) };
}
// A JPEG's width and height from its start-of-frame marker.
function jpegSize(b) {
  if (b[0] !== 0xff || b[1] !== 0xd8) return null;
  for (let i = 2; i + 9 < b.length; i += 2 + b.readUInt16BE(i + 2)) {
    if (b[i] !== 0xff) return null;
    if (b[i + 1] >= 0xc0 && b[i + 1] <= 0xc3) return { height: b.readUInt16BE(i + 5), width: b.readUInt16BE(i + 7) };
  }
  return null;
}

// A small time series: NRRD steps of a blob that moves and brightens, in a ParaView .series with
// times, written here.
const SERIES_TIMES = [0.5, 1.25, 2, 2.75];
function writeSeries() {
  const n = 24, files = [];
  SERIES_TIMES.forEach((time, t) => {
    const v = Buffer.alloc(4 * n * n * n);
    for (let z = 0; z < n; z++) for (let y = 0; y < n; y++) for (let x = 0; x < n; x++)
      v.writeFloatLE(Math.exp(-((x - 5 - 4 * t) ** 2 + (y - 12) ** 2 + (z - 11) ** 2) / 18) * (1 + t),
                     4 * ((z * n + y) * n + x));
    const name = `blob_${t}.nrrd`;
    fs.writeFileSync(path.join(tmp, name), Buffer.concat([Buffer.from(
      `NRRD0004\ntype: float\ndimension: 3\nsizes: ${n} ${n} ${n}\nencoding: raw\nendian: little\n\n`), v]));
    files.push({ name, time });
  });
  const series = path.join(tmp, "blob.nrrd.series");
  fs.writeFileSync(series, JSON.stringify({ "file-series-version": "1.0", files }));
  return series;
}
const postView = (server, view) => fetch(`${server.base}/view?token=${server.token}`, { method: "POST", body: JSON.stringify(view) });

// The largest difference of two PNGs' 8-bit channels (decoded in the page), 999 when their sizes differ.
const maxDifference = (page, a, b) => page.evaluate(async ([x, y]) => {
  const pixels = async (png) => {
    const bytes = Uint8Array.from(atob(png), (c) => c.charCodeAt(0));
    const bitmap = await createImageBitmap(new Blob([bytes], { type: "image/png" }));
    const c = new OffscreenCanvas(bitmap.width, bitmap.height), g = c.getContext("2d");
    g.drawImage(bitmap, 0, 0);
    return g.getImageData(0, 0, bitmap.width, bitmap.height).data;
  };
  const p = await pixels(x), q = await pixels(y);
  if (p.length !== q.length) return 999;
  let w = 0;
  for (let i = 0; i < p.length; i++) w = Math.max(w, Math.abs(p[i] - q[i]));
  return w;
}, [a, b]);

async function drag(page, dx, dy, steps) {
  const box = await (await page.$("#frame")).boundingBox();
  const x = box.x + box.width / 2, y = box.y + box.height / 2;
  await page.mouse.move(x, y);
  await page.mouse.down();
  await page.mouse.move(x + dx, y + dy, { steps });
  await page.mouse.up();
}

async function main() {
  const t0 = Date.now();
  const one = await startServer(1, "one");
  // --- the token, the origin -------------------------------------------------------------------
  check((await fetch(one.base + "/")).status === 401, "the page without a token is 401");
  check((await fetch(one.base + "/?token=0123")).status === 403, "the page with another token is 403");
  check((await fetch(one.base + "/frame?after=0")).status === 401, "a frame without a token is 401");
  check((await fetch(one.url, { headers: { Origin: "http://evil.example" } })).status === 403,
        "a request from another origin is 403");
  const viewUrl = `${one.base}/view?token=${one.token}`;
  check((await fetch(viewUrl, { method: "POST", body: '{"path": "/etc/passwd"}' })).status === 422,
        "a view naming a path is refused");
  check((await fetch(viewUrl, { method: "POST", body: "x".repeat(70000) })).status === 413, "a huge request is refused");

  const exe = ["/usr/lib/chromium/chromium", "/usr/bin/chromium"].find((p) => fs.existsSync(p));
  const browser = await chromium.launch({ executablePath: exe, headless: true, args: ["--no-sandbox"] });
  const pageErrors = [];
  try {
    const context = await browser.newContext({ viewport: { width: 900, height: 640 } });
    const page = await context.newPage();
    page.on("pageerror", (e) => pageErrors.push(String(e)));
    const refused = await page.goto(one.base + "/");
    check(refused.status() === 401, "the browser is refused the page without the token");
    await page.goto(one.url);
    // --- an image appears ----------------------------------------------------------------------
    const first = await waitForFrame(page, 1);
    check(first.meta.width === 256 && pngOf(first).length > 1000, "an image appears");
    check(await samePixels(page, first, freshRender(first.meta)), "the first frame equals scrim render's PNG");
    // --- a drag changes it; the still frame equals scrim render --------------------------------
    const received = recordFrames(page);
    let before = await lastRequest(page);
    await drag(page, 60, 25, 6);
    const dragged = await waitForFrame(page, before + 1);
    check(dragged.meta.args.join(" ") !== first.meta.args.join(" "), "a drag changes the view");
    check(Buffer.compare(pngOf(dragged), pngOf(first)) !== 0, "a drag changes the image");
    check(await samePixels(page, dragged, freshRender(dragged.meta)),
          "the still frame after a drag equals scrim render's PNG with the same camera");
    // --- a transfer-function change ------------------------------------------------------------
    before = await lastRequest(page);
    await page.selectOption("#preset", "Viridis (matplotlib)");
    const tf = await waitForFrame(page, before + 1);
    check(tf.meta.args.includes("Viridis (matplotlib)"), "the preset reaches the server");
    check(await samePixels(page, tf, freshRender(tf.meta)), "the transfer-function change equals scrim render");
    // The opacity curve: a click adds a point.
    before = await lastRequest(page);
    const curve = await (await page.$("#curve")).boundingBox();
    await page.mouse.click(curve.x + curve.width * 0.5, curve.y + curve.height * 0.15);
    const curved = await waitForFrame(page, before + 1);
    check(curved.meta.args.includes("--opacity"), "an opacity edit reaches the server");
    check(await samePixels(page, curved, freshRender(curved.meta)), "the opacity edit equals scrim render");
    // --- a focus click -------------------------------------------------------------------------
    // The frame showing a state (not "the next frame": the page's may have come already).
    const frameWith = (focus) => page.waitForFunction((f) => {
      const m = window.scrim.lastMeta;
      return m && !m.error && !m.reduced && m.args.includes("--focus-pixel") === f;
    }, focus, { timeout: 45000 });
    await page.check("#dof");
    await frameWith(true);
    before = await lastRequest(page);
    const box = await (await page.$("#frame")).boundingBox();
    await page.mouse.click(box.x + box.width * 0.45, box.y + box.height * 0.55);
    const focused = await waitForFrame(page, before + 1);
    check(focused.meta.args.includes("--focus-pixel"), "a click focuses depth of field");
    check(await samePixels(page, focused, freshRender(focused.meta)), "the focused frame equals scrim render");
    await page.uncheck("#dof");
    await frameWith(false);
    // --- 100 rapid drag events do not queue ----------------------------------------------------
    const framesBefore = await page.evaluate(() => window.scrim.frames);
    const x0 = box.x + box.width / 2, y0 = box.y + box.height / 2;
    await page.mouse.move(x0, y0);
    await page.mouse.down();
    for (let i = 1; i <= 100; i++) await page.mouse.move(x0 + 2 * i, y0 + (i % 7));
    const released = Date.now();
    await page.mouse.up();
    const finalView = await page.evaluate(() => JSON.stringify(window.scrim.view()));
    const still = await waitForFrame(page, 0, { timeout: 15000 });
    await page.waitForFunction((v) => {
      const m = window.scrim.lastMeta, view = JSON.parse(v);
      return m && !m.reduced && m.args[1] === String(view.azimuth) || Math.abs(Number(m.args[1]) - view.azimuth) < 1e-9;
    }, finalView, { timeout: 15000 });
    const settled = Date.now() - released;
    const rendered = (await page.evaluate(() => window.scrim.frames)) - framesBefore;
    check(settled < 8000, `the last view's still frame comes within 8 s of the release (took ${settled} ms)`);
    check(rendered <= 102, `no more frames than views (${rendered} frames for 100 drag events)`);
    check(still.meta.width === 256, "the still frame is full size");
    // While dragging: reduced JPEGs of half the size; once still: the PNG.
    received.stop();
    const jpegs = received.frames.filter((f) => f.type === "image/jpeg");
    check(jpegs.length > 0, `drag frames arrive as JPEG (${jpegs.length} of ${received.frames.length} frames)`);
    check(jpegs.every((f) => f.meta.reduced && f.meta.format === "jpeg" && f.meta.width === 128),
          "every JPEG frame is a reduced frame while dragging");
    // One drag view from here: its frame is a 128x128 JPEG (read from the JPEG's own header).
    const dragView = await (await postView(one, { azimuth: 77, interacting: true })).json();
    let dragFrame = null;
    for (let i = 0; i < 50 && !dragFrame; i++) {
      const r = await fetch(`${one.base}/frame?token=${one.token}&after=${(await lastFrameNumber(page))}`);
      if (r.status !== 200) continue;
      const meta = JSON.parse(r.headers.get("x-scrim-meta"));
      const body = Buffer.from(await r.arrayBuffer());
      if (meta.request >= dragView.request) dragFrame = { type: r.headers.get("content-type"), size: jpegSize(body) };
    }
    check(dragFrame && dragFrame.type === "image/jpeg" && JSON.stringify(dragFrame.size) === '{"height":128,"width":128}',
          `a drag view of a 256x256 view comes as a 128x128 JPEG (${JSON.stringify(dragFrame)})`);
    check(received.frames.filter((f) => !f.meta.reduced).every((f) => f.type === "image/png" && f.meta.format === "png"),
          "every still frame is a PNG");
    check(still.type === "image/png", "the page shows the still frame as a PNG");
    // A single volume: no time slider, and no step but 0.
    check(await page.isHidden("#timeRow"), "no time slider on a single volume");
    const noSteps = await postView(one, { time_step: 1 });
    check(noSteps.status === 422 && (await noSteps.text()).includes("single volume, not a time series"),
          "a single volume refuses time_step 1 with a reason");
    check((await postView(one, { time_step: 0 })).status === 200, "a single volume takes time_step 0");
    // 100 views at once, each a 1024² frame (slower to render than the views come): the server
    // renders the newest, not each.
    const burst = await page.evaluate(async () => {
      const firstFrame = window.scrim.lastMeta.frame;
      const sent = [];
      for (let i = 0; i < 100; i++)
        sent.push(fetch("/view" + location.search, { method: "POST",
          body: JSON.stringify({ azimuth: 100 + i, elevation: 10, width: 1024, height: 1024 }) }).then((r) => r.json()));
      const last = Math.max(...(await Promise.all(sent)).map((r) => r.request));
      const t = performance.now();
      while (performance.now() - t < 60000) {  // bounded: the check below fails instead of a hang
        const r = await fetch("/frame" + location.search + "&after=" + firstFrame);
        if (r.status !== 200) continue;
        const m = JSON.parse(r.headers.get("X-Scrim-Meta"));
        if (m.request >= last) return { frames: m.frame - firstFrame, ms: performance.now() - t };
      }
      return { frames: 999, ms: performance.now() - t };
    });
    // The burst's views arrive in any order: one more view after them, back at the page's size.
    const settle = await page.evaluate(async () => {
      const r = await fetch("/view" + location.search, { method: "POST",
                                                         body: JSON.stringify({ azimuth: 150, interacting: false }) });
      return (await r.json()).request;
    });
    await waitForFrame(page, settle);
    check(burst.frames < 50, `100 views at once are not queued: ${burst.frames} frames rendered for them`);
    check(burst.ms < 15000, `the newest of 100 views is on screen within 15 s (${burst.ms.toFixed(0)} ms)`);
    // --- a client that disconnects mid-request, and a second client ----------------------------
    await new Promise((ok) => {
      const s = net.connect(new URL(one.base).port, "127.0.0.1", () => {
        s.write(`GET /frame?after=999999&token=${one.token} HTTP/1.1\r\nHost: 127.0.0.1:${new URL(one.base).port}\r\n\r\n`);
        setTimeout(() => { s.destroy(); ok(); }, 300);
      });
      s.on("error", ok);
    });
    await new Promise((ok) => {
      const s = net.connect(new URL(one.base).port, "127.0.0.1", () => { s.write("POST /view?tok"); s.destroy(); ok(); });
      s.on("error", ok);
    });
    const second = await context.newPage();
    await second.goto(one.url);
    const secondFrame = await waitForFrame(second, 1);
    check(pngOf(secondFrame).length > 1000, "a second client gets frames after another disconnected mid-request");
    before = await lastRequest(page);
    await drag(page, -40, 10, 4);
    const afterAll = await waitForFrame(page, before + 1);
    check(await samePixels(page, afterAll, freshRender(afterAll.meta)), "the first client still gets right frames");
    if (screenshot) await page.screenshot({ path: screenshot });
    await second.close();
    // --- four ranks: the same frame --------------------------------------------------------------
    const four = await startServer(4, "four");
    const page4 = await context.newPage();
    await page4.goto(four.url);
    await waitForFrame(page4, 1, { timeout: 30000 });
    const view = JSON.parse(finalView);
    view.interacting = false;
    // The frame answering this very view (not an earlier one that looks alike).
    const sameView = async (p) => {
      const n = await p.evaluate(async (v) => {
        const r = await fetch("/view" + location.search, { method: "POST", body: JSON.stringify(v) });
        return (await r.json()).request;
      }, view);
      return waitForFrame(p, n, { timeout: 30000 });
    };
    const a = await sameView(page), b = await sameView(page4);
    check(b.meta.ranks === 4, "the second server runs on 4 ranks");
    const worst = await maxDifference(page, a.png, b.png);
    check(worst <= 1, `the 4-rank server's still frame equals the 1-rank one (largest difference ${worst} of 255)`);
    await page4.close();
    stopServer(four.proc);
    // --- a time series: the slider; each step's still frame is scrim render --time T ------------
    const series = writeSeries();
    const timed = await startServer(1, "series", series);
    const pageT = await context.newPage();
    pageT.on("pageerror", (e) => pageErrors.push(String(e)));
    await pageT.goto(timed.url);
    const t0frame = await waitForFrame(pageT, 1);
    check(await pageT.isVisible("#timeRow"), "a time series shows the time slider");
    check((await pageT.textContent("#timeLabel")).includes("step 0 of 3 · time 0.5"), "the slider names the step and its time");
    check(await samePixels(pageT, t0frame, freshRender(t0frame.meta, [], series)),
          "the first step's frame equals scrim render SERIES --time 0.5");
    await pageT.focus("#time");
    before = await lastRequest(pageT);
    await pageT.keyboard.press("ArrowRight");
    await pageT.keyboard.press("ArrowRight");
    await pageT.waitForFunction(() => { const m = window.scrim.lastMeta; return m && !m.reduced && m.time_step === 2; },
                                null, { timeout: 30000 });
    const step2 = await waitForFrame(pageT, before + 1);
    check(step2.meta.args.join(" ").includes("--time 2"), "the step reaches the server (--time 2)");
    check(await samePixels(pageT, step2, freshRender(step2.meta, [], series)),
          "the slider's still frame at step 2 equals scrim render SERIES --time 2 (the PNG)");
    check(Buffer.compare(pngOf(step2), pngOf(t0frame)) !== 0, "another step, another image");
    // A drag along the slider: the newest step wins, no reads queue up.
    const sliderFrames = await pageT.evaluate(() => window.scrim.frames);
    const bar = await (await pageT.$("#time")).boundingBox();
    await pageT.mouse.move(bar.x + 2, bar.y + bar.height / 2);
    await pageT.mouse.down();
    for (let i = 0; i <= 40; i++) await pageT.mouse.move(bar.x + 2 + (bar.width - 4) * (i % 20) / 19, bar.y + bar.height / 2);
    await pageT.mouse.move(bar.x + bar.width - 2, bar.y + bar.height / 2);
    await pageT.mouse.up();
    await pageT.waitForFunction(() => { const m = window.scrim.lastMeta; return m && !m.reduced && m.time_step === 3; },
                                null, { timeout: 30000 });
    const step3 = await waitForFrame(pageT, 0);
    check((await pageT.evaluate(() => window.scrim.frames)) - sliderFrames <= 43,
          "a slider drag renders no more frames than it sent views");
    check(await samePixels(pageT, step3, freshRender(step3.meta, [], series)),
          "after a slider drag the still frame at the last step equals scrim render SERIES --time 2.75");
    // Bad steps are refused with the reason; the server goes on.
    const beyond = await postView(timed, { time_step: 4 });
    check(beyond.status === 422 && (await beyond.text()).includes("from 0 to 3 (the series has 4 steps)"),
          "a step beyond the series is refused with its range");
    check((await postView(timed, { time_step: 1.5 })).status === 422, "a fractional step is refused");
    // --- the series on 2 ranks: equal to 1 rank; a corrupt step stops no rank -------------------
    const two = await startServer(2, "series2", series);
    const page2 = await context.newPage();
    await page2.goto(two.url);
    await waitForFrame(page2, 1, { timeout: 30000 });
    const seriesView = { ...JSON.parse(await pageT.evaluate(() => JSON.stringify(window.scrim.view()))),
                         azimuth: 70, time_step: 1, interacting: false };
    const atStep = async (p, v) => {
      const n = await p.evaluate(async (v) => {
        const r = await fetch("/view" + location.search, { method: "POST", body: JSON.stringify(v) });
        return (await r.json()).request;
      }, v);
      return waitForFrame(p, n, { timeout: 30000 });
    };
    const s1 = await atStep(pageT, seriesView), s2 = await atStep(page2, seriesView);
    check(s2.meta.ranks === 2 && s2.meta.time_step === 1, "the series server runs on 2 ranks at step 1");
    const worstSeries = await maxDifference(pageT, s1.png, s2.png);
    check(worstSeries <= 1, `the 2-rank series frame equals the 1-rank one (largest difference ${worstSeries} of 255)`);
    // DSRB sets a rank aside: a new decomposition, each brick read again — of the step shown.
    const dsrb = await atStep(page2, { ...seriesView, compositor: "dsrb" });
    const worstDsrb = await maxDifference(pageT, s1.png, dsrb.png);
    check(dsrb.meta.compositor === "dsrb" && worstDsrb <= 1,
          `after a new decomposition the 2-rank frame still shows step 1 (largest difference ${worstDsrb} of 255)`);
    fs.truncateSync(path.join(tmp, "blob_3.nrrd"), 2000);  // step 3 cut short after the server started
    const broken = await page2.evaluate(async () => {
      const r = await fetch("/view" + location.search, { method: "POST", body: JSON.stringify({ time_step: 3 }) });
      const n = (await r.json()).request;
      for (let i = 0; i < 100; i++) {
        const f = await fetch("/frame" + location.search + "&after=" + window.scrim.lastMeta.frame);
        if (f.status === 204) continue;
        const m = JSON.parse(f.headers.get("X-Scrim-Meta"));
        if (m.request >= n) return { status: f.status, meta: m };
      }
      return null;
    });
    check(broken && broken.status === 422 && /blob_3/.test(broken.meta.error),
          `a corrupt step comes back as an error naming it (${broken && broken.meta.error})`);
    const after = await atStep(page2, { ...seriesView, time_step: 2 });
    check(after.meta.time_step === 2 && pngOf(after).length > 500, "after a corrupt step both ranks go on serving");
    check(pageErrors.length === 0, `no errors in the page: ${pageErrors.join("; ")}`);
  } finally {
    await browser.close();
    stopServers();
  }
  console.log(`serve_browser_test: ${passed} passed, ${failed} failed in ${((Date.now() - t0) / 1000).toFixed(1)} s`);
  process.exit(failed ? 1 : 0);
}

process.on("exit", stopServers);
main().catch((e) => {
  console.error(e);
  for (const s of servers) console.error(String(s.pid));
  stopServers();
  process.exit(1);
});
