// The display path's expansion on the CPU (docs/method.md §12d): the shown strands' points computed in
// JavaScript from the same descriptions and the same gathered vertices (gpuStrands.ts) the shader takes, by the
// same formula. For a software rasterizer: there the "GPU" is this CPU too, and SwiftShader ran the shader at
// about 2 µs a vertex (0.9–1.3 s for the 580,000 vertices of the sample at 4000 hairs, 20 % shown), where this
// loop takes a few tens of ns a point.
import { EXPANSION_RECORD_WORDS, EXPANSION_TABLE_STEPS, SOURCE_EXPLICIT, phaseTable, type TubeExpansion } from '../core/expansion';
import { REF_SUM_T, runSteps, type DisplayVertices } from './gpuStrands';

let phases: Float32Array | null = null;

/** t as a position on the description's tables (EXPANSION_TABLE_STEPS + 1 nodes), clamped; NaN → 0. */
function tableX(t: number): number {
  const x = t * EXPANSION_TABLE_STEPS;
  return x > 0 ? (x < EXPANSION_TABLE_STEPS ? x : EXPANSION_TABLE_STEPS) : 0;
}

/** One frizz noise's (a_k, b_k), k < 3, from its draw words, into `out` at `at`. */
function noise(e: TubeExpansion, lo: number, hi: number, out: Float64Array, at: number): void {
  const table = phases ??= phaseTable();
  const w0 = (e.fade[0] * (0.5 + (lo & 255) / 256)) / 1;
  const w1 = (e.fade[1] * (0.5 + ((lo >>> 8) & 255) / 256)) / 2;
  const w2 = (e.fade[2] * (0.5 + ((lo >>> 16) & 255) / 256)) / 3;
  const norm = Math.SQRT1_2 / (w0 + w1 + w2);
  const w = [w0, w1, w2];
  for (let k = 0; k < 3; k++) {
    const ph = (hi >>> (22 - 10 * k)) & 1023;
    out[at + 2 * k] = norm * w[k] * table[2 * ph];
    out[at + 2 * k + 1] = norm * w[k] * table[2 * ph + 1];
  }
}

/**
 * The points (xyz) and t of every gathered vertex (gatherDisplayVertices: its refs name the set of `sets`, in the
 * buffers' strand order, and the point), strand by strand, from the descriptions alone; and their widths into
 * `widthOut` when given (the description's width table at t, an explicit strand's own widths): new strands'
 * ribbons cannot take the widths on screen.
 */
export function expandVerticesOnCpu(
  sets: readonly TubeExpansion[], vertices: DisplayVertices, positions: Float32Array, tOut: Float32Array,
  widthOut?: Float32Array,
): void {
  runSteps(expandVerticesOnCpuSteps(sets, vertices, positions, tOut, widthOut));
}

/** Strands per step of expandVerticesOnCpuSteps (a few ms). */
const EXPAND_STEP = 1024;

/**
 * expandVerticesOnCpu as steps (a yield every EXPAND_STEP strands), for expanding between frames; from vertex
 * `from` (a strand's first), at most `strandLimit` strands. Returns the vertex it stopped at (the next strand's first).
 */
export function* expandVerticesOnCpuSteps(
  sets: readonly TubeExpansion[], vertices: DisplayVertices, positions: Float32Array, tOut: Float32Array,
  widthOut?: Float32Array, from = 0, strandLimit = Infinity,
): Generator<void, number, void> {
  let strands = 0;
  const ab = new Float64Array(12);
  let cum = new Float64Array(64);
  const count = vertices.t.length;
  let v = from;
  while (v < count && strands < strandLimit) {
    const setWord = vertices.refs[2 * v];
    const e = sets[setWord & 0x7fffffff];
    const P = e.points;
    const s = Math.floor(vertices.refs[2 * v + 1] / P);
    const rec = s * EXPANSION_RECORD_WORDS;
    const source = e.recordInts[rec + 2];
    if (source === SOURCE_EXPLICIT) {
      let lo = 0, hi = e.explicitStrands.length;  // its index among the explicit strands
      while (lo < hi) {
        const mid = (lo + hi) >> 1;
        if (e.explicitStrands[mid] < s) lo = mid + 1;
        else hi = mid;
      }
      positions.set(e.explicitPositions.subarray(lo * P * 3, (lo + 1) * P * 3), 3 * v);
      tOut.set(e.explicitT.subarray(lo * P, (lo + 1) * P), v);
      widthOut?.set(e.explicitWidth.subarray(lo * P, (lo + 1) * P), v);
      v += P;
      if (++strands % EXPAND_STEP === 0) yield;
      continue;
    }
    const piece = (e.records[rec + 3] >>> 24) * 3;
    // The piece's n and section offsets are exact integers stored as floats: ints here (typed-array indices).
    const n = e.pieces[piece] | 0, ring = e.pieces[piece + 1] | 0, axis = e.pieces[piece + 2] | 0;
    const r = e.recordFloats[rec];
    let o0 = ring + source * P * 3, o1 = o0, f = 0;
    if (source < 0) {
      const a = (e.recordFloats[rec + 1] * n) / (2 * Math.PI);
      const fl = Math.floor(a);
      f = a - fl;
      const j0 = (((fl % n) + n) % n) | 0;
      o0 = ring + j0 * P * 3;
      o1 = ring + ((j0 + 1) % n) * P * 3;
    }
    const R = e.ringStrands, C = e.axis, g0 = 1 - f;
    // Base points straight into the output.
    const out0 = 3 * v;
    if (source >= 0) {
      positions.set(R.subarray(o0, o0 + 3 * P), out0);
    } else {
      for (let k = 0; k < 3 * P; k++) {
        const c = C[axis + k];
        positions[out0 + k] = c + r * (g0 * R[o0 + k] + f * R[o1 + k] - c);
      }
    }
    tOut.set(vertices.t.subarray(v, v + P), v);
    if ((setWord & REF_SUM_T) !== 0) {
      // The buffers hold a stray's t for this strand: the arc length of its base points instead.
      if (cum.length < P) cum = new Float64Array(P);
      let len = 0;
      cum[0] = 0;
      for (let i = 1; i < P; i++) {
        const a = 3 * (v + i), b = a - 3;
        const dx = positions[a] - positions[b], dy = positions[a + 1] - positions[b + 1], dz = positions[a + 2] - positions[b + 2];
        len += Math.sqrt(dx * dx + dy * dy + dz * dz);  // Math.hypot costs ~7× more in V8, on every point of a density preview
        cum[i] = len;
      }
      if (e.periodic && P > 1) {
        const a = 3 * v, b = 3 * (v + P - 1);
        const dx = positions[a] - positions[b], dy = positions[a + 1] - positions[b + 1], dz = positions[a + 2] - positions[b + 2];
        len += Math.sqrt(dx * dx + dy * dy + dz * dz);
      }
      for (let i = 0; i < P; i++) {
        let t = P === 1 ? 0 : len > 0 ? Math.min(1, cum[i] / len) : i / (P - 1);
        if (e.periodic) t = Math.min(t, 0.99999994); else if (i === P - 1 && P > 1) t = 1;
        tOut[v + i] = t;
      }
    }
    // Clumping, frizz and the width in one pass over the points: they read the same tables at the same t.
    const pull = e.pull, frizz = e.frizz;
    if (pull || frizz || widthOut) {
      const centre = (e.records[rec + 3] & 0xffffff) * P * 3;
      if (frizz) {
        noise(e, e.records[rec + 4], e.records[rec + 5], ab, 0);
        noise(e, e.records[rec + 6], e.records[rec + 7], ab, 6);
      }
      // The noises' coefficients as locals: typed arrays may view the same memory, so V8 reads `ab` again after
      // every store into `positions`.
      const a0 = ab[0], a1 = ab[1], a2 = ab[2], a3 = ab[3], a4 = ab[4], a5 = ab[5];
      const b0 = ab[6], b1 = ab[7], b2 = ab[8], b3 = ab[9], b4 = ab[10], b5 = ab[11];
      const strength = e.strength, profiles = e.profiles, centres = e.centres;
      const W = e.waves, F = e.frame, scale = e.frizzScale, widths = e.width;
      for (let i = 0; i < P; i++) {
        const out = 3 * (v + i);
        // The tables at t (the profiles interleaved: pull, frizz; the width), linear between nodes.
        const tx = tableX(tOut[v + i]);
        const j = Math.min(tx | 0, EXPANSION_TABLE_STEPS - 1), u = tx - j;
        if (pull || frizz) {
          let x = positions[out], y = positions[out + 1], z = positions[out + 2];
          if (pull) {
            const p0 = profiles[2 * j];
            const w = Math.min(1, strength * (p0 + u * (profiles[2 * j + 2] - p0)));
            const c = centre + 3 * i;
            x += w * (centres[c] - x);
            y += w * (centres[c + 1] - y);
            z += w * (centres[c + 2] - z);
          }
          if (frizz) {
            const q0 = profiles[2 * j + 1];
            const g = scale[i] * (q0 + u * (profiles[2 * j + 3] - q0));
            const row = 6 * i;
            const w0 = W[row], w1 = W[row + 1], w2 = W[row + 2], w3 = W[row + 3], w4 = W[row + 4], w5 = W[row + 5];
            const a = a0 * w0 + a1 * w1 + a2 * w2 + a3 * w3 + a4 * w4 + a5 * w5;
            const b = b0 * w0 + b1 * w1 + b2 * w2 + b3 * w3 + b4 * w4 + b5 * w5;
            x += g * a * F[row] + g * b * F[row + 3];
            y += g * a * F[row + 1] + g * b * F[row + 4];
            z += g * a * F[row + 2] + g * b * F[row + 5];
          }
          positions[out] = x;
          positions[out + 1] = y;
          positions[out + 2] = z;
        }
        // rootWidth·taper(t) tabulated (a closed strand's table holds rootWidth·taper(0) at every node).
        if (widthOut) widthOut[v + i] = widths[j] + u * (widths[j + 1] - widths[j]);
      }
    }
    v += P;
    if (++strands % EXPAND_STEP === 0) yield;
  }
  return v;
}
