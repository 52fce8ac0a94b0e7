// What a `scrim serve` frame costs over the raw render it shows (issue 35): encode, transfer,
// decode, as the browser sees them.
//
//   node bench/serve_still_cost.mjs SCRIM [--volume synthetic:combustion] [--sizes 512,1024]
//       [--rounds 5] [--ranks 1]
//
// Starts the server, opens one of its JSON pages in Chromium (playwright-core from
// study/web/node_modules; the viewer's own script is not running, so nothing else polls) and,
// round by round, asks for a still frame (full-size PNG) and a drag frame (half-size JPEG, or PNG
// in a build without libjpeg) at each size — each after a first frame of the same kind, so that
// no size change is timed. For each it records the server's times from X-Scrim-Meta (render,
// composite, encode, the whole frame) and the browser's: view sent → the frame's headers, the
// body's transfer, the decode (createImageBitmap), view sent → decoded pixels. Prints medians
// over the rounds as a table, then the rows as JSON. Not a test: timings.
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
const volume = option("--volume", "synthetic:combustion");
const sizes = option("--sizes", "512,1024").split(",").map(Number);
const rounds = Number(option("--rounds", "5"));
const ranks = Number(option("--ranks", "1"));
const [scrim] = argv;
if (!scrim) { console.error("usage: node bench/serve_still_cost.mjs SCRIM [--volume V] [--sizes 512,1024] [--rounds 5] [--ranks 1]"); process.exit(2); }
const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));
const median = (v) => { const s = [...v].sort((a, b) => a - b); return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2; };

// In the page: one view, then its frame; the server's meta and the browser's times (ms).
async function frameFor(view) {
  const q = location.search;
  const t0 = performance.now();
  const posted = await fetch("/view" + q, { method: "POST", body: JSON.stringify(view) });
  const n = (await posted.json()).request;
  for (let after = window.lastFrame || 0;;) {
    const r = await fetch("/frame" + q + "&after=" + after);
    if (r.status === 204) continue;
    const tHeaders = performance.now();
    const body = await r.blob();
    const tBody = performance.now();
    const meta = JSON.parse(r.headers.get("X-Scrim-Meta"));
    after = window.lastFrame = Number(r.headers.get("X-Scrim-Frame"));
    if (meta.error) throw new Error(meta.error);
    if (meta.request < n) continue;  // an earlier view's frame
    const bitmap = await createImageBitmap(body);
    const tPixels = performance.now();
    bitmap.close();
    return { meta, type: body.type, bytes: body.size, to_headers_ms: tHeaders - t0, transfer_ms: tBody - tHeaders,
             decode_ms: tPixels - tBody, to_pixels_ms: tPixels - t0 };
  }
}

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "scrim-still-cost-"));
const urlFile = path.join(tmp, "url");
const serve = [scrim, "serve", volume, "--size", `${sizes[0]}x${sizes[0]}`, "--port", "0", "--url-file", urlFile];
const cmd = ranks > 1 ? ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", String(ranks), ...serve] : serve;
const env = { ...process.env, OMP_NUM_THREADS: process.env.OMP_NUM_THREADS || String(Math.max(1, Math.floor(2 / ranks))),
              OMPI_ALLOW_RUN_AS_ROOT: "1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM: "1", OMPI_MCA_mpi_yield_when_idle: "1" };
const proc = spawn(cmd[0], cmd.slice(1), { env, stdio: "ignore", detached: true });
const exe = ["/usr/lib/chromium/chromium", "/usr/bin/chromium"].find((p) => fs.existsSync(p));
const browser = await chromium.launch({ executablePath: exe, headless: true, args: ["--no-sandbox"] });
try {
  for (let i = 0; i < 600 && !fs.existsSync(urlFile); i++) await sleep(100);
  if (!fs.existsSync(urlFile)) throw new Error("scrim serve printed no URL within 60 s");
  const url = new URL(fs.readFileSync(urlFile, "utf8").trim());
  const page = await browser.newPage();
  await page.goto(`${url.origin}/info${url.search}`);  // same origin, and no viewer script polling
  const kinds = sizes.flatMap((size) => [{ size, interacting: false }, { size, interacting: true }]);
  const samples = new Map(kinds.map((k) => [JSON.stringify(k), []]));
  for (let round = 0; round < rounds; round++)
    for (const k of kinds) {
      const view = { width: k.size, height: k.size, elevation: 15, interacting: k.interacting };
      await page.evaluate(frameFor, { ...view, azimuth: 20 + round });          // untimed: same kind and size
      samples.get(JSON.stringify(k)).push(await page.evaluate(frameFor, { ...view, azimuth: 21 + round }));
    }
  const rows = kinds.map((k) => {
    const s = samples.get(JSON.stringify(k)), m = (f) => median(s.map(f));
    return { volume, ranks, view: `${k.size}x${k.size}`, frame: k.interacting ? "drag" : "still",
             sent: `${s[0].meta.width}x${s[0].meta.height} ${s[0].meta.format || s[0].type.replace("image/", "")}`,
             render_ms: m((x) => 1000 * x.meta.render_s), composite_ms: m((x) => 1000 * x.meta.composite_s),
             encode_ms: m((x) => 1000 * x.meta.encode_s), server_frame_ms: m((x) => 1000 * x.meta.frame_s),
             bytes: m((x) => x.bytes), to_headers_ms: m((x) => x.to_headers_ms), transfer_ms: m((x) => x.transfer_ms),
             decode_ms: m((x) => x.decode_ms), to_pixels_ms: m((x) => x.to_pixels_ms),
             over_render_ms: m((x) => x.to_pixels_ms - 1000 * (x.meta.render_s + x.meta.composite_s)) };
  });
  const f = (v) => v.toFixed(1);
  console.log(`scrim serve frame costs: ${volume}, ${ranks} rank${ranks > 1 ? "s" : ""}, medians of ${rounds} rounds ` +
              `(times in ms; "over render" = view sent → decoded pixels, less render + composite)`);
  console.log("| view | frame | sent as | render | composite | encode | server frame | bytes | sent → headers | " +
              "body transfer | decode | sent → pixels | over render |");
  console.log("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
  for (const r of rows)
    console.log(`| ${r.view} | ${r.frame} | ${r.sent} | ${f(r.render_ms)} | ${f(r.composite_ms)} | ${f(r.encode_ms)} | ` +
                `${f(r.server_frame_ms)} | ${Math.round(r.bytes)} | ${f(r.to_headers_ms)} | ${f(r.transfer_ms)} | ` +
                `${f(r.decode_ms)} | ${f(r.to_pixels_ms)} | ${f(r.over_render_ms)} |`);
  for (const r of rows) console.log(JSON.stringify(r));
} finally {
  await browser.close();
  try { process.kill(-proc.pid, "SIGTERM"); } catch (e) { /* gone */ }
}
