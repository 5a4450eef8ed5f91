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

/** Digits of the radix sort in rankByHash: 15 bits, two passes for a hash below 1 (its float bits are < 2³⁰). */
const RADIX_BITS = 15;
const RADIX = 1 << RADIX_BITS;

/**
 * Strand order by ascending hash, ties by strand: the subset at any percentage is a prefix of it. A non-negative
 * float32's bits order as its value, so a least-significant-digit radix sort of the bits, which is stable and starts
 * from strand order, gives exactly that order in a few passes (a numeric sort of packed double keys took 43 ms of
 * main thread a restyle for the 240,000 strands of the sample at 4000 hairs per tube; a comparator sort 210 ms for
 * 200,000). Hashes that are negative or NaN (never strandHashes') go to the comparator sort.
 */
export function rankByHash(hashes: Float32Array): Uint32Array {
  const n = hashes.length;
  const bits = new Uint32Array(hashes.buffer, hashes.byteOffset, n);
  let max = 0;
  for (let s = 0; s < n; s++) max = Math.max(max, bits[s]);
  if (max > 0x7f800000) {  // a negative float or a NaN: its bits do not order as its value
    const order = new Uint32Array(n);
    for (let s = 0; s < n; s++) order[s] = s;
    order.sort((a, b) => hashes[a] - hashes[b] || a - b);
    return order;
  }
  let keys = Uint32Array.from(bits);
  let order = new Uint32Array(n);
  for (let s = 0; s < n; s++) order[s] = s;
  let nextKeys = new Uint32Array(n);
  let nextOrder = new Uint32Array(n);
  const start = new Uint32Array(RADIX);
  for (let shift = 0; shift < 32 && max >>> shift !== 0; shift += RADIX_BITS) {
    start.fill(0);
    for (let s = 0; s < n; s++) start[(keys[s] >>> shift) & (RADIX - 1)]++;
    for (let d = 0, at = 0; d < RADIX; d++) {
      const c = start[d];
      start[d] = at;
      at += c;
    }
    for (let s = 0; s < n; s++) {
      const key = keys[s];
      const at = start[(key >>> shift) & (RADIX - 1)]++;
      nextKeys[at] = key;
      nextOrder[at] = order[s];
    }
    [keys, nextKeys] = [nextKeys, keys];
    [order, nextOrder] = [nextOrder, order];
  }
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
