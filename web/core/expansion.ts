// A tube's strands as data (docs/method.md §12c): the packed words the core writes (expansion.h, README
// "Expansion format") read into typed views without copying, and the reference expander in JavaScript. The GPU
// expansion (web/viewer/gpuExpand.ts) computes the same formula in a vertex shader; this one states it for tests.
import { HairtubesError } from './errors';

export const EXPANSION_MAGIC = 0x31585448; // "HTX1"
export const EXPANSION_HEADER_WORDS = 25;
/** Ramps over t are tables of TABLE_STEPS + 1 nodes, linear between them. */
export const EXPANSION_TABLE_STEPS = 1024;
export const EXPANSION_HARMONICS = 3;
/**
 * Words per strand record: r, θ (float bits), source (int32: ring strand j ≥ 0, −1 blended, −3 explicit), clump
 * group (low 24 bits) and piece (top 8 bits), four frizz words.
 */
export const EXPANSION_RECORD_WORDS = 8;
export const SOURCE_BLENDED = -1;
export const SOURCE_EXPLICIT = -3;

export interface TubeExpansion {
  strands: number;
  points: number;
  /** Blend pieces (a fractured tube: one per cell); 0 when every strand is explicit. */
  pieceCount: number;
  periodic: boolean;
  pull: boolean;
  frizz: boolean;
  strength: number;
  fade: [number, number, number];
  groups: number;
  /** Per piece: its n, the offset of its ring strands in ringStrands and of its axis in axis (exact integers). */
  pieces: Float32Array;
  ringStrands: Float32Array; // per piece n × P × 3
  axis: Float32Array; // per piece P × 3
  width: Float32Array; // TABLE_STEPS + 1
  profiles: Float32Array; // (TABLE_STEPS + 1) × 2
  centres: Float32Array; // groups × P × 3
  frame: Float32Array; // P × 6 (N, B)
  frizzScale: Float32Array; // P
  waves: Float32Array; // P × 6
  /** S × 8 words; the same bytes as floats in recordFloats (r at 0, θ at 1) and as int32 in recordInts (source at 2). */
  records: Uint32Array;
  recordFloats: Float32Array;
  recordInts: Int32Array;
  explicitStrands: Uint32Array;
  explicitPositions: Float32Array; // E × P × 3
  explicitT: Float32Array; // E × P
  explicitWidth: Float32Array; // E × P
}

const SECTIONS = [
  'pieces', 'ringStrands', 'axis', 'width', 'profiles', 'centres', 'frame', 'frizzScale', 'waves', 'records',
  'explicitStrands', 'explicitPositions', 'explicitT', 'explicitWidth',
] as const;

function bad(why: string): never {
  throw new HairtubesError('internal', `expansion: ${why}`);
}

/** One packed description (its words, a view or a copy) as typed views over the same memory. */
export function readExpansion(words: Uint32Array): TubeExpansion {
  if (words.length < EXPANSION_HEADER_WORDS || words[0] !== EXPANSION_MAGIC) bad('not a packed description');
  const floats = new Float32Array(words.buffer, words.byteOffset, words.length);
  const S = words[1];
  const P = words[2];
  const views: Record<string, Uint32Array | Float32Array> = {};
  let at = EXPANSION_HEADER_WORDS;
  SECTIONS.forEach((name, k) => {
    const length = words[11 + k];
    if (at + length > words.length) bad(`section ${name} runs past the end`);
    views[name] = name === 'records' || name === 'explicitStrands' ? words.subarray(at, at + length) : floats.subarray(at, at + length);
    at += length;
  });
  if (at !== words.length) bad('words past the last section');
  const records = views.records as Uint32Array;
  const E = words[5];
  if (records.length !== S * EXPANSION_RECORD_WORDS || views.pieces.length !== words[3] * 3 || views.explicitStrands.length !== E || views.explicitPositions.length !== E * P * 3) {
    bad('section sizes disagree with the header');
  }
  return {
    strands: S,
    points: P,
    pieceCount: words[3],
    periodic: (words[4] & 1) !== 0,
    pull: (words[4] & 2) !== 0,
    frizz: (words[4] & 4) !== 0,
    groups: words[6],
    strength: floats[7],
    fade: [floats[8], floats[9], floats[10]],
    pieces: views.pieces as Float32Array,
    ringStrands: views.ringStrands as Float32Array,
    axis: views.axis as Float32Array,
    width: views.width as Float32Array,
    profiles: views.profiles as Float32Array,
    centres: views.centres as Float32Array,
    frame: views.frame as Float32Array,
    frizzScale: views.frizzScale as Float32Array,
    waves: views.waves as Float32Array,
    records,
    recordFloats: new Float32Array(records.buffer, records.byteOffset, records.length),
    recordInts: new Int32Array(records.buffer, records.byteOffset, records.length),
    explicitStrands: views.explicitStrands as Uint32Array,
    explicitPositions: views.explicitPositions as Float32Array,
    explicitT: views.explicitT as Float32Array,
    explicitWidth: views.explicitWidth as Float32Array,
  };
}

/** The binding's reply for one tube (a set count, then length-prefixed descriptions), one per strand set. */
export function readTubeExpansions(words: Uint32Array): TubeExpansion[] {
  if (words.length === 0) return [];
  const out: TubeExpansion[] = [];
  let at = 1;
  for (let k = 0; k < words[0]; k++) {
    const length = words[at];
    if (length === undefined || at + 1 + length > words.length) bad('a strand set runs past the end');
    out.push(readExpansion(words.subarray(at + 1, at + 1 + length)));
    at += 1 + length;
  }
  if (at !== words.length) bad('words past the last strand set');
  return out;
}

/** The (cos, sin) table of the frizz phases, 2π·j/1024 (the core's is made by det::sincos; these agree to 1 ulp). */
export function phaseTable(): Float32Array {
  const t = new Float32Array(2048);
  for (let j = 0; j < 1024; j++) {
    t[2 * j] = Math.cos((2 * Math.PI * j) / 1024);
    t[2 * j + 1] = Math.sin((2 * Math.PI * j) / 1024);
  }
  return t;
}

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
