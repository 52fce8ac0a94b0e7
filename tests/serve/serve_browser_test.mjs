// scrim serve in a real browser: node tests/serve/serve_browser_test.mjs SCRIM [--screenshot FILE]
//
// Starts `scrim serve` (one rank, then four under mpirun) and drives Debian's Chromium through
// playwright-core (study/web/node_modules; no browser is downloaded). Checks: the page and its
// requests are refused without the token (401) or with another (403), and from another origin;
// the page loads and an image appears; a drag changes it and the still frame that follows is
// byte for byte the PNG `scrim render` writes for the same view; a transfer-function change and
// a focus click likewise; 100 rapid drag events do not queue up (the last view's still frame
// comes within a bound, and far fewer than 100 frames are rendered); a client that disconnects
// mid-request and a second client leave the server working; a 4-rank server's still frame is
// the 1-rank one (within one 8-bit step: the ranks' floats differ by ≤ 5e-6). Every wait has a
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

async function startServer(ranks, name) {
  const urlFile = path.join(tmp, name + ".url");
  const env = { ...process.env, OMP_NUM_THREADS: "1", OMPI_ALLOW_RUN_AS_ROOT: "1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM: "1",
                OMPI_MCA_rmaps_base_oversubscribe: "1", OMPI_MCA_mpi_yield_when_idle: "1" };
  const serve = [scrim, "serve", VOLUME, "--size", SIZE, "--exact", "--port", "0", "--url-file", urlFile];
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
  for (const p of servers) {
    try { process.kill(-p.pid, "SIGTERM"); } catch (e) { /* gone already */ }
  }
}

// `scrim render` for a served frame's view: the PNG's bytes.
function freshRender(meta, extra = []) {
  const out = path.join(tmp, `fresh-${meta.frame}-${Math.random().toString(36).slice(2)}.png`);
  execFileSync(scrim, ["render", VOLUME, "--exact", ...meta.args, ...extra, "-o", out],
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
    const bytes = new Uint8Array(await window.scrim.lastPng.arrayBuffer());
    let s = "";
    for (const b of bytes) s += String.fromCharCode(b);
    return { meta: window.scrim.lastMeta, png: btoa(s), frames: window.scrim.frames };
  });
}
const pngOf = (f) => Buffer.from(f.png, "base64");
const lastRequest = (page) => page.evaluate(() => window.scrim.lastMeta ? window.scrim.lastMeta.request : 0);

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
    check(Buffer.compare(pngOf(first), freshRender(first.meta)) === 0, "the first frame equals scrim render's PNG");
    // --- a drag changes it; the still frame equals scrim render --------------------------------
    let before = await lastRequest(page);
    await drag(page, 60, 25, 6);
    const dragged = await waitForFrame(page, before + 1);
    check(dragged.meta.args.join(" ") !== first.meta.args.join(" "), "a drag changes the view");
    check(Buffer.compare(pngOf(dragged), pngOf(first)) !== 0, "a drag changes the image");
    check(Buffer.compare(pngOf(dragged), freshRender(dragged.meta)) === 0,
          "the still frame after a drag equals scrim render's PNG with the same camera");
    // --- a transfer-function change ------------------------------------------------------------
    before = await lastRequest(page);
    await page.selectOption("#preset", "Viridis (matplotlib)");
    const tf = await waitForFrame(page, before + 1);
    check(tf.meta.args.includes("Viridis (matplotlib)"), "the preset reaches the server");
    check(Buffer.compare(pngOf(tf), freshRender(tf.meta)) === 0, "the transfer-function change equals scrim render");
    // The opacity curve: a click adds a point.
    before = await lastRequest(page);
    const curve = await (await page.$("#curve")).boundingBox();
    await page.mouse.click(curve.x + curve.width * 0.5, curve.y + curve.height * 0.15);
    const curved = await waitForFrame(page, before + 1);
    check(curved.meta.args.includes("--opacity"), "an opacity edit reaches the server");
    check(Buffer.compare(pngOf(curved), freshRender(curved.meta)) === 0, "the opacity edit equals scrim render");
    // --- a focus click -------------------------------------------------------------------------
    await page.check("#dof");
    await waitForFrame(page, (await lastRequest(page)) + 1);
    before = await lastRequest(page);
    const box = await (await page.$("#frame")).boundingBox();
    await page.mouse.click(box.x + box.width * 0.45, box.y + box.height * 0.55);
    const focused = await waitForFrame(page, before + 1);
    check(focused.meta.args.includes("--focus-pixel"), "a click focuses depth of field");
    check(Buffer.compare(pngOf(focused), freshRender(focused.meta)) === 0, "the focused frame equals scrim render");
    await page.uncheck("#dof");
    await waitForFrame(page, (await lastRequest(page)) + 1);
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
      for (;;) {
        const r = await fetch("/frame" + location.search + "&after=" + firstFrame);
        if (r.status !== 200) continue;
        const m = JSON.parse(r.headers.get("X-Scrim-Meta"));
        if (m.request >= last) return { frames: m.frame - firstFrame, ms: performance.now() - t };
      }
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
    check(Buffer.compare(pngOf(afterAll), freshRender(afterAll.meta)) === 0, "the first client still gets right frames");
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
    const worst = await page.evaluate(async ([x, y]) => {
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
    }, [a.png, b.png]);
    check(worst <= 1, `the 4-rank server's still frame equals the 1-rank one (largest difference ${worst} of 255)`);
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
