// Seeded trial orders: the same participant id always gets the same order.

export function hashString(s) {
  let h = 2166136261 >>> 0; // FNV-1a
  for (let i = 0; i < s.length; i++) {
    h ^= s.charCodeAt(i);
    h = Math.imul(h, 16777619) >>> 0;
  }
  return h >>> 0;
}

export function mulberry32(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

export function shuffle(items, rand) {
  const a = items.slice();
  for (let i = a.length - 1; i > 0; i--) {
    const j = Math.floor(rand() * (i + 1));
    [a[i], a[j]] = [a[j], a[i]];
  }
  return a;
}

// A shuffle in which no two neighbours share key(item) where that can be avoided (the
// dissertation's "not all images under one condition or of one dataset following each other").
export function constrainedShuffle(items, rand, key) {
  const pool = shuffle(items, rand);
  const out = [];
  while (pool.length) {
    const prev = out.length ? key(out[out.length - 1]) : null;
    const counts = new Map();
    for (const it of pool) counts.set(key(it), (counts.get(key(it)) || 0) + 1);
    let best = -1;
    for (let i = 0; i < pool.length; i++) {
      if (key(pool[i]) === prev) continue;
      if (best < 0 || counts.get(key(pool[i])) > counts.get(key(pool[best]))) best = i;
    }
    if (best < 0) best = 0;
    out.push(pool.splice(best, 1)[0]);
  }
  return out;
}

export function orderTrials(trials, mode, participant, salt, key) {
  if (mode === "fixed") return trials.slice().sort((a, b) => a.order - b.order);
  return constrainedShuffle(trials, mulberry32(hashString(`${participant}|${salt}`)), key);
}
