// The participant's results as CSV: one row per answered trial, then the questionnaire.

export const COLUMNS = [
  "participant", "session_started", "phase", "trial", "stimulus_id", "pair_id", "dataset", "view", "condition",
  "projection", "dof", "separation", "separation_bin", "front_side", "answer", "correct", "rt_ms", "device",
  "button", "attempts", "early_presses", "image", "video_error", "display_scale", "user_agent",
];

function cell(v) {
  if (v === null || v === undefined) return "";
  const s = typeof v === "boolean" ? (v ? "1" : "0") : String(v);
  return /[",\n\r]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
}

export function toCsv(rows, columns = COLUMNS) {
  const lines = [columns.join(",")];
  for (const r of rows) lines.push(columns.map((c) => cell(r[c])).join(","));
  return lines.join("\n") + "\n";
}

// jsPsych data -> rows.
export function rowsFrom(values, participant, started) {
  const rows = [];
  const counter = {};
  for (const d of values) {
    if (d.trial_type === "depth-choice") {
      counter[d.phase] = (counter[d.phase] || 0) + 1;
      rows.push({
        participant, session_started: started, phase: d.phase, trial: counter[d.phase], stimulus_id: d.id,
        pair_id: d.pair_id, dataset: d.dataset, view: d.view, condition: d.condition, projection: d.projection,
        dof: d.dof, separation: d.separation, separation_bin: d.separation_bin, front_side: d.front_side,
        answer: d.answer, correct: d.correct, rt_ms: d.rt, device: d.device, button: d.button,
        attempts: d.attempts, early_presses: d.early_presses, image: d.src, video_error: d.video_error,
        display_scale: d.display_scale, user_agent: navigator.userAgent,
      });
    } else if (d.trial_type === "survey-html-form" && d.response) {
      for (const [q, a] of Object.entries(d.response)) {
        rows.push({ participant, session_started: started, phase: "questionnaire", stimulus_id: q,
                    answer: Array.isArray(a) ? a.join(";") : a });
      }
    }
  }
  return rows;
}
