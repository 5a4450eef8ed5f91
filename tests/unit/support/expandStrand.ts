// The reference expander in JavaScript (docs/method.md §12c, expansion.h): point positions, t and width of one
// strand from a tube's description alone, in double arithmetic (the C++ reference and the shader use float; all
// three agree to well within 1e-5 of a groom). For tests: the app expands on the GPU (web/viewer/gpuExpand.ts).
import {
  EXPANSION_HARMONICS, EXPANSION_RECORD_WORDS, EXPANSION_TABLE_STEPS, SOURCE_EXPLICIT, type TubeExpansion,
} from '../../../web/core/expansion';

function tableAt(table: Float32Array, first: number, stride: number, t: number): number {
  let x = t * EXPANSION_TABLE_STEPS;
  x = x > 0 ? x : 0;
  x = x < EXPANSION_TABLE_STEPS ? x : EXPANSION_TABLE_STEPS;
  const j = Math.min(Math.floor(x), EXPANSION_TABLE_STEPS - 1);
  const f = x - j;
  const a = table[first + j * stride];
  return a + f * (table[first + (j + 1) * stride] - a);
}

/**
 * Point positions (P × 3), t and width of strand s, from the description alone: the formula of expansion.h in
 * double arithmetic (the C++ reference and the shader use float; all three agree to well within 1e-5 of a groom).
 */
export function expandStrand(e: TubeExpansion, s: number, phases: Float32Array, positions: Float32Array, t: Float32Array, width: Float32Array): void {
  const P = e.points;
  const base = s * EXPANSION_RECORD_WORDS;
  const source = e.recordInts[base + 2];
  if (source === SOURCE_EXPLICIT) {
    let lo = 0;
    let hi = e.explicitStrands.length;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (e.explicitStrands[mid] < s) lo = mid + 1;
      else hi = mid;
    }
    positions.set(e.explicitPositions.subarray(lo * P * 3, (lo + 1) * P * 3));
    t.set(e.explicitT.subarray(lo * P, (lo + 1) * P));
    width.set(e.explicitWidth.subarray(lo * P, (lo + 1) * P));
    return;
  }
  const piece = (e.records[base + 3] >>> 24) * 3;
  const n = e.pieces[piece];
  const ring = e.pieces[piece + 1];
  const axis = e.pieces[piece + 2];
  if (source >= 0) {
    positions.set(e.ringStrands.subarray(ring + source * P * 3, ring + (source + 1) * P * 3));
  } else {
    const r = e.recordFloats[base];
    const a = (e.recordFloats[base + 1] * n) / (2 * Math.PI);
    const fl = Math.floor(a);
    const f = a - fl;
    const j0 = ((fl % n) + n) % n;
    const o0 = ring + j0 * P * 3;
    const o1 = ring + ((j0 + 1) % n) * P * 3;
    for (let k = 0; k < 3 * P; k++) {
      const c = e.axis[axis + k];
      positions[k] = c + r * ((1 - f) * e.ringStrands[o0 + k] + f * e.ringStrands[o1 + k] - c);
    }
  }
  let total = 0;
  const cum = new Float64Array(P);
  for (let i = 1; i < P; i++) {
    const dx = positions[3 * i] - positions[3 * i - 3];
    const dy = positions[3 * i + 1] - positions[3 * i - 2];
    const dz = positions[3 * i + 2] - positions[3 * i - 1];
    total += Math.sqrt(dx * dx + dy * dy + dz * dz);
    cum[i] = total;
  }
  if (e.periodic && P > 1) {
    const dx = positions[0] - positions[3 * P - 3];
    const dy = positions[1] - positions[3 * P - 2];
    const dz = positions[2] - positions[3 * P - 1];
    total += Math.sqrt(dx * dx + dy * dy + dz * dz);
  }
  for (let i = 0; i < P; i++) {
    let ti = P === 1 ? 0 : total > 0 ? Math.min(1, cum[i] / total) : i / (P - 1);
    if (e.periodic) ti = Math.min(ti, 0.99999994);
    else if (i === P - 1 && P > 1) ti = 1;
    t[i] = ti;
    width[i] = tableAt(e.width, 0, 1, t[i]);
  }
  if (!e.pull && !e.frizz) return;
  const noise = (lo: number, hi: number) => {
    const w = [0, 0, 0];
    let sum = 0;
    for (let k = 0; k < EXPANSION_HARMONICS; k++) {
      w[k] = (e.fade[k] * (0.5 + ((lo >>> (8 * k)) & 255) / 256)) / (k + 1);
      sum += w[k];
    }
    const norm = Math.SQRT1_2 / sum;
    const ab = new Float64Array(6);
    for (let k = 0; k < EXPANSION_HARMONICS; k++) {
      const ph = (hi >>> (22 - 10 * k)) & 1023;
      ab[2 * k] = norm * w[k] * phases[2 * ph];
      ab[2 * k + 1] = norm * w[k] * phases[2 * ph + 1];
    }
    return ab;
  };
  const n1 = e.frizz ? noise(e.records[base + 4], e.records[base + 5]) : null;
  const n2 = e.frizz ? noise(e.records[base + 6], e.records[base + 7]) : null;
  const centre = (e.records[base + 3] & 0xffffff) * P * 3;
  for (let i = 0; i < P; i++) {
    let x = positions[3 * i];
    let y = positions[3 * i + 1];
    let z = positions[3 * i + 2];
    if (e.pull) {
      const w = Math.min(1, e.strength * tableAt(e.profiles, 0, 2, t[i]));
      x += w * (e.centres[centre + 3 * i] - x);
      y += w * (e.centres[centre + 3 * i + 1] - y);
      z += w * (e.centres[centre + 3 * i + 2] - z);
    }
    if (n1 && n2) {
      const g = e.frizzScale[i] * tableAt(e.profiles, 1, 2, t[i]);
      let a = 0;
      let b = 0;
      for (let k = 0; k < EXPANSION_HARMONICS; k++) {
        a += n1[2 * k] * e.waves[6 * i + 2 * k] + n1[2 * k + 1] * e.waves[6 * i + 2 * k + 1];
        b += n2[2 * k] * e.waves[6 * i + 2 * k] + n2[2 * k + 1] * e.waves[6 * i + 2 * k + 1];
      }
      const fr = 6 * i;
      x += g * a * e.frame[fr] + g * b * e.frame[fr + 3];
      y += g * a * e.frame[fr + 1] + g * b * e.frame[fr + 4];
      z += g * a * e.frame[fr + 2] + g * b * e.frame[fr + 5];
    }
    positions[3 * i] = x;
    positions[3 * i + 1] = y;
    positions[3 * i + 2] = z;
  }
}
