// Gamepad input by polling navigator.getGamepads() (the Gamepad API has no button events).
//
// "Any of the left buttons selects the left feature, any of the right buttons the right one"
// (sec. 3.4.3). With the standard mapping (https://w3c.github.io/gamepad/#remapping) the left
// half of a pad is buttons 4 (left shoulder), 6 (left trigger), 8 (select/back), 10 (left stick),
// 12-14 (d-pad up, down, left); the right half 0-3 (face buttons), 5, 7, 9 (start), 11, 15
// (d-pad right). The lists come from the manifest's settings.gamepad, so a pad with another
// layout is one edit away.
//
// A press counts on the transition from released to pressed, so a button still held from the
// previous trial does not answer the next one. The press time is the pad's own timestamp when
// it lies in the trial's time line (Chrome reports it on the performance.now() clock), else the
// moment the poll saw it.

export const DEFAULT_LEFT = [4, 6, 8, 10, 12, 13, 14];
export const DEFAULT_RIGHT = [0, 1, 2, 3, 5, 7, 9, 11, 15];

function pressedOf(button) {
  if (button == null) return false;
  if (typeof button === "object") return Boolean(button.pressed) || (button.value ?? 0) > 0.5;
  return button > 0.5; // very old implementations: plain numbers
}

export function readPads() {
  if (typeof navigator === "undefined" || typeof navigator.getGamepads !== "function") return [];
  let pads;
  try {
    pads = navigator.getGamepads();
  } catch (e) {
    return [];
  }
  return Array.from(pads || []).filter((p) => p && p.connected !== false);
}

export class GamepadPoller {
  // onPress({side, button, pad, time}) for mapped buttons; onAny({button, pad, time}) for every
  // newly pressed button (for "press any button to continue" screens).
  constructor({ left = DEFAULT_LEFT, right = DEFAULT_RIGHT, onPress = null, onAny = null, intervalMs = 4 } = {}) {
    this.left = new Set(left);
    this.right = new Set(right);
    this.onPress = onPress;
    this.onAny = onAny;
    this.intervalMs = intervalMs;
    this.prev = new Map(); // pad index -> array of pressed booleans
    this.timer = null;
    this.raf = null;
    this.startTime = 0;
  }

  start() {
    this.stop();
    this.startTime = performance.now();
    // What is held now is not a press.
    for (const pad of readPads()) this.prev.set(pad.index, pad.buttons.map(pressedOf));
    const tick = () => this.poll();
    this.timer = setInterval(tick, this.intervalMs);
    const frame = () => {
      this.poll();
      this.raf = requestAnimationFrame(frame);
    };
    if (typeof requestAnimationFrame === "function") this.raf = requestAnimationFrame(frame);
  }

  stop() {
    if (this.timer !== null) clearInterval(this.timer);
    if (this.raf !== null && typeof cancelAnimationFrame === "function") cancelAnimationFrame(this.raf);
    this.timer = null;
    this.raf = null;
  }

  poll() {
    const now = performance.now();
    for (const pad of readPads()) {
      const state = pad.buttons.map(pressedOf);
      const before = this.prev.get(pad.index) || [];
      this.prev.set(pad.index, state);
      for (let i = 0; i < state.length; i++) {
        if (!state[i] || before[i]) continue;
        const ts = typeof pad.timestamp === "number" ? pad.timestamp : NaN;
        const time = ts >= this.startTime && ts <= now ? ts : now;
        if (this.onAny) this.onAny({ button: i, pad, time });
        const side = this.left.has(i) ? "left" : this.right.has(i) ? "right" : null;
        if (side && this.onPress) this.onPress({ side, button: i, pad, time });
        if (this.timer === null) return; // a callback stopped the poller
      }
    }
  }
}
