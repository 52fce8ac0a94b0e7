// The depth-of-field study (dissertation ch. 3, sec. 3.4.5) as a jsPsych experiment.
//
// Everything comes from the manifest the generator wrote (stimuli/manifest.json by default,
// ?manifest=URL to choose another): the trials of each phase, the ellipses, the ground truth,
// and settings (keys, gamepad buttons, colours, orders). The procedure:
//   participant id -> instructions -> static training (every training image must be answered
//   correctly) -> static trials (randomised) -> dynamic training (the moving focal plane
//   explained, a training video) -> dynamic trials (answered after each video ends) ->
//   closing questionnaire -> results saved (server) and downloaded (CSV).
// URL parameters: participant=ID (pre-fills the id), manifest=URL.
import { initJsPsych } from "jspsych";
import PreloadPlugin from "@jspsych/plugin-preload";
import SurveyHtmlFormPlugin from "@jspsych/plugin-survey-html-form";
import DepthChoicePlugin from "./plugin-depth-choice.js";
import HtmlContinuePlugin from "./plugin-html-continue.js";
import { askParticipant } from "./participant.js";
import SaveResultsPlugin from "./plugin-save-results.js";
import { orderTrials } from "./order.js";
import { rowsFrom, toCsv } from "./results.js";

const params = new URLSearchParams(window.location.search);
const manifestUrl = params.get("manifest") || "stimuli/manifest.json";

function resolve(base, rel) {
  return new URL(rel, new URL(base, window.location.href)).href;
}

function css(rgb) {
  const c = (rgb || [0.5, 0.5, 0.5]).map((v) => Math.round(Math.min(1, Math.max(0, v)) * 255));
  return `rgb(${c[0]},${c[1]},${c[2]})`;
}

const KEYS_TEXT = "the <b>←</b> arrow key or any button on the <b>left</b> of the gamepad for the left feature, " +
  "the <b>→</b> arrow key or any button on the <b>right</b> of the gamepad for the right feature";

const QUESTIONNAIRE = `
  <div class="q-form">
  <p><label>Age <select name="age" required><option value="">—</option><option>15-20</option><option>21-30</option>
     <option>31-40</option><option>41-50</option><option>51-60</option><option>over 60</option></select></label></p>
  <p><label>Gender <select name="gender"><option value="">—</option><option>female</option><option>male</option>
     <option>other</option><option>prefer not to say</option></select></label></p>
  <p><label>Do you wear glasses or contact lenses? <select name="glasses"><option value="">—</option><option>no</option>
     <option>glasses</option><option>contact lenses</option></select></label></p>
  <p><label>Are you colour blind? <select name="color_blind"><option value="">—</option><option>no</option>
     <option>yes</option><option>don't know</option></select></label></p>
  <p><label>Handedness <select name="handedness"><option value="">—</option><option>right</option><option>left</option>
     <option>both</option></select></label></p>
  <p><label>Experience with volume rendering <select name="vr_experience"><option value="">—</option><option>none</option>
     <option>seen it</option><option>use it</option><option>develop it</option></select></label></p>
  <p><label>How hard was telling which feature is in front? (1 easy - 5 hard)
     <input name="difficulty" type="number" min="1" max="5"></label></p>
  <p><label>How did you decide which feature was in front?<br><textarea name="strategy" rows="3" cols="60"></textarea></label></p>
  <p><label>Did the moving focus (videos) help? How?<br><textarea name="videos" rows="3" cols="60"></textarea></label></p>
  <p><label>Any other comments<br><textarea name="comments" rows="3" cols="60"></textarea></label></p>
  </div>`;

async function main() {
  const status = document.getElementById("status");
  let manifest;
  try {
    const r = await fetch(manifestUrl, { cache: "no-store" });
    if (!r.ok) throw new Error(`HTTP ${r.status}`);
    manifest = await r.json();
  } catch (e) {
    status.textContent = `Could not load the stimulus manifest ${manifestUrl} (${e.message}). ` +
      "Generate stimuli (python3 study/generate_stimuli.py CONFIG) and start scripts/study-serve --stimuli DIR.";
    status.dataset.error = "manifest";
    return;
  }
  if (status) status.remove();
  const S = manifest.settings || {};
  const started = new Date().toISOString();
  let participant = params.get("participant") || "";

  const jsPsych = initJsPsych({
    display_element: "experiment",
    on_trial_finish: () => {
      try {
        if (participant) localStorage.setItem(`dof-study-backup-${participant}`, csv());
      } catch (e) {
        /* storage unavailable or full */
      }
    },
  });
  const csv = () => toCsv(rowsFrom(jsPsych.data.get().values(), participant, started));
  window.__study = { jsPsych, manifest, csv, get participant() { return participant; } };

  const all = manifest.trials.map((t) => ({ ...t, url: resolve(manifestUrl, t.src) }));
  const phase = (p) => all.filter((t) => t.phase === p).sort((a, b) => a.order - b.order);
  const trainingStatic = phase("training_static");
  const trainingDynamic = phase("training_dynamic");
  const staticTrials = phase("static");
  const dynamicTrials = phase("dynamic");

  const choice = (t, extra = {}) => ({
    type: DepthChoicePlugin,
    stimulus: t.url,
    kind: t.kind,
    width: t.width,
    height: t.height,
    ellipses: t.ellipses,
    front_side: t.front_side,
    feedback_ms: S.feedback_ms ?? 500,
    keys: S.keys ?? { left: ["ArrowLeft"], right: ["ArrowRight"] },
    gamepad: S.gamepad ?? { left: [4, 6, 8, 10, 12, 13, 14], right: [0, 1, 2, 3, 5, 7, 9, 11, 15] },
    ellipse_color: S.ellipse_color ?? "#ffd600",
    chosen_color: S.chosen_color ?? "#00e5ff",
    wrong_color: S.wrong_color ?? "#ff3b30",
    ellipse_width: S.ellipse_width ?? 3,
    background: css(t.background),
    display_scale: String(S.display_scale ?? "integer"),
    meta: { id: t.id, phase: t.phase, pair_id: t.pair_id, dataset: t.dataset, view: t.view, condition: t.condition,
            projection: t.projection, dof: t.dof, separation: t.separation, separation_bin: t.separation_bin,
            front_side: t.front_side, src: t.src },
    ...extra,
  });
  const page = (name, html, footer) => ({ type: HtmlContinuePlugin, page: name, html,
                                          ...(footer ? { footer } : {}) });

  // The participant id first (outside jsPsych): the trial orders are seeded by it.
  participant = await askParticipant(document.getElementById("experiment"), participant);

  const timeline = [];
  timeline.push({
    type: PreloadPlugin,
    images: all.filter((t) => t.kind === "image").map((t) => t.url),
    video: all.filter((t) => t.kind === "video").map((t) => t.url),
    show_progress_bar: true,
    message: "Loading the images and videos…",
    continue_after_error: true,
  });
  timeline.push(page("welcome", `<h2>Which feature is in front?</h2>
    <p>You will see volume renderings — images of 3-D data such as scans and simulations. In each image two
    features are circled, one on the left and one on the right. They lie at different depths.</p>
    <p>Your task: decide which of the two circled features is <b>closer to you</b> (in front), and answer as
    accurately and as quickly as you can.</p>`));
  timeline.push(page("input", `<h2>How to answer</h2><p>Use ${KEYS_TEXT}.</p>
    <p>The circle of the feature you choose changes colour, then the next image appears.</p>`));
  if (trainingStatic.length) {
    timeline.push(page("training", `<h2>Training</h2><p>First, ${trainingStatic.length} training images. Some are
      rendered with depth of field (parts of the image are blurred), some without. For these you must find the
      right answer before going on: if you choose the feature behind, its circle turns red; look again.</p>`));
    for (const t of trainingStatic) timeline.push(choice(t, { require_correct: true }));
  }
  if (staticTrials.length) {
    timeline.push(page("static", `<h2>The experiment</h2><p>Now the ${staticTrials.length} images of the
      experiment. From here on every answer counts as it is: there is no second try and no feedback.</p>
      <p>Be as accurate and as quick as you can.</p>`));
    const order = orderTrials(staticTrials, S.static_order || "shuffle", participant, "static",
                              (t) => `${t.dataset}|${t.condition}`);
    const breakEvery = S.break_every ?? 50;
    order.forEach((t, i) => {
      if (breakEvery > 0 && i > 0 && i % breakEvery === 0) {
        timeline.push(page(`break-${i}`, `<h2>A short break</h2><p>${i} of ${order.length} images done.
          Rest your eyes for a moment.</p>`));
      }
      timeline.push(choice(t));
    });
  }
  if (dynamicTrials.length || trainingDynamic.length) {
    timeline.push(page("dynamic", `<h2>Part two: moving focus</h2><p>Now you will see short videos. In each, the
      focus moves through the data: from the front to the back, then back to the front. What is in focus looks
      sharp; what is not looks blurred.</p><p>The feature that becomes sharp <b>first</b> is the one in front.</p>
      <p>Watch each video to the end; then answer with ${KEYS_TEXT}. Answers during the video are not taken.</p>`));
    for (const t of trainingDynamic) timeline.push(choice(t, { require_correct: true }));
    if (dynamicTrials.length) {
      timeline.push(page("dynamic-start", `<h2>Videos</h2><p>Now the ${dynamicTrials.length} videos of the
        experiment. Again every answer counts as it is.</p>`));
      const order = orderTrials(dynamicTrials, S.dynamic_order || "shuffle", participant, "dynamic", (t) => t.dataset);
      for (const t of order) timeline.push(choice(t));
    }
  }
  if (S.questionnaire !== false) {
    timeline.push({ type: SurveyHtmlFormPlugin, preamble: "<h2>A few questions to finish</h2>", html: QUESTIONNAIRE,
                    button_label: "Finish", autofocus: "" });
  }
  timeline.push({ type: SaveResultsPlugin, participant, csv });
  await jsPsych.run(timeline);
}

main();
