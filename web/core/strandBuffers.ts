// The strand buffers of docs/method.md §11 as one table: each buffer's element type (the core's, checked against
// wasm/bindings/hairtubes.d.ts at compile time), whether it runs per strand or per point, and its components.
// Copying out of the core, concatenating, allocating and size checks all read this table, so adding a buffer
// is one row here plus its field in StrandBuffers (session.ts).
import type { Float32BufferName, Uint32BufferName } from '../../wasm/bindings/hairtubes';
import type { StrandBuffers } from './session';

export type StrandBufferName = keyof StrandBuffers;
export type BufferKind = 'f32' | 'u32';

/** The kind the core hands this buffer out as (a name in neither union is a compile error below). */
type CoreKind<K extends string> = K extends Float32BufferName ? 'f32' : K extends Uint32BufferName ? 'u32' : never;
/** The kind StrandBuffers declares. */
type DeclaredKind<K extends StrandBufferName> = StrandBuffers[K] extends Float32Array ? 'f32' : 'u32';

export interface StrandBufferSpec<K extends BufferKind = BufferKind> {
  kind: K;
  /** 'offsets': S + 1 point offsets; else `components` values per strand or per point. */
  per: 'strand' | 'point' | 'offsets';
  components: number;
}

/** Every strand buffer, in the order the core lists them. */
export const STRAND_BUFFERS: {
  readonly [K in StrandBufferName]: StrandBufferSpec<CoreKind<K> & DeclaredKind<K>>;
} = {
  positions: { kind: 'f32', per: 'point', components: 3 },
  offsets: { kind: 'u32', per: 'offsets', components: 1 },
  tube: { kind: 'u32', per: 'strand', components: 1 },
  r: { kind: 'f32', per: 'strand', components: 1 },
  theta: { kind: 'f32', per: 'strand', components: 1 },
  flags: { kind: 'u32', per: 'strand', components: 1 },
  rootUV: { kind: 'f32', per: 'strand', components: 2 },
  color: { kind: 'f32', per: 'strand', components: 3 },
  clump: { kind: 'u32', per: 'strand', components: 1 },
  t: { kind: 'f32', per: 'point', components: 1 },
  width: { kind: 'f32', per: 'point', components: 1 },
};

export const STRAND_BUFFER_NAMES = Object.keys(STRAND_BUFFERS) as StrandBufferName[];

/**
 * Buffers that change together, as the core rewrites them (Pipeline.bufferVersion): the styled ones with any
 * style or strands change; `times` only when the strands are rebuilt or strays change length; `perStrand` only
 * when the strands are rebuilt. A worker leaves out a tube's `times` or `perStrand` arrays when the app already
 * holds them (GroomRequest.strandVersions), and the pool puts the held ones back.
 */
export const HELD_BUFFER_GROUPS = {
  times: ['t', 'width'],
  perStrand: ['offsets', 'tube', 'r', 'theta', 'rootUV', 'color'],
} as const satisfies Record<string, readonly StrandBufferName[]>;
export type HeldBufferGroup = keyof typeof HELD_BUFFER_GROUPS;
export const HELD_GROUP_NAMES = Object.keys(HELD_BUFFER_GROUPS) as HeldBufferGroup[];
/** A version per held group (unique across workers and restarts). */
export type StrandVersions = Record<HeldBufferGroup, string>;

/** A typed array of the buffer's element type. */
export function allocateBuffer(name: StrandBufferName, length: number): Float32Array | Uint32Array {
  return STRAND_BUFFERS[name].kind === 'f32' ? new Float32Array(length) : new Uint32Array(length);
}

/**
 * A `length`-element array of `kind` in the buffer of `spare` when that is an array of that type whose buffer holds
 * it (a new view of its first elements, not zeroed: the caller writes every element), else null. Memory the page
 * has touched before: a fresh array's page faults cost several times the writes into it.
 */
export function viewIntoSpare(kind: BufferKind, length: number, spare: Float32Array | Uint32Array | undefined): Float32Array | Uint32Array | null {
  const f32 = kind === 'f32';
  if (!spare || spare.byteOffset !== 0 || !(f32 ? spare instanceof Float32Array : spare instanceof Uint32Array)) return null;
  if (spare.buffer.byteLength < length * 4 || length === 0) return null;
  return f32 ? new Float32Array(spare.buffer, 0, length) : new Uint32Array(spare.buffer, 0, length);
}

/** viewIntoSpare for the strand buffer `name`. */
export function bufferFromSpare(name: StrandBufferName, length: number, spare: Float32Array | Uint32Array | undefined): Float32Array | Uint32Array | null {
  return viewIntoSpare(STRAND_BUFFERS[name].kind, length, spare);
}

/**
 * Strand arrays handed back for reuse (GroomService.recycle) are kept at most this many bytes, by each worker and by
 * the pool for its next merge, and for this long after the last hand-back: an idle page does not hold them.
 */
export const RECYCLE_LIMIT_BYTES = 512 * 1024 * 1024;
export const RECYCLE_KEEP_MS = 20_000;

/** The merged arrays a restyle rewrites most, first: the positions every time, t and width with strays or new strands. */
const SPARE_FIRST: readonly StrandBufferName[] = ['positions', 't', 'width'];

/**
 * The merged arrays kept for the next merge to write into (the pool's spare), within `limit` bytes: the ones a
 * restyle rewrites most first, then the rest in buffer order, each one that still fits. So a groom over the limit
 * still keeps its positions when they fit: at 1 M strands the merged arrays are 652 MB, and a fresh 384 MB
 * positions array took a restyle 545 ms of main thread to fault in as the tubes were copied into it, against
 * ~60 ms for the copy into a touched one.
 */
export function spareWithinLimit(merged: StrandBuffers, limit = RECYCLE_LIMIT_BYTES): Partial<StrandBuffers> {
  const out: Partial<Record<StrandBufferName, Float32Array | Uint32Array>> = {};
  let bytes = 0;
  for (const name of [...SPARE_FIRST, ...STRAND_BUFFER_NAMES.filter((n) => !SPARE_FIRST.includes(n))]) {
    const array = merged[name];
    const size = array.buffer.byteLength;
    if (size === 0 || bytes + size > limit) continue;
    out[name] = array;
    bytes += size;
  }
  return out as Partial<StrandBuffers>;
}

/** The length a buffer must have for S strands and P points. */
export function expectedLength(name: StrandBufferName, strands: number, points: number): number {
  const spec = STRAND_BUFFERS[name];
  if (spec.per === 'offsets') return strands + 1;
  return spec.components * (spec.per === 'strand' ? strands : points);
}

export function emptyBuffers(): StrandBuffers {
  return concatBuffers([]);
}

/**
 * Concatenate strand buffers in order: each buffer keeps its element type, offsets are rebased so each part's
 * strands point at its own points (a part's offsets may start above 0: a slice of a larger groom).
 */
export function concatBuffers(parts: readonly StrandBuffers[]): StrandBuffers {
  const counts = parts.map((p) => ({ strands: Math.max(0, p.offsets.length - 1), points: p.positions.length / 3 }));
  const strands = counts.reduce((n, c) => n + c.strands, 0);
  const points = counts.reduce((n, c) => n + c.points, 0);
  const out = {} as Record<StrandBufferName, Float32Array | Uint32Array>;
  for (const name of STRAND_BUFFER_NAMES) {
    if (name === 'offsets') continue;
    const merged = allocateBuffer(name, expectedLength(name, strands, points));
    let at = 0;
    parts.forEach((p, i) => {
      const n = expectedLength(name, counts[i].strands, counts[i].points);
      merged.set(p[name].subarray(0, n), at);
      at += n;
    });
    out[name] = merged;
  }
  const offsets = new Uint32Array(strands + 1);
  let s = 0, base = 0;
  parts.forEach((p, i) => {
    const first = p.offsets.length > 0 ? p.offsets[0] : 0;
    for (let k = 1; k < p.offsets.length; k++) offsets[++s] = base + p.offsets[k] - first;
    base += counts[i].points;
  });
  out.offsets = offsets;
  return out as unknown as StrandBuffers;
}

/**
 * The t and width of a few strands, to write over a held version of a tube's times group: a restyle with strays
 * that change length rewrites t and width only on strays (docs/method.md §9), so the worker sends those strands'
 * (the strays of this run and of the version the page holds) instead of the whole group. `strands`: ascending
 * indices into the tube's strands; `t` and `width`: their points, strand after strand.
 */
export interface TimesPatch {
  strands: Uint32Array;
  t: Float32Array;
  width: Float32Array;
}

/**
 * Why `patch` cannot be applied to a tube of these offsets (S + 1 point offsets, starting at any point), or null:
 * its strands ascending and in range, and exactly their points.
 */
export function timesPatchProblem(patch: TimesPatch, offsets: Uint32Array): string | null {
  const S = Math.max(0, offsets.length - 1);
  let points = 0;
  for (let k = 0; k < patch.strands.length; k++) {
    const s = patch.strands[k];
    if (s >= S || (k > 0 && s <= patch.strands[k - 1])) return `strand ${s} of ${S} out of order or range`;
    points += offsets[s + 1] - offsets[s];
  }
  if (patch.t.length !== points || patch.width.length !== points) {
    return `${patch.t.length} t and ${patch.width.length} widths for ${points} points`;
  }
  return null;
}

/**
 * Write `patch` over t and width (a tube's, or its range of a concatenation: point `first` is the tube's point 0,
 * whose offsets start at `offsets[0]`). The caller checked it (timesPatchProblem).
 */
export function applyTimesPatch(patch: TimesPatch, offsets: Uint32Array, t: Float32Array, width: Float32Array, first = 0): void {
  const base = offsets.length > 0 ? offsets[0] : 0;
  let at = 0;
  for (const s of patch.strands) {
    const from = offsets[s] - base;
    const n = offsets[s + 1] - offsets[s];
    t.set(patch.t.subarray(at, at + n), first + from);
    width.set(patch.width.subarray(at, at + n), first + from);
    at += n;
  }
}
