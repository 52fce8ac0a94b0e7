#include "serve_page.hpp"

namespace scrim::app {

// The protocol (docs/serve.md): POST /view?token=T with the view as JSON (the newest wins);
// GET /frame?token=T&after=N waits for a frame newer than N (PNG, or JPEG while the user drags;
// X-Scrim-Frame: its number, X-Scrim-Meta: its times as JSON). While the user drags, frames come
// at half size. On a time series the view's time_step picks the step (the slider).
const char* const kServePage = R"PAGE(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>scrim serve</title>
<style>
body { margin: 0; font: 13px system-ui, sans-serif; background: #1b1d21; color: #ddd; display: flex; }
#view { flex: 1; display: flex; align-items: center; justify-content: center; min-height: 100vh; }
#frame { image-rendering: auto; cursor: grab; user-select: none; touch-action: none; background: #000; }
#frame.dragging { cursor: grabbing; }
#panel { width: 290px; padding: 12px; background: #24272c; display: flex; flex-direction: column; gap: 10px; }
label { display: flex; flex-direction: column; gap: 3px; }
[hidden] { display: none !important; }
select, canvas { background: #111; color: #ddd; border: 1px solid #444; }
canvas { cursor: crosshair; }
#stats { white-space: pre-wrap; font: 12px ui-monospace, monospace; color: #9c9; margin: 0; }
#error { color: #f77; white-space: pre-wrap; }
small { color: #888; }
</style></head>
<body>
<div id="view"><img id="frame" alt="the rendered volume" draggable="false"></div>
<div id="panel">
  <strong id="title">scrim serve</strong>
  <label>Transfer function <select id="preset"></select></label>
  <label>Opacity <canvas id="curve" width="264" height="96"></canvas>
    <small>click: add a point · drag: move · double-click: remove</small></label>
  <label>Compositor <select id="compositor"></select></label>
  <label>Size <select id="size"></select></label>
  <label id="timeRow" hidden>Time <input type="range" id="time" min="0" max="0" step="1" value="0">
    <small id="timeLabel"></small></label>
  <label><span><input type="checkbox" id="dof"> depth of field — click the image to focus</span></label>
  <pre id="stats">connecting…</pre>
  <div id="error"></div>
</div>
<script>
"use strict";
const token = new URLSearchParams(location.search).get("token") || "";
const url = (p) => p + (p.includes("?") ? "&" : "?") + "token=" + encodeURIComponent(token);
const $ = (id) => document.getElementById(id);
const img = $("frame"), curve = $("curve"), stats = $("stats");
let view = {}, times = [];
let points = [[0, 0], [1, 1]];
let lastFrame = 0, sending = false, dirty = false, wheelTimer = null;
const submitted = new Map();  // request number → time sent (input-to-pixels latency)
window.scrim = { frames: 0, latencies: [], lastMeta: null, view: () => view };

async function send() {
  if (sending) { dirty = true; return; }  // the newest view goes when the one in flight is answered
  sending = true; dirty = false;
  const t = performance.now();
  try {
    const r = await fetch(url("/view"), { method: "POST", headers: { "Content-Type": "application/json" },
                                          body: JSON.stringify(view) });
    if (r.ok) submitted.set((await r.json()).request, t);
    else if (r.status !== 429) $("error").textContent = await r.text();
  } catch (e) { $("error").textContent = "the server does not answer"; }
  sending = false;
  if (dirty) send();
}

async function frames() {
  for (;;) {
    try {
      const r = await fetch(url("/frame?after=" + lastFrame));
      if (r.status === 200 || r.status === 422) {
        lastFrame = Number(r.headers.get("X-Scrim-Frame"));
        const meta = JSON.parse(r.headers.get("X-Scrim-Meta"));
        if (r.status === 200) {
          const old = img.src, blob = await r.blob();
          window.scrim.lastImage = blob;
          img.src = URL.createObjectURL(blob);
          if (old) URL.revokeObjectURL(old);
          $("error").textContent = "";
        } else { $("error").textContent = meta.error; }
        show(meta);
      } else if (r.status !== 204) { await new Promise((ok) => setTimeout(ok, 500)); }
    } catch (e) { await new Promise((ok) => setTimeout(ok, 500)); }
  }
}

function show(m) {
  const now = performance.now();
  for (const [id, t] of submitted) if (id <= m.request) {
    if (id === m.request) window.scrim.latencies.push(now - t);
    submitted.delete(id);
  }
  window.scrim.frames += 1;
  window.scrim.lastMeta = m;
  const ms = (s) => (1000 * s).toFixed(1) + " ms";
  stats.textContent = m.error ? "" :
    `frame ${m.frame} (view ${m.request}) ${m.width}×${m.height}${m.reduced ? " (reduced while dragging)" : ""}\n` +
    `render ${ms(m.render_s)}  composite ${ms(m.composite_s)}  encode ${ms(m.encode_s)}\n` +
    `${m.format.toUpperCase()} ${(m.bytes / 1024).toFixed(1)} KiB` + (times.length > 1 ? `  step ${m.time_step}` +
    (m.read_s ? ` read in ${ms(m.read_s)}` : "") : "") + "\n" +
    `compositor ${m.compositor}${m.decision ? " — " + m.decision : ""}\n${m.ranks} rank${m.ranks > 1 ? "s" : ""}`;
}

function drawCurve() {
  const c = curve.getContext("2d"), w = curve.width, h = curve.height;
  c.clearRect(0, 0, w, h);
  c.strokeStyle = "#8cf"; c.fillStyle = "rgba(136,204,255,0.15)";
  c.beginPath(); c.moveTo(0, h);
  for (const [x, a] of points) c.lineTo(x * w, h - a * h);
  c.lineTo(w, h); c.fill();
  c.beginPath();
  points.forEach(([x, a], i) => (i ? c.lineTo(x * w, h - a * h) : c.moveTo(x * w, h - a * h)));
  c.stroke();
  c.fillStyle = "#fff";
  for (const [x, a] of points) c.fillRect(x * w - 3, h - a * h - 3, 6, 6);
}
function curveAt(e) {
  const r = curve.getBoundingClientRect();
  return [Math.min(1, Math.max(0, (e.clientX - r.left) / r.width)), Math.min(1, Math.max(0, 1 - (e.clientY - r.top) / r.height))];
}
function nearest(p) {
  let best = -1, d = 0.05;
  points.forEach(([x, a], i) => { const e = Math.hypot(x - p[0], (a - p[1]) / 3); if (e < d) { d = e; best = i; } });
  return best;
}
function setOpacity() { view.opacity = points.flat(); drawCurve(); send(); }
let moving = -1;
curve.addEventListener("pointerdown", (e) => {
  const p = curveAt(e);
  moving = nearest(p);
  if (moving < 0) {
    let i = points.findIndex(([x]) => x > p[0]);
    if (i <= 0) return;
    points.splice(i, 0, p); moving = i; setOpacity();
  }
  curve.setPointerCapture(e.pointerId);
});
curve.addEventListener("pointermove", (e) => {
  if (moving < 0) return;
  const p = curveAt(e), last = points.length - 1;
  const lo = moving === 0 ? 0 : points[moving - 1][0] + 0.005, hi = moving === last ? 1 : points[moving + 1][0] - 0.005;
  points[moving] = [moving === 0 ? 0 : moving === last ? 1 : Math.min(hi, Math.max(lo, p[0])), p[1]];
  setOpacity();
});
curve.addEventListener("pointerup", () => { moving = -1; });
curve.addEventListener("dblclick", (e) => {
  const i = nearest(curveAt(e));
  if (i > 0 && i < points.length - 1) { points.splice(i, 1); setOpacity(); }
});

let drag = null;
img.addEventListener("pointerdown", (e) => {
  drag = { x: e.clientX, y: e.clientY, az: view.azimuth, el: view.elevation, moved: false };
  img.setPointerCapture(e.pointerId); img.classList.add("dragging");
});
img.addEventListener("pointermove", (e) => {
  if (!drag) return;
  const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
  if (!drag.moved && Math.hypot(dx, dy) < 3) return;
  drag.moved = true;
  view.azimuth = drag.az - 0.4 * dx;
  view.elevation = Math.max(-89, Math.min(89, drag.el + 0.4 * dy));
  view.interacting = true;
  send();
});
img.addEventListener("pointerup", (e) => {
  img.classList.remove("dragging");
  if (drag && !drag.moved && $("dof").checked) {
    const r = img.getBoundingClientRect();
    view.focus = [Math.round((e.clientX - r.left) / r.width * (view.width - 1)),
                  Math.round((e.clientY - r.top) / r.height * (view.height - 1))];
  }
  const moved = drag && drag.moved;
  drag = null;
  if (moved || view.focus) { view.interacting = false; send(); }
});
img.addEventListener("wheel", (e) => {
  e.preventDefault();
  view.zoom = Math.max(0.05, Math.min(50, view.zoom * Math.exp(-0.0015 * e.deltaY)));
  view.interacting = true; send();
  clearTimeout(wheelTimer);
  wheelTimer = setTimeout(() => { view.interacting = false; send(); }, 250);
}, { passive: false });
function showTime() {
  const t = view.time_step, value = times[t];
  $("timeLabel").textContent = `step ${t} of ${times.length - 1}` + (value === null ? "" : ` · time ${value}`);
}
// Dragging the slider: reduced frames, each the newest step asked for (no reads queue up); the
// still frame when it is let go.
$("time").addEventListener("input", () => {
  view.time_step = Number($("time").value); showTime(); view.interacting = true; send();
});
$("time").addEventListener("change", () => {
  view.time_step = Number($("time").value); showTime(); view.interacting = false; send();
});
$("dof").addEventListener("change", () => {
  if (!$("dof").checked) { view.focus = null; send(); }
  else { view.focus = [Math.round(view.width / 2), Math.round(view.height / 2)]; send(); }
});
for (const id of ["preset", "compositor", "size"])
  $(id).addEventListener("change", () => {
    if (id === "size") {
      const [w, h] = $("size").value.split("x").map(Number);
      view.width = w; view.height = h; view.focus = view.focus ? null : view.focus; $("dof").checked = false;
      img.style.width = w + "px"; img.style.height = h + "px";
    } else view[id] = $(id).value;
    view.interacting = false; send();
  });

(async () => {
  const r = await fetch(url("/info"));
  if (!r.ok) { stats.textContent = await r.text(); return; }
  const info = await r.json();
  view = info.view; view.interacting = false;
  $("title").textContent = "scrim serve — " + info.volume;
  const fill = (sel, names, chosen) => {
    for (const n of names) { const o = document.createElement("option"); o.textContent = n; sel.appendChild(o); }
    sel.value = chosen;
  };
  fill($("preset"), info.presets, view.preset || "");
  fill($("compositor"), info.compositors, view.compositor);
  const sizes = ["256x256", "512x512", "768x768", "1024x1024"], mine = view.width + "x" + view.height;
  fill($("size"), sizes.includes(mine) ? sizes : [mine, ...sizes], mine);
  img.style.width = view.width + "px"; img.style.height = view.height + "px";
  if (view.opacity) { points = []; for (let i = 0; i < view.opacity.length; i += 2) points.push([view.opacity[i], view.opacity[i + 1]]); }
  $("dof").checked = !!view.focus;
  times = info.series.times.length ? info.series.times : [null];
  if (times.length > 1) {
    $("timeRow").hidden = false;
    $("time").max = String(times.length - 1);
    $("time").value = String(view.time_step);
    showTime();
  }
  drawCurve();
  frames();
})();
</script></body></html>
)PAGE";

}  // namespace scrim::app
