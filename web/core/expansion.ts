// A tube's strands as data (docs/method.md §12c): the packed words the core writes (expansion.h, README
// "Expansion format") read into typed views without copying. The GPU expansion (web/viewer/gpuExpand.ts) computes
// every point from them; tests/unit/support/expandStrand.ts states the same formula in JavaScript for the tests.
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
