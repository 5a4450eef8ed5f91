// "Display %": a stable subset of the strands. Strand i of tube k is shown when hash(k, i) < pct, so the same strands
// stay on screen as the percentage changes (the subset at 30 % contains the subset at 20 %), and a regroom with
// the same hair count shows the same strands. i counts strands within their tube (outer ones first, as the core
// orders them), so the choice does not depend on which other tubes groomed.
//
// Instead of rebuilding geometry per slider tick, strands are ranked by hash once per groom: the subset at any
// percentage is a prefix of that order (a draw range over a sorted index buffer), or a threshold compared in the
// shader against a per-segment hash attribute.

/** A well-mixed 32-bit hash of (tube, i) (murmur3's finalizer over a combined key). */
export function strandHash32(tube: number, i: number): number {
  let h = (Math.imul(tube + 1, 0x9e3779b1) ^ Math.imul(i + 0x7f4a7c15, 0x85ebca6b)) >>> 0;
  h ^= h >>> 16;
  h = Math.imul(h, 0x85ebca6b);
  h ^= h >>> 13;
  h = Math.imul(h, 0xc2b2ae35);
  h ^= h >>> 16;
  return h >>> 0;
}

/** hash(tube, i) in [0, 1): shown when < percent / 100. */
export function strandHash(tube: number, i: number): number {
  return strandHash32(tube, i) / 4294967296;
}

/** Per strand: its index within its tube (strands of a tube are contiguous, in tube order). */
export function strandIndicesInTube(tube: Uint32Array): Uint32Array {
  const out = new Uint32Array(tube.length);
  let run = 0;
  for (let s = 0; s < tube.length; s++) {
    run = s > 0 && tube[s] === tube[s - 1] ? run + 1 : 0;
    out[s] = run;
  }
  return out;
}

/** Per strand hash values in [0, 1). */
export function strandHashes(tube: Uint32Array): Float32Array {
  const local = strandIndicesInTube(tube);
  const out = new Float32Array(tube.length);
  for (let s = 0; s < tube.length; s++) out[s] = Math.fround(strandHash(tube[s], local[s]));
  // Float32 rounding could lift a value to exactly 1; keep the half-open interval.
  for (let s = 0; s < out.length; s++) if (out[s] >= 1) out[s] = 0.99999994;
  return out;
}

/** Indices of the strands shown at `percent` (0–100), in strand order. */
export function subsetAt(hashes: Float32Array, percent: number): Uint32Array {
  const threshold = percent / 100;
  let count = 0;
  for (let s = 0; s < hashes.length; s++) if (hashes[s] < threshold) count++;
  const out = new Uint32Array(count);
  let k = 0;
  for (let s = 0; s < hashes.length; s++) if (hashes[s] < threshold) out[k++] = s;
  return out;
}

/** Strands up to which rankByHash sorts packed keys: 2²² strand indices beside the 30 bits of a hash below 1. */
const PACKED_STRANDS = 1 << 22;

/**
 * Strand order by ascending hash, ties by strand: the subset at any percentage is a prefix of it. A non-negative
 * float32's bits order as its value, so (bits · 2²² + strand) is an exact double key that a native numeric sort
 * orders; a comparator sort took 210 ms of main thread for 200,000 strands.
 */
export function rankByHash(hashes: Float32Array): Uint32Array {
  const n = hashes.length;
  const order = new Uint32Array(n);
  if (n < PACKED_STRANDS) {
    const bits = new Uint32Array(hashes.buffer, hashes.byteOffset, n);
    const keys = new Float64Array(n);
    for (let s = 0; s < n; s++) keys[s] = bits[s] * PACKED_STRANDS + s;
    keys.sort();
    for (let k = 0; k < n; k++) order[k] = keys[k] % PACKED_STRANDS;
    return order;
  }
  for (let s = 0; s < n; s++) order[s] = s;
  order.sort((a, b) => hashes[a] - hashes[b] || a - b);
  return order;
}

/** How many of the ranked strands are shown at `percent`: the first `count` in rank order. */
export function prefixCount(hashes: Float32Array, order: Uint32Array, percent: number): number {
  const threshold = percent / 100;
  // Binary search over the sorted hashes.
  let lo = 0, hi = order.length;
  while (lo < hi) {
    const mid = (lo + hi) >>> 1;
    if (hashes[order[mid]] < threshold) lo = mid + 1; else hi = mid;
  }
  return lo;
}
