// jsPsych plugin "depth-choice": which of the two circled features is in front?
//
// Shows a stimulus image (or a focal-sweep video) with two ellipses drawn over it (SVG, in the
// image's own pixel coordinates), and takes the answer from the left/right arrow keys or from a
// gamepad (any left button / any right button, polled through navigator.getGamepads()). The
// chosen ellipse changes colour before the trial ends. Response time is measured in ms from
// the moment the image is on screen (for a video: from the moment it has ended; presses during
// the video are ignored and counted).
//
// With require_correct (training), a wrong answer turns the ellipse red, says so, and the trial
// goes on until the front feature is chosen; the data then hold the first answer, whether it was
// correct and the number of attempts.
import { ParameterType } from "jspsych";
import { GamepadPoller, DEFAULT_LEFT, DEFAULT_RIGHT } from "./gamepad.js";

const SVG_NS = "http://www.w3.org/2000/svg";

const info = {
  name: "depth-choice",
  version: "1.0.0",
  parameters: {
    /** Image or video URL. */
    stimulus: { type: ParameterType.STRING, default: undefined },
    /** "image" or "video". */
    kind: { type: ParameterType.STRING, default: "image" },
    /** The stimulus' size in pixels (the ellipses' coordinate system). */
    width: { type: ParameterType.INT, default: 512 },
    height: { type: ParameterType.INT, default: 512 },
    /** {left: {cx, cy, rx, ry}, right: {...}} in stimulus pixels. */
    ellipses: { type: ParameterType.OBJECT, default: undefined },
    /** "left" or "right": where the front feature is (the correct answer). */
    front_side: { type: ParameterType.STRING, default: undefined },
    require_correct: { type: ParameterType.BOOL, default: false },
    /** How long the chosen ellipse shows its new colour before the next trial (ms). */
    feedback_ms: { type: ParameterType.INT, default: 500 },
    keys: { type: ParameterType.OBJECT, default: { left: ["ArrowLeft"], right: ["ArrowRight"] } },
    gamepad: { type: ParameterType.OBJECT, default: { left: DEFAULT_LEFT, right: DEFAULT_RIGHT } },
    ellipse_color: { type: ParameterType.STRING, default: "#ffd600" },
    chosen_color: { type: ParameterType.STRING, default: "#00e5ff" },
    wrong_color: { type: ParameterType.STRING, default: "#ff3b30" },
    ellipse_width: { type: ParameterType.FLOAT, default: 3 },
    /** Background colour around the stimulus, CSS. */
    background: { type: ParameterType.STRING, default: "#808080" },
    /** "integer": the largest whole magnification that fits the window (no resampling blur
     * beyond pixel doubling); "fit": fill the window; a number: that magnification. */
    display_scale: { type: ParameterType.STRING, default: "integer" },
    prompt: { type: ParameterType.HTML_STRING, default: "" },
    /** Shown under the stimulus of a video once it has ended. */
    video_prompt: { type: ParameterType.HTML_STRING, default: "Which circled feature is in front? ← left · right →" },
    /** Copied into the trial's data (stimulus id, condition, dataset, ...). */
    meta: { type: ParameterType.OBJECT, default: {} },
  },
  data: {
    answer: { type: ParameterType.STRING },
    correct: { type: ParameterType.BOOL },
    rt: { type: ParameterType.INT },
    device: { type: ParameterType.STRING },
    button: { type: ParameterType.STRING },
    attempts: { type: ParameterType.INT },
    early_presses: { type: ParameterType.INT },
    video_error: { type: ParameterType.STRING },
  },
};

export function displayScale(setting, w, h, vw, vh) {
  const fit = Math.min((vw * 0.94) / w, (vh * 0.82) / h);
  if (setting === "fit") return Math.max(fit, 0.1);
  const n = Number(setting);
  if (Number.isFinite(n) && n > 0) return n;
  return fit >= 1 ? Math.floor(fit) : fit; // "integer"; a window smaller than the image: shrink
}

class DepthChoicePlugin {
  static info = info;

  constructor(jsPsych) {
    this.jsPsych = jsPsych;
  }

  trial(display_element, trial) {
    const w = trial.width, h = trial.height;
    const scale = displayScale(trial.display_scale, w, h, window.innerWidth, window.innerHeight);
    display_element.innerHTML = "";
    const root = document.createElement("div");
    root.className = "dc-root";
    root.dataset.phase = trial.meta.phase || "";
    root.dataset.stimulusId = trial.meta.id || "";
    root.dataset.kind = trial.kind;
    root.dataset.state = "loading";
    const stage = document.createElement("div");
    stage.className = "dc-stage";
    stage.style.width = `${Math.round(w * scale)}px`;
    stage.style.height = `${Math.round(h * scale)}px`;
    stage.style.background = trial.background;
    let media;
    if (trial.kind === "video") {
      media = document.createElement("video");
      media.muted = true;
      media.playsInline = true;
      media.preload = "auto";
      media.controls = false;
      media.disablePictureInPicture = true;
      let src = trial.stimulus;
      try {
        const buffered = this.jsPsych.pluginAPI.getVideoBuffer(trial.stimulus);
        if (buffered) src = buffered;
      } catch (e) {
        /* not preloaded */
      }
      media.src = src;
    } else {
      media = document.createElement("img");
      media.alt = "";
      media.draggable = false;
      media.src = trial.stimulus;
    }
    media.className = "dc-media";
    media.style.width = "100%";
    media.style.height = "100%";
    stage.appendChild(media);

    const svg = document.createElementNS(SVG_NS, "svg");
    svg.setAttribute("class", "dc-overlay");
    svg.setAttribute("viewBox", `0 0 ${w} ${h}`);
    svg.setAttribute("preserveAspectRatio", "none");
    const shapes = {};
    for (const side of ["left", "right"]) {
      const e = trial.ellipses[side];
      const el = document.createElementNS(SVG_NS, "ellipse");
      el.setAttribute("cx", e.cx);
      el.setAttribute("cy", e.cy);
      el.setAttribute("rx", e.rx);
      el.setAttribute("ry", e.ry);
      el.setAttribute("fill", "none");
      el.setAttribute("stroke", trial.ellipse_color);
      // The stroke width in screen pixels whatever the magnification.
      el.setAttribute("stroke-width", trial.ellipse_width / scale);
      el.setAttribute("data-side", side);
      el.setAttribute("data-color", "normal");
      svg.appendChild(el);
      shapes[side] = el;
    }
    stage.appendChild(svg);
    root.appendChild(stage);
    const prompt = document.createElement("div");
    prompt.className = "dc-prompt";
    prompt.innerHTML = trial.kind === "video" ? "" : trial.prompt;
    root.appendChild(prompt);
    const feedback = document.createElement("div");
    feedback.className = "dc-feedback";
    root.appendChild(feedback);
    display_element.appendChild(root);

    const state = {
      onset: null, accepting: false, done: false, attempts: 0, first: null, early: 0, videoError: null,
    };
    let keyboardListener = null;
    const keys = trial.keys || {};
    const leftKeys = (keys.left || ["ArrowLeft"]).map((k) => k.toLowerCase());
    const rightKeys = (keys.right || ["ArrowRight"]).map((k) => k.toLowerCase());

    const paint = (side, color, tag) => {
      shapes[side].setAttribute("stroke", color);
      shapes[side].setAttribute("data-color", tag);
    };

    // Presses before responses are accepted (during a video) are counted, not answers.
    const earlyKeys = (ev) => {
      if (state.onset !== null || state.done) return;
      const k = String(ev.key).toLowerCase();
      if (leftKeys.includes(k) || rightKeys.includes(k)) state.early += 1;
    };
    document.addEventListener("keydown", earlyKeys);

    const finish = () => {
      document.removeEventListener("keydown", earlyKeys);
      if (keyboardListener) this.jsPsych.pluginAPI.cancelKeyboardResponse(keyboardListener);
      poller.stop();
      const first = state.first;
      this.jsPsych.finishTrial({
        ...trial.meta,
        stimulus: trial.stimulus,
        answer: first ? first.side : null,
        correct: first ? first.side === trial.front_side : null,
        rt: first ? first.rt : null,
        device: first ? first.device : null,
        button: first ? String(first.button) : null,
        attempts: state.attempts,
        final_rt: state.last ? state.last.rt : null,
        early_presses: state.early,
        video_error: state.videoError,
        display_scale: scale,
      });
    };

    const respond = (side, device, button, time) => {
      if (state.done) return;
      if (!state.accepting) {
        if (!state.onset) state.early += 1; // before the image was on screen / the video ended
        return;
      }
      const rt = Math.max(0, Math.round(time - state.onset));
      state.attempts += 1;
      const answer = { side, device, button, rt };
      if (!state.first) state.first = answer;
      state.last = answer;
      const correct = side === trial.front_side;
      if (trial.require_correct && !correct) {
        state.accepting = false;
        paint(side, trial.wrong_color, "wrong");
        root.dataset.state = "wrong";
        feedback.textContent = "Not quite: that feature is behind. Look again and choose the one in front.";
        this.jsPsych.pluginAPI.setTimeout(() => {
          paint(side, trial.ellipse_color, "normal");
          root.dataset.state = "responding";
          state.accepting = true;
        }, Math.max(300, trial.feedback_ms));
        return;
      }
      state.done = true;
      state.accepting = false;
      paint(side, trial.chosen_color, "chosen");
      root.dataset.state = "answered";
      root.dataset.answer = side;
      if (trial.require_correct) {
        feedback.textContent = "Correct.";
        feedback.classList.add("dc-ok");
      }
      this.jsPsych.pluginAPI.setTimeout(finish, trial.feedback_ms);
    };

    const poller = new GamepadPoller({
      left: (trial.gamepad && trial.gamepad.left) || DEFAULT_LEFT,
      right: (trial.gamepad && trial.gamepad.right) || DEFAULT_RIGHT,
      onPress: ({ side, button, time }) => respond(side, "gamepad", button, time),
    });

    const beginResponses = () => {
      if (state.onset !== null || state.done) return;
      state.onset = performance.now();
      state.accepting = true;
      root.dataset.state = "responding";
      keyboardListener = this.jsPsych.pluginAPI.getKeyboardResponse({
        callback_function: (info) => {
          const k = String(info.key).toLowerCase();
          const side = leftKeys.includes(k) ? "left" : rightKeys.includes(k) ? "right" : null;
          if (side) respond(side, "keyboard", info.key, state.onset + info.rt);
        },
        valid_responses: [...leftKeys, ...rightKeys],
        rt_method: "performance",
        persist: true,
        allow_held_key: false,
      });
    };

    poller.start();
    if (trial.kind === "video") {
      root.dataset.state = "playing";
      media.addEventListener("ended", () => {
        prompt.innerHTML = trial.video_prompt;
        // Two frames after the end so that the last frame is on screen.
        requestAnimationFrame(() => requestAnimationFrame(beginResponses));
      });
      media.addEventListener("error", () => {
        state.videoError = media.error ? `code ${media.error.code}` : "error";
        prompt.innerHTML = "The video could not be played. " + trial.video_prompt;
        beginResponses();
      });
      const played = media.play();
      if (played && played.catch) {
        played.catch((err) => {
          state.videoError = String(err);
          prompt.innerHTML = "The video could not start. " + trial.video_prompt;
          beginResponses();
        });
      }
    } else {
      const shown = () => requestAnimationFrame(() => requestAnimationFrame(beginResponses));
      const ready = media.decode ? media.decode() : Promise.resolve();
      ready.then(shown, shown);
    }
  }
}

export default DepthChoicePlugin;
