// jsPsych plugin "html-continue": a page of text that the participant leaves with a key
// (Space, Enter or →) or any gamepad button, so that a gamepad-only participant can go on.
import { ParameterType } from "jspsych";
import { GamepadPoller } from "./gamepad.js";

const info = {
  name: "html-continue",
  version: "1.0.0",
  parameters: {
    html: { type: ParameterType.HTML_STRING, default: "" },
    keys: { type: ParameterType.KEYS, default: [" ", "Enter", "ArrowRight"] },
    gamepad: { type: ParameterType.BOOL, default: true },
    /** Input is ignored for this long (ms) so that a press meant for the page before does not skip this one. */
    min_time_ms: { type: ParameterType.INT, default: 400 },
    footer: { type: ParameterType.HTML_STRING, default: "Press the space bar or any gamepad button to continue." },
    page: { type: ParameterType.STRING, default: "" },
  },
  data: { rt: { type: ParameterType.INT }, device: { type: ParameterType.STRING } },
};

class HtmlContinuePlugin {
  static info = info;

  constructor(jsPsych) {
    this.jsPsych = jsPsych;
  }

  trial(display_element, trial) {
    display_element.innerHTML = `<div class="hc-page" data-page="${trial.page}">${trial.html}` +
      `<p class="hc-footer">${trial.footer}</p></div>`;
    const start = performance.now();
    let done = false;
    const end = (device) => {
      if (done || performance.now() - start < trial.min_time_ms) return;
      done = true;
      poller.stop();
      this.jsPsych.pluginAPI.cancelKeyboardResponse(listener);
      this.jsPsych.finishTrial({ rt: Math.round(performance.now() - start), device, page: trial.page });
    };
    const poller = new GamepadPoller({ onAny: () => end("gamepad") });
    if (trial.gamepad) poller.start();
    const listener = this.jsPsych.pluginAPI.getKeyboardResponse({
      callback_function: () => end("keyboard"),
      valid_responses: trial.keys,
      rt_method: "performance",
      persist: true,
      allow_held_key: false,
    });
  }
}

export default HtmlContinuePlugin;
