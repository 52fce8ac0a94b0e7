// jsPsych plugin "save-results": the participant's CSV goes to the kit's server (which keeps
// it in its results folder and never overwrites a file) and is downloaded by the browser too.
import { ParameterType } from "jspsych";

const info = {
  name: "save-results",
  version: "1.0.0",
  parameters: {
    participant: { type: ParameterType.STRING, default: "" },
    /** A function returning the CSV text. */
    csv: { type: ParameterType.FUNCTION, default: () => "" },
    api: { type: ParameterType.STRING, default: "api/results" },
    download: { type: ParameterType.BOOL, default: true },
    html: { type: ParameterType.HTML_STRING, default: "<h2>Thank you!</h2><p>The experiment is over.</p>" },
  },
  data: { saved_as: { type: ParameterType.STRING } },
};

export function downloadText(name, text, type = "text/csv") {
  const blob = new Blob([text], { type });
  const url = URL.createObjectURL(blob);
  const a = document.createElement("a");
  a.href = url;
  a.download = name;
  a.className = "download-link";
  a.textContent = `Download ${name} again`;
  return { a, url };
}

class SaveResultsPlugin {
  static info = info;

  constructor(jsPsych) {
    this.jsPsych = jsPsych;
  }

  // Not async: jsPsych would end the trial (and the experiment) when its promise resolved; this
  // page stays until the experimenter closes the window.
  trial(display_element, trial) {
    this.save(display_element, trial);
  }

  async save(display_element, trial) {
    const text = trial.csv();
    const name = `${trial.participant}.csv`;
    display_element.innerHTML = `<div class="save-page">${trial.html}<p id="save-status" data-status="saving">Saving…</p></div>`;
    const status = display_element.querySelector("#save-status");
    let saved = null;
    try {
      const r = await fetch(`${trial.api}?participant=${encodeURIComponent(trial.participant)}`, {
        method: "POST",
        headers: { "Content-Type": "text/csv; charset=utf-8" },
        body: text,
      });
      const j = await r.json().catch(() => ({}));
      if (r.ok && j.saved_as) {
        saved = j.saved_as;
        status.dataset.status = "saved";
        status.textContent = j.renamed
          ? `Saved as ${saved} (a file for ${trial.participant} existed already and was left alone).`
          : `Saved as ${saved}.`;
      } else {
        status.dataset.status = "failed";
        status.textContent = `The server did not save the results (${j.error || r.status}); keep the downloaded file.`;
      }
    } catch (e) {
      status.dataset.status = "offline";
      status.textContent = "No results server: keep the downloaded file.";
    }
    if (trial.download) {
      const { a } = downloadText(name, text);
      display_element.querySelector(".save-page").appendChild(a);
      a.click();
    }
    try {
      localStorage.removeItem(`dof-study-backup-${trial.participant}`);
    } catch (e) {
      /* storage unavailable */
    }
    // The last page: it stays until the experimenter closes the window.
    window.__studyFinished = { saved_as: saved, csv: text };
  }
}

export default SaveResultsPlugin;
