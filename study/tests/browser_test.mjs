// Headless browser test of the whole experiment: node study/tests/browser_test.mjs [--stimuli DIR]
//
// Builds the bundle, makes a small stimulus set (tiny PNGs and a one-second WebM made by
// ffmpeg; or uses --stimuli DIR, a generated set), starts the kit's server on a free port,
// and drives a whole session in Debian's Chromium through playwright-core (no browser is
// downloaded): the participant id, every instruction page, the training (a wrong answer
// first, then the right one), every static trial, the dynamic training and trials (a press
// during the video, which must not count), the questionnaire and the saving of the results.
// Answers alternate between the arrow keys and a simulated gamepad (navigator.getGamepads is
// replaced in the page by one whose buttons the test presses). Then it checks the CSV the
// server saved (and the one the browser downloaded): every trial exactly once, each answer as
// pressed, correctness against the manifest's ground truth, the device and button, response
// times consistent with the test's own waiting, and that the server never overwrites a
// participant's file. Exit status 0 only if every check passes.
import { spawn, execFileSync } from "node:child_process";
import { createRequire } from "node:module";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import zlib from "node:zlib";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const study = path.dirname(here);
const web = path.join(study, "web");
const require = createRequire(path.join(web, "package.json"));
let chromium;
try {
  ({ chromium } = require("playwright-core"));
} catch (e) {
  console.error("browser_test: playwright-core is missing: cd study/web && npm ci");
  process.exit(2);
}

const args = process.argv.slice(2);
const stimuliArg = args.includes("--stimuli") ? path.resolve(args[args.indexOf("--stimuli") + 1]) : null;
const headed = args.includes("--headed");

let passed = 0, failed = 0;
function check(cond, what) {
  if (cond) passed++;
  else {
    failed++;
    console.error(`FAIL: ${what}`);
  }
}

// --- a small stimulus set -------------------------------------------------------------------
const CRC = new Uint32Array(256).map((_, n) => {
  let c = n;
  for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  return c >>> 0;
});
function crc32(buf) {
  let c = 0xffffffff;
  for (const b of buf) c = CRC[(c ^ b) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}
function png(width, height, rgb) {
  const chunk = (type, data) => {
    const len = Buffer.alloc(4);
    len.writeUInt32BE(data.length);
    const td = Buffer.concat([Buffer.from(type), data]);
    const crc = Buffer.alloc(4);
    crc.writeUInt32BE(crc32(td));
    return Buffer.concat([len, td, crc]);
  };
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(width, 0);
  ihdr.writeUInt32BE(height, 4);
  ihdr[8] = 8; ihdr[9] = 2; ihdr[10] = 0; ihdr[11] = 0; ihdr[12] = 0;
  const raw = Buffer.alloc((width * 3 + 1) * height);
  for (let y = 0; y < height; y++) {
    raw[y * (width * 3 + 1)] = 0;
    for (let x = 0; x < width; x++) {
      const o = y * (width * 3 + 1) + 1 + x * 3;
      raw[o] = (rgb[0] + x * 2) & 255; raw[o + 1] = (rgb[1] + y * 2) & 255; raw[o + 2] = rgb[2];
    }
  }
  return Buffer.concat([Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]), chunk("IHDR", ihdr),
                        chunk("IDAT", zlib.deflateSync(raw)), chunk("IEND", Buffer.alloc(0))]);
}

const CONDITIONS = [["ortho", "orthographic", "none"], ["ortho-dof-front", "orthographic", "front"],
                    ["ortho-dof-back", "orthographic", "back"], ["persp", "perspective", "none"],
                    ["persp-dof-front", "perspective", "front"], ["persp-dof-back", "perspective", "back"]];

function makeFixture(dir) {
  fs.mkdirSync(path.join(dir, "images"), { recursive: true });
  fs.mkdirSync(path.join(dir, "videos"), { recursive: true });
  const W = 96, H = 72;
  const trials = [];
  const ellipses = { left: { cx: 24, cy: 36, rx: 8, ry: 6 }, right: { cx: 72, cy: 30, rx: 8, ry: 6 } };
  let n = 0;
  const add = (phase, order, kind, src, cond, dataset, front) => {
    n++;
    const c = CONDITIONS.find((x) => x[0] === cond) || ["dynamic", "perspective", "sweep"];
    trials.push({ id: `${phase[0].toUpperCase()}${phase.includes("dynamic") ? "D" : ""}${String(order).padStart(3, "0")}`,
                  phase, order, kind, src, width: W, height: H, dataset, view: dataset, condition: c[0],
                  projection: c[1], dof: c[2], separation: 0.05 + (n % 11) * 0.05,
                  separation_bin: "x", front_side: front, pair_id: `P${n}`, ellipses, background: [0.5, 0.5, 0.5] });
  };
  const img = (i) => {
    const name = `images/img${i}.png`;
    fs.writeFileSync(path.join(dir, name), png(W, H, [(i * 40) & 255, 100, 150]));
    return name;
  };
  execFileSync("ffmpeg", ["-y", "-loglevel", "error", "-f", "lavfi", "-i", `testsrc=size=${W}x${H}:rate=10:duration=1`,
                          "-c:v", "libvpx", "-b:v", "200k", path.join(dir, "videos", "sweep.webm")]);
  const train = ["persp-dof-front", "ortho", "persp-dof-back"];
  train.forEach((c, i) => add("training_static", i + 1, "image", img(100 + i), c, "alpha", i % 2 ? "right" : "left"));
  let k = 0;
  for (const ds of ["alpha", "beta"]) {
    for (const [c] of CONDITIONS) {
      k++;
      add("static", k, "image", img(k), c, ds, (k * 7) % 3 === 0 ? "right" : "left");
    }
  }
  add("training_dynamic", 1, "video", "videos/sweep.webm", "dynamic", "alpha", "right");
  add("dynamic", 1, "video", "videos/sweep.webm", "dynamic", "alpha", "left");
  add("dynamic", 2, "video", "videos/sweep.webm", "dynamic", "beta", "right");
  const manifest = {
    version: 1, name: "browser-test", image_size: [W, H],
    settings: { feedback_ms: 150, static_order: "shuffle", dynamic_order: "shuffle", break_every: 5,
                keys: { left: ["ArrowLeft"], right: ["ArrowRight"] },
                gamepad: { left: [4, 6, 8, 10, 12, 13, 14], right: [0, 1, 2, 3, 5, 7, 9, 11, 15] },
                questionnaire: true },
    trials,
  };
  fs.writeFileSync(path.join(dir, "manifest.json"), JSON.stringify(manifest, null, 1));
  return manifest;
}

// --- the server ------------------------------------------------------------------------------
function startServer(stimuli, results) {
  return new Promise((resolve, reject) => {
    const py = fs.existsSync("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    const proc = spawn(py, [path.join(study, "server.py"), "--port", "0", "--stimuli", stimuli, "--results", results],
                       { stdio: ["ignore", "pipe", "pipe"] });
    let out = "";
    const timer = setTimeout(() => reject(new Error(`server did not start: ${out}`)), 15000);
    proc.stdout.on("data", (d) => {
      out += d;
      const m = out.match(/serving on (http:\/\/[^\s]+)/);
      if (m) {
        clearTimeout(timer);
        resolve({ proc, url: m[1] });
      }
    });
    proc.stderr.on("data", (d) => { out += d; });
    proc.on("exit", (code) => reject(new Error(`server exited (${code}): ${out}`)));
  });
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// The colour of one ellipse of trial `id` while the trial is in `state`, read in the page in the
// same step that sees the state: the state lasts 150–300 ms, and a second round trip from here,
// on a loaded machine, read the ellipse after the state had ended.
async function colourWhile(page, id, state, side) {
  const found = await page.waitForFunction(([sid, st, s]) => {
    const root = document.querySelector(`.dc-root[data-stimulus-id='${sid}'][data-state='${st}']`);
    return root ? root.querySelector(`ellipse[data-side='${s}']`)?.getAttribute("data-color") ?? "none" : null;
  }, [id, state, side], { timeout: 5000 });
  return found.jsonValue();
}

const FAKE_GAMEPAD = () => {
  const blank = () => ({ pressed: false, touched: false, value: 0 });
  const pad = { id: "Test pad (STANDARD GAMEPAD Vendor: 0000 Product: 0000)", index: 0, connected: true,
                mapping: "standard", timestamp: performance.now(), axes: [0, 0, 0, 0],
                buttons: Array.from({ length: 17 }, blank) };
  window.__pad = {
    press(i) { pad.buttons[i] = { pressed: true, touched: true, value: 1 }; pad.timestamp = performance.now(); },
    release(i) { pad.buttons[i] = blank(); pad.timestamp = performance.now(); },
  };
  Object.defineProperty(Navigator.prototype, "getGamepads", { value: () => [pad, null, null, null], configurable: true });
};

function parseCsv(text) {
  const rows = [];
  let row = [], cell = "", q = false;
  for (let i = 0; i < text.length; i++) {
    const ch = text[i];
    if (q) {
      if (ch === '"' && text[i + 1] === '"') { cell += '"'; i++; }
      else if (ch === '"') q = false;
      else cell += ch;
    } else if (ch === '"') q = true;
    else if (ch === ",") { row.push(cell); cell = ""; }
    else if (ch === "\n") { row.push(cell); rows.push(row); row = []; cell = ""; }
    else if (ch !== "\r") cell += ch;
  }
  if (cell || row.length) { row.push(cell); rows.push(row); }
  const [head, ...body] = rows;
  return body.map((r) => Object.fromEntries(head.map((h, i) => [h, r[i] ?? ""])));
}

async function main() {
  const t0 = Date.now();
  execFileSync(process.execPath, [path.join(web, "build.mjs")], { stdio: "inherit" });
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "dof-study-browser-"));
  const stimuli = stimuliArg || path.join(tmp, "stimuli");
  const manifest = stimuliArg ? JSON.parse(fs.readFileSync(path.join(stimuli, "manifest.json"))) : makeFixture(stimuli);
  const results = path.join(tmp, "results");
  const byId = new Map(manifest.trials.map((t) => [t.id, t]));
  const settings = manifest.settings;
  const { proc: server, url } = await startServer(stimuli, results);
  const exe = ["/usr/lib/chromium/chromium", "/usr/bin/chromium"].find((p) => fs.existsSync(p));
  const browser = await chromium.launch({ executablePath: exe, headless: !headed,
                                          args: ["--no-sandbox", "--autoplay-policy=no-user-gesture-required"] });
  const pageErrors = [];
  try {
    const context = await browser.newContext({ acceptDownloads: true, viewport: { width: 1000, height: 800 } });
    await context.addInitScript(FAKE_GAMEPAD);
    const page = await context.newPage();
    page.on("pageerror", (e) => pageErrors.push(String(e)));
    page.on("console", (m) => { if (m.type() === "error") pageErrors.push(m.text()); });
    const participant = "T01";
    await page.goto(`${url}?participant=${participant}`);
    await page.waitForSelector("#pid-start");
    await page.click("#pid-start");

    const expected = new Map(); // stimulus id -> {answer, device, button, delay, attempts, early}
    let answered = 0, pages = 0, padPages = 0;
    const gp = async (button) => {
      await page.evaluate((b) => window.__pad.press(b), button);
      await sleep(40);
      await page.evaluate((b) => window.__pad.release(b), button);
    };
    const deadline = Date.now() + 150000;
    let download = null;
    page.on("download", (d) => { download = d; });
    for (;;) {
      if (Date.now() > deadline) throw new Error("the session did not finish in time");
      const screen = await page.waitForSelector(
        ".dc-root[data-state='responding'], .dc-root[data-state='playing'], .hc-page, #jspsych-survey-html-form, #save-status",
        { timeout: 20000 }).catch(async (e) => {
        const html = await page.evaluate(() => document.body.innerHTML).catch(() => "?");
        throw new Error(`no screen to act on; the page shows:\n${html.slice(0, 3000)}\n${pageErrors.join("\n")}`);
      });
      const cls = await screen.evaluate((el) => el.id || el.className);
      if (cls === "save-status") break;
      if (cls === "jspsych-survey-html-form") {
        await page.selectOption("select[name=age]", "21-30");
        await page.selectOption("select[name=handedness]", "right");
        await page.fill("input[name=difficulty]", "3");
        await page.fill("textarea[name=strategy]", "Sharp one, \"first\", in front");
        await page.click("#jspsych-survey-html-form-next");
        await page.waitForSelector("#jspsych-survey-html-form", { state: "detached" });
        continue;
      }
      if (cls.startsWith("hc-page")) {
        await sleep(450); // the page ignores input for its first 400 ms
        pages++;
        if (pages % 2 === 0) { padPages++; await gp(9); } else await page.keyboard.press("Space");
        await screen.waitForElementState("hidden").catch(() => {});
        await page.waitForFunction((el) => !el.isConnected, screen).catch(() => {});
        continue;
      }
      const id = await screen.getAttribute("data-stimulus-id");
      const t = byId.get(id);
      check(t !== undefined, `the trial on screen (${id}) is in the manifest`);
      const state = await screen.getAttribute("data-state");
      const rec = { attempts: 1, early: 0 };
      if (state === "playing") {
        // Press during the video: not an answer.
        await sleep(150);
        await page.keyboard.press(t.front_side === "left" ? "ArrowRight" : "ArrowLeft");
        await gp(4);
        rec.early = 2;
        check((await screen.getAttribute("data-state")) === "playing", `${id}: a press during the video is not taken`);
        await page.waitForSelector(`.dc-root[data-stimulus-id='${id}'][data-state='responding']`, { timeout: 20000 });
      }
      const wrongFirst = t.phase === "training_static" && !expected.has("__wrong_done");
      const i = answered++;
      let side = t.phase.startsWith("training") ? t.front_side : (i % 3 === 1 ? (t.front_side === "left" ? "right" : "left") : t.front_side);
      const useGamepad = i % 2 === 1;
      const delay = 120 + (i * 37) % 300;
      if (wrongFirst) {
        expected.set("__wrong_done", true);
        const wrong = t.front_side === "left" ? "right" : "left";
        await sleep(delay);
        const pressAt = Date.now();
        if (useGamepad) await gp(wrong === "left" ? 14 : 15); else await page.keyboard.press(wrong === "left" ? "ArrowLeft" : "ArrowRight");
        check(await colourWhile(page, id, "wrong", wrong) === "wrong", `${id}: the wrongly chosen ellipse turns red`);
        await page.waitForSelector(`.dc-root[data-stimulus-id='${id}'][data-state='responding']`, { timeout: 5000 });
        rec.answer = wrong; rec.attempts = 2; rec.delay = delay; rec.pressAt = pressAt;
        rec.device = useGamepad ? "gamepad" : "keyboard";
        rec.button = useGamepad ? String(wrong === "left" ? 14 : 15) : (wrong === "left" ? "ArrowLeft" : "ArrowRight");
        side = t.front_side;
        await sleep(100);
        if (useGamepad) await gp(side === "left" ? 6 : 7); else await page.keyboard.press(side === "left" ? "ArrowLeft" : "ArrowRight");
      } else {
        await sleep(delay);
        const leftButtons = settings.gamepad.left, rightButtons = settings.gamepad.right;
        const button = side === "left" ? leftButtons[i % leftButtons.length] : rightButtons[i % rightButtons.length];
        if (useGamepad) await gp(button); else await page.keyboard.press(side === "left" ? "ArrowLeft" : "ArrowRight");
        Object.assign(rec, { answer: side, delay, device: useGamepad ? "gamepad" : "keyboard",
                             button: useGamepad ? String(button) : (side === "left" ? "ArrowLeft" : "ArrowRight") });
      }
      check(await colourWhile(page, id, "answered", side) === "chosen",
            `${id}: the chosen ellipse changes colour before the next trial`);
      check(!expected.has(id), `${id} is shown only once`);
      expected.set(id, rec);
      await page.waitForFunction((sid) => !document.querySelector(`.dc-root[data-stimulus-id='${sid}']`), id, { timeout: 5000 });
    }
    await page.waitForSelector("#save-status:not([data-status='saving'])", { timeout: 10000 });
    const statusText = await page.textContent("#save-status");
    check((await page.getAttribute("#save-status", "data-status")) === "saved", `the page says the results were saved: ${statusText}`);
    for (let k = 0; k < 50 && !download; k++) await sleep(100);

    // --- the results -----------------------------------------------------------------------
    const saved = path.join(results, `${participant}.csv`);
    check(fs.existsSync(saved), `the server saved ${participant}.csv (${statusText})`);
    const text = fs.readFileSync(saved, "utf8");
    const rows = parseCsv(text);
    check(download !== null, "the browser downloaded the CSV too");
    if (download) {
      const dl = path.join(tmp, "download.csv");
      await download.saveAs(dl);
      check(fs.readFileSync(dl, "utf8") === text, "the downloaded CSV equals the saved one");
      check(download.suggestedFilename() === `${participant}.csv`, "the download is named after the participant");
    }
    const trialRows = rows.filter((r) => r.phase !== "questionnaire");
    const wantIds = manifest.trials.map((t) => t.id).sort();
    const gotIds = trialRows.map((r) => r.stimulus_id).sort();
    check(JSON.stringify(gotIds) === JSON.stringify(wantIds), `every trial once in the CSV (${gotIds.length} rows, ${wantIds.length} trials)`);
    for (const phase of ["training_static", "static", "training_dynamic", "dynamic"]) {
      const n = manifest.trials.filter((t) => t.phase === phase).length;
      check(trialRows.filter((r) => r.phase === phase).length === n, `${n} ${phase} rows`);
    }
    for (const r of trialRows) {
      const t = byId.get(r.stimulus_id), e = expected.get(r.stimulus_id);
      if (!t || !e) { check(false, `row ${r.stimulus_id} matches a trial that was answered`); continue; }
      check(r.participant === participant, `${r.stimulus_id}: participant id`);
      check(r.answer === e.answer, `${r.stimulus_id}: answer ${r.answer} is what was pressed (${e.answer})`);
      check(r.correct === (e.answer === t.front_side ? "1" : "0"), `${r.stimulus_id}: correct = ${r.correct} against the ground truth`);
      check(r.front_side === t.front_side && r.condition === t.condition && r.dataset === t.dataset &&
            Number(r.separation) === t.separation, `${r.stimulus_id}: condition, dataset, separation, front side from the manifest`);
      check(r.device === e.device && r.button === e.button, `${r.stimulus_id}: device ${r.device}/${r.button} (pressed ${e.device}/${e.button})`);
      check(Number(r.attempts) === e.attempts, `${r.stimulus_id}: attempts ${r.attempts}, expected ${e.attempts}`);
      const rt = Number(r.rt_ms);
      // The test waited `delay` ms after it saw the trial accept answers (itself after onset);
      // what headless scheduling adds stays well under 1.5 s.
      check(Number.isInteger(rt) && rt >= e.delay - 5 && rt <= e.delay + 1500,
            `${r.stimulus_id}: response time ${rt} ms plausible for a ${e.delay} ms wait`);
      if (t.kind === "video") check(Number(r.early_presses) >= e.early, `${r.stimulus_id}: ${r.early_presses} presses during the video counted`);
    }
    const q = Object.fromEntries(rows.filter((r) => r.phase === "questionnaire").map((r) => [r.stimulus_id, r.answer]));
    check(q.age === "21-30" && q.handedness === "right" && q.difficulty === "3" &&
          q.strategy === 'Sharp one, "first", in front', "the questionnaire's answers are in the CSV");
    check(padPages > 0, "instruction pages continue on a gamepad button");
    check(pageErrors.length === 0, `no errors in the page (${pageErrors.join(" | ")})`);

    // --- the server never overwrites ---------------------------------------------------------
    const before = fs.readFileSync(saved, "utf8");
    const r2 = await fetch(`${url}api/results?participant=${participant}`, { method: "POST", body: "participant,x\nT01,1\n" });
    const j2 = await r2.json();
    check(r2.status === 201 && j2.saved_as === `${participant}.2.csv` && j2.renamed === true,
          `a second upload for ${participant} is saved as ${participant}.2.csv (${JSON.stringify(j2)})`);
    check(fs.readFileSync(saved, "utf8") === before, "the first file is unchanged");
    const r3 = await fetch(`${url}api/results?participant=..%2Fevil`, { method: "POST", body: "participant,x\n" });
    check(r3.status === 400, "a participant id with a path is refused");
    const r4 = await fetch(`${url}api/participant?id=${participant}`);
    check((await r4.json()).exists === true, "the server reports the existing participant");
    const page2 = await context.newPage();
    await page2.goto(`${url}?participant=${participant}`);
    await page2.waitForSelector("#pid-start");
    await page2.click("#pid-start");
    await page2.waitForFunction(() => document.querySelector("#pid-error")?.textContent.includes("already has results"));
    check(true, "the id page refuses an id that has results");
  } finally {
    await browser.close();
    server.kill("SIGTERM");
    fs.rmSync(tmp, { recursive: true, force: true });
  }
  console.log(`browser test: ${((Date.now() - t0) / 1000).toFixed(1)} s`);
  console.log(`${passed} passed, ${failed} failed`);
  process.exit(failed ? 1 : 0);
}

main().catch((e) => {
  console.error(e);
  console.log(`${passed} passed, ${failed + 1} failed`);
  process.exit(1);
});
