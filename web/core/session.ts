// One groom session over one long-lived C++ Pipeline (STYLE.md: one pipeline per worker, only typed arrays and
// plain records cross the boundary). Every JSON reply is parsed here; a failed status becomes a HairtubesError.
// run() copies each strand buffer and debug layer out of the wasm heap exactly once (docs/method.md §11): heap views die
// at the next call into the module and Chromium refuses to transfer them, the copies can be transferred as-is.
import { isPositionsBox, type PositionsBox } from './positionsBox';
import type { GroomFrame } from './frame';
import type {
  BufferName,
  Float32BufferName,
  HairtubesCore,
  MeshFormat,
  Pipeline,
  Uint32BufferName,
} from '../../wasm/bindings/hairtubes';
import { checkStatus, HairtubesError, parseReply } from './errors';
import { nestsDeeperThan, PARAMS_TOO_DEEP, parseSchema, type GroomParams, type GroomParamsPatch, type ParamSchema } from './params';
import { type BufferKind, STRAND_BUFFER_NAMES, STRAND_BUFFERS, type TimesPatch, viewIntoSpare } from './strandBuffers';
import { STRAND_STRAY } from '../io/strandData';

export type { HairtubesCore, MeshFormat };

// --- the params JSON: its types and schema live in params.ts (derived from the core's table) ---------------------

export type {
  ClumpParams, FractureParams, FrizzParams, GroomParams, GroomParamsPatch, RampKeys, RampParams, StrayParams,
} from './params';

// --- the stats record (the CLI's `--stats`) ------------------------------------------------------------------------

export type TubeClass =
  | 'open-both' | 'closed-tip' | 'closed' | 'card' | 'ring' | 'branching' | 'non-manifold' | 'unknown';

export interface TubeStats {
  id: number;
  /** 'ok' or the status code of the tube's failure. */
  status: 'ok' | string;
  message?: string;
  class: TubeClass;
  vertices: number;
  faces: number;
  /** The 5 smallest μ; empty when the harmonic field made the eigen solve unnecessary. */
  eigenvalues: number[];
  /** 'harmonic', 'fiedler x1', …; null when the tube got no field. */
  field: string | null;
  /** -1 harmonic, k ≥ 1 eigenvector x_k. */
  chosenEigenvector: number;
  flipped: boolean;
  rings: number;
  strands: number;
  points: number;
  warnings: string[];
  /** Strays in the current buffers. */
  strays: number;
  /** Fracture sub-tubes (0 when fracture is off for this tube). */
  subTubes: number;
  /** `segments`: a branching tube's segmentation (docs/method.md §3b), when it ran in this groom. */
  ms: { operators: number; field: number; rings: number; strands: number; style: number; segments?: number };
  /** A branching tube's segment graph (docs/method.md §3b; README: --stats JSON). */
  segments?: SegmentGraph;
  /** The heat-method distance's ms (last computed); present only when params.geodesic is on. */
  geodesicMs?: number;
  /** null for a tube that was not groomed. */
  diagnostics: {
    spacingCV: number;
    maxTwistDegrees: number;
    droppedOpenIsolines: number;
    interpolatedRings: number;
  } | null;
}

export interface SegmentGraph {
  /** How the root was chosen. */
  root: 'open loop' | 'trunk end' | 'hub';
  segments: Array<{
    id: number;
    /** −1: it starts at the root. */
    parent: number;
    children: number[];
    strands: number;
    rings: number;
    field: string;
    length: number;
    faces: number;
    /** Ends at a tip (no children). */
    tip: boolean;
    /** Its tipward ring's centroid. */
    end: [number, number, number];
  }>;
  /** segment −1: a hub every root segment leaves. */
  junctions: Array<{ segment: number; branches: number[]; at: [number, number, number] }>;
}

export interface StageCounters {
  loads: number;
  operators: number;
  eigenSolves: number;
  fields: number;
  rings: number;
  strands: number;
  /** Tubes styled (every buffer assembly styles every groomed tube). */
  styles: number;
  buffers: number;
}

export interface GroomStats {
  tubes: TubeStats[];
  totals: {
    tubes: number;
    groomed: number;
    failed: number;
    strands: number;
    points: number;
    /** buffers includes style (the style stage writes into the buffers). */
    /** segments: the branching tubes' segmentation (docs/method.md §3b). */
    ms: { load: number; operators: number; field: number; rings: number; strands: number; style: number; segments: number; buffers: number; run: number };
  };
  /** 'fnv1a32:' + 8 hex digits over the bytes of `positions` (see checksum.ts); "" from run({ checksum: false }). */
  checksum: string;
  counters: StageCounters;
  /** world = origin + scale · (positions and widths): the identity for every ordinary mesh (core/frame.ts). */
  frame?: GroomFrame;
  /** The mesh's own warnings, as in ValidationReport.warnings (absent from older cores). */
  warnings?: string[];
}

// --- the validation report -------------------------------------------------------------------------------------------

export interface CleanReport {
  inputVertices: number;
  inputFaces: number;
  weldedVertices: number;
  repeatedCornersRemoved: number;
  collapsedFacesDropped: number;
  degenerateFacesDropped: number;
  unreferencedVerticesDropped: number;
  nonFiniteVertices: number;
}

export interface TubeReport {
  id: number;
  vertices: number;
  faces: number;
  /** Face size ("3", "4", …) → count. */
  faceSizes: Record<string, number>;
  boundaryLoops: number[];
  nonManifoldEdges: number;
  nonManifoldVertices: number;
  euler: number;
  genus: number;
  nonFinite: boolean;
  warnings: string[];
  class: TubeClass;
}

export interface ValidationReport {
  clean: CleanReport;
  tubes: TubeReport[];
  /** The frame the mesh was moved into at load (core/frame.ts); absent before a mesh is loaded. */
  frame?: GroomFrame;
  /** What the reader warned of for the whole file, counted and naming the first line: "ignored 2 lines with
   *  unknown statements (first: line 1 'frobnicate')", "UVs dropped: …". Absent from older cores. */
  warnings?: string[];
}

// --- the field record ----------------------------------------------------------------------------------------------

export interface TubeFieldRecord {
  id: number;
  /** 'ok' or the status code of the tube's failure. */
  status: 'ok' | string;
  /** File vertex indices (0-based) of the tube's vertices, parallel to `values` (empty for a failed tube). */
  vertices: number[];
  /** Oriented field, root = 0. */
  values: number[];
  /** The next three are present for groomed tubes only. */
  eigenvalues?: number[];
  /** 'harmonic', 'fiedler x1', … */
  source?: string;
  flipped?: boolean;
}

export interface FieldRecord {
  tubes: TubeFieldRecord[];
}

export interface FileVertexMap {
  /** File vertex → row of L/M (-1 for vertices dropped by cleaning). */
  fileToRow: number[];
}

// --- buffers ---------------------------------------------------------------------------------------------------------

/** The strand buffers of docs/method.md §11: S strands, P points, all groomed tubes in tube order. */
export interface StrandBuffers {
  positions: Float32Array; // P × 3
  offsets: Uint32Array; //    S + 1 point offsets
  tube: Uint32Array; //       S
  r: Float32Array; //         S
  theta: Float32Array; //     S
  flags: Uint32Array; //      S
  rootUV: Float32Array; //    S × 2
  color: Float32Array; //     S × 3
  clump: Uint32Array; //      S: fracture cell · max(1, clump count) + clump
  t: Float32Array; //         P
  width: Float32Array; //     P
}

/** Layers for the viewer and the education mode. */
export interface DebugLayers {
  meshPositions: Float32Array; //  clean vertices × 3
  meshTriangles: Uint32Array; //   fan triangulation, display only
  meshEdges: Uint32Array; //       polygon edges, pairs
  vertexTube: Uint32Array; //      clean vertex → tube
  field: Float32Array; //          clean vertex → oriented field, NaN where none
  isolinePoints: Float32Array; //  traced isolines, polylines × 3
  isolineOffsets: Uint32Array;
  isolineFlags: Uint32Array; //    per isoline: bit 0 closed, bit 1 kept as a ring (0: dropped at an open end)
  ringPoints: Float32Array; //     final rings
  ringOffsets: Uint32Array;
  ringFlags: Uint32Array; //       per ring: bit 0 interpolated, bit 1 pole, bit 2 flat (card)
  geodesic: Float32Array; //       clean vertex → heat-method distance from the root (params.geodesic), else empty
  medialPoints: Float32Array; //   one polyline per tube
  medialOffsets: Uint32Array;
  cellPoints: Float32Array; //     fracture: each cell's outline on the pattern's cross-section (closed polylines)
  cellOffsets: Uint32Array;
  cellTube: Uint32Array; //        tube id of each outline
  subTubeRingPoints: Float32Array; // fracture: every sub-tube's rings, n points each
  subTubeRingOffsets: Uint32Array;
  subTubeInfo: Uint32Array; //     4 per sub-tube: tube id, cell, first ring, ring count
  segment: Float32Array; //        clean vertex → its segment of a branching tube, NaN elsewhere (junctions, hub)
}

export interface RunResult {
  stats: GroomStats;
  buffers: StrandBuffers;
  debug: DebugLayers;
  /** With RunOptions.debugWindow: the first vertex of the windowed per-vertex layers (field, segment, geodesic). */
  debugVertexStart?: number;
  /** With RunOptions.patchTimes (when it named strands): their t and width. */
  timesPatch?: TimesPatch;
  /** With RunOptions.part: the box of the part's positions (positionsBox gives the whole run's). */
  positionsBox?: PositionsBox;
}

/** The debug layers with one value per clean vertex of the whole mesh (NaN off the groomed tubes). */
export const VERTEX_LAYER_NAMES = ['field', 'segment', 'geodesic'] as const;

/**
 * The window of vertices from the first to the last that any of these layers has a value (not NaN) for, as
 * [start, end); [0, 0) when none has one. Empty layers (not computed) are ignored.
 */
export function vertexLayerWindow(layers: readonly Float32Array[], from = 0, to = Infinity): [number, number] {
  let lo = Infinity;
  let hi = -1;
  for (const a of layers) {
    const end = Math.min(to, a.length);
    let i = from;
    while (i < end && Number.isNaN(a[i])) i++;
    if (i >= end) continue;
    let j = end - 1;
    while (Number.isNaN(a[j])) j--;
    lo = Math.min(lo, i);
    hi = Math.max(hi, j);
  }
  return hi < 0 ? [0, 0] : [lo, hi + 1];
}

const strandBufferKinds = Object.fromEntries(STRAND_BUFFER_NAMES.map((n) => [n, STRAND_BUFFERS[n].kind])) as Record<keyof StrandBuffers, BufferKind>;
/** The debug layers' element types (the strand buffers' are in strandBuffers.ts). */
const debugLayerKinds: Record<keyof DebugLayers, BufferKind> = {
  meshPositions: 'f32', meshTriangles: 'u32', meshEdges: 'u32', vertexTube: 'u32', field: 'f32',
  isolinePoints: 'f32', isolineOffsets: 'u32', isolineFlags: 'u32', ringPoints: 'f32', ringOffsets: 'u32',
  ringFlags: 'u32', geodesic: 'f32',
  medialPoints: 'f32', medialOffsets: 'u32',
  cellPoints: 'f32', cellOffsets: 'u32', cellTube: 'u32',
  subTubeRingPoints: 'f32', subTubeRingOffsets: 'u32', subTubeInfo: 'u32', segment: 'f32',
};

export { STRAND_BUFFER_NAMES };

/**
 * The strand buffers a deferred run (RunOptions.deferStyle) leaves partly stale in the core: exact only for the
 * descriptions' explicit strands (positions, t, width), or not written at all (the per-strand arrays). Only
 * flags and clump are exact.
 */
export const DEFERRED_STALE: readonly (keyof StrandBuffers)[] = [
  'positions', 't', 'width', 'offsets', 'tube', 'r', 'theta', 'rootUV', 'color',
];
export const DEBUG_LAYER_NAMES = Object.keys(debugLayerKinds) as Array<keyof DebugLayers>;

/**
 * The ArrayBuffers to transfer with postMessage. Pass only copies made by run(): a heap view's buffer is the whole
 * wasm memory (Chromium refuses it, Node would silently detach the heap).
 */
export function transferList(...groups: Array<StrandBuffers | DebugLayers | Record<string, unknown>>): ArrayBuffer[] {
  const seen = new Set<ArrayBuffer>();
  for (const group of groups) {
    for (const view of Object.values(group) as unknown[]) {
      if (!ArrayBuffer.isView(view)) continue; // a plain number or numbers (TubeResult.debug.vertexStart, meshSphere)
      const buffer = view.buffer;
      if (buffer instanceof ArrayBuffer && !seen.has(buffer)) seen.add(buffer);
    }
  }
  return [...seen];
}

export interface RunOptions {
  /**
   * Copy the debug layers too (default true); the CLI and the bench's cold path skip them (false); a list copies
   * only the layers it names, the others come back empty (a worker's one-tube run: not the whole mesh's layers).
   */
  debug?: boolean | readonly (keyof DebugLayers)[];
  /**
   * Copy the per-vertex layers (VERTEX_LAYER_NAMES) only over their vertexLayerWindow, which starts at
   * RunResult.debugVertexStart: a one-tube run then copies its tube's vertices, not the whole mesh's (a worker of
   * a 300-tube, 690 k-vertex groom copied 50 MB of layers per tube, 10–23 s a groom, before lists and windows).
   */
  debugWindow?: boolean;
  /**
   * The strand buffers of this session's previous run(), still held (not transferred): each array the core did
   * not rewrite since (Pipeline.bufferVersion) is returned as that same object instead of a new copy, so a frizz
   * restyle copies the positions and labels out of the heap, not t, width or the per-strand arrays.
   */
  reuse?: StrandBuffers;
  /**
   * Arrays of an earlier result the caller gives back (usually the same object as `reuse`): an array this run
   * copies out of the heap goes into the recycled one of its name when that one's buffer is big enough (returned
   * as a view of its first elements), instead of into a fresh allocation. A fresh array is memory the process has
   * never touched, and faulting it in cost 8–14× the copy itself (a 115 MB slice 120–270 ms, a copy into touched
   * memory 17 ms; issue 11). The caller must not read a recycled array afterwards except through the new result.
   * Transferred (detached) arrays are skipped, and an array returned as reused is never overwritten.
   */
  recycle?: Partial<StrandBuffers>;
  /**
   * Hash the positions into stats.checksum (default true). false leaves it "": the hash is serial, ~4 cycles a
   * byte, so callers that hash the merged buffers themselves (the app's workers) or not at all skip it.
   */
  checksum?: boolean;
  /**
   * Asked after the core ran and before anything is copied: strand buffers to leave out (returned empty, not
   * copied out of the heap). The app's worker leaves out the groups the page already holds (handler.ts).
   */
  leaveOut?: () => readonly string[];
  /**
   * Asked after leaveOut, with the core's flags of this run's strands (a view into the heap: read it in the call,
   * keep nothing of it): the strands, ascending, whose t and width to copy out as RunResult.timesPatch, or null.
   * The app's worker asks for the strays' when it leaves the times group out (handler.ts): they are copied with
   * their set's positions, so the patch costs no second styling of the set.
   */
  patchTimes?: (flags: Uint32Array) => Uint32Array | null;
  /**
   * Deferred style (default false), for a restyle the page draws from the expansion descriptions on the GPU
   * (expansionWords): the core writes only what the descriptions read, the positions, t and width of the strands
   * they carry as explicit points, not the whole CPU style pass nor the copies of t, width and the per-strand
   * arrays (docs/method.md §12c). flags and clump are exact as always; every other strand buffer (DEFERRED_STALE:
   * positions, t, width and the per-strand arrays) comes back empty (the core's are partly stale, never copied)
   * and is not held for `reuse`, so the next run copies it again; stats.checksum is "". Kept in the core between
   * runs: the session tells it only on a change. A later run without it rewrites every array the deferral left
   * stale.
   */
  deferStyle?: boolean;
  /**
   * Copy out one part of the run's strands only (tubeParts.ts: a tube split over workers): part `index` of `of`,
   * strands [⌊index·S/of⌋, ⌊(index + 1)·S/of⌋) of the S the run made, in buffer order. With the style on only those
   * strands are styled (the binding's pointSpanWindow), so each worker pays for its part; the parts concatenated
   * are byte for byte the whole run's buffers (offsets from 0 in each part). stats count the part's strands,
   * points and strays (the totals, and the one active tube's). leaveOut and patchTimes as for a whole run, of the
   * part's strands (patchTimes is handed the part's flags; its strands count from the part's first). Needs exactly
   * one active tube, and goes without reuse, recycle, deferStyle and debug layers.
   */
  part?: { index: number; of: number };
}

/** Part `index` of `of` of a run's `strands` (RunOptions.part): strands [first, first + count). */
export function partStrands(strands: number, index: number, of: number): { first: number; count: number } {
  const first = Math.floor((index * strands) / of);
  return { first, count: Math.floor(((index + 1) * strands) / of) - first };
}

export class CoreSession {
  private pipeline: Pipeline | null;
  /** The last run's strand buffers and the version of each array when it was copied (RunOptions.reuse). */
  private lastCopy: { buffers: StrandBuffers; versions: Map<string, { version: number; length: number }> } | null = null;
  /** What this session last told the core's setStyleDeferred (the core starts with false). */
  private styleDeferred = false;
  /** The tubes setActiveTubes restricted the core to ([] = all; a load makes every tube active again). */
  private activeIds: readonly number[] = [];
  /** Per tube id, the clean vertices it owns (vertexTube) span [first, last); read on first use after a load. */
  private ownedRanges: { first: Int32Array; last: Int32Array } | null = null;

  constructor(readonly core: HairtubesCore) {
    this.pipeline = new core.Pipeline();
  }

  /** Parse and load a mesh file (the bytes are copied into the core). A parse error keeps the previous mesh. */
  loadMesh(bytes: Uint8Array, format: MeshFormat = 'auto'): void {
    if (!(bytes instanceof Uint8Array)) throw new HairtubesError('invalid-argument', 'loadMesh: bytes must be a Uint8Array');
    checkStatus(this.live().loadMesh(bytes, format), 'loadMesh');
    this.loaded();
  }

  /** After a successful load: the core grooms every tube again, of a new mesh. */
  private loaded(): void {
    this.activeIds = [];
    this.ownedRanges = null;
  }

  /**
   * Load positions + indices (glTF via three.js). faceSizes empty = triangles; uvs/colors empty = none.
   * Checked here so a bad call is a HairtubesError, not a wasm abort (STYLE.md, meshoptimizer).
   */
  loadIndexed(
    positions: Float32Array,
    indices: Uint32Array,
    faceSizes: Uint32Array = new Uint32Array(0),
    uvs: Float32Array = new Float32Array(0),
    colors: Float32Array = new Float32Array(0),
  ): void {
    const nverts = positions.length / 3;
    if (!Number.isInteger(nverts)) throw new HairtubesError('invalid-argument', 'loadIndexed: positions.length must be a multiple of 3');
    if (uvs.length !== 0 && uvs.length !== nverts * 2) throw new HairtubesError('invalid-argument', `loadIndexed: uvs must hold 2 floats per vertex (${nverts * 2}), got ${uvs.length}`);
    if (colors.length !== 0 && colors.length !== nverts * 3) throw new HairtubesError('invalid-argument', `loadIndexed: colors must hold 3 floats per vertex (${nverts * 3}), got ${colors.length}`);
    checkStatus(this.live().loadIndexed(positions, indices, faceSizes, uvs, colors), 'loadIndexed');
    this.loaded();
  }

  /** Apply the keys present in `patch` on top of the current parameters (invalid-argument names the key). */
  setParams(patch: GroomParamsPatch | Record<string, unknown>): void {
    // Before JSON.stringify, which recurses: the core's own limit, with its message.
    if (nestsDeeperThan(patch)) throw new HairtubesError('invalid-argument', PARAMS_TOO_DEEP);
    checkStatus(this.live().setParams(JSON.stringify(patch)), 'setParams');
  }

  /** The current parameters, every key present. */
  /** The core's parameter table (params.ts: parseSchema). */
  schema(): ParamSchema {
    return parseSchema(this.live().schema());
  }

  params(): GroomParams {
    return parseReply<GroomParams>(this.live().params(), 'params');
  }

  /** Restrict grooming to these tube ids; [] = all tubes. */
  setActiveTubes(ids: readonly number[]): void {
    for (const id of ids) {
      if (!Number.isInteger(id) || id < 0) throw new HairtubesError('invalid-argument', `setActiveTubes: bad tube id ${String(id)}`);
    }
    checkStatus(this.live().setActiveTubes(JSON.stringify(ids)), 'setActiveTubes');
    this.activeIds = [...ids];
  }

  /** Bring the groom up to date and copy its results out. Per-tube failures are in stats, not thrown. */
  run(options: RunOptions = {}): RunResult {
    const pipeline = this.live();
    if (options.part) this.checkPart(options);  // before anything changes
    const deferStyle = options.deferStyle === true;
    if (deferStyle !== this.styleDeferred) {
      pipeline.setStyleDeferred(deferStyle);
      this.styleDeferred = deferStyle;
    }
    checkStatus(pipeline.run(), 'run');
    if (options.part) {
      const { buffers, strays, box, strands, points, timesPatch } = copyPart(pipeline, options.part.index, options.part.of, new Set(options.leaveOut?.() ?? []), options.patchTimes);
      const stats = partStats(parseReply<GroomStats>(
        options.checksum === false ? pipeline.statsWithoutChecksum() : pipeline.stats(), 'stats'), this.activeIds[0], { strands, points }, strays);
      return { stats, buffers, debug: emptyDebugLayers(), positionsBox: box, ...(timesPatch ? { timesPatch } : {}) };
    }
    const leaveOut = new Set(options.leaveOut?.() ?? []);
    if (deferStyle) for (const name of DEFERRED_STALE) leaveOut.add(name);  // partly stale: neither copied nor held
    const patchStrands = options.patchTimes?.(pipeline.buffer('flags')) ?? null;
    const patch = patchStrands ? { strands: patchStrands, offsets: pipeline.buffer('offsets').slice() } : null;
    const { buffers, timesPatch } = this.copyStrandBuffers(pipeline, options.reuse, options.recycle, leaveOut, patch);
    // After the copy: with the style on the core styles the points as they are read, and the stats' style times
    // include that.
    const stats = parseReply<GroomStats>(
      options.checksum === false ? pipeline.statsWithoutChecksum() : pipeline.stats(), 'stats');
    const patched = timesPatch ? { timesPatch } : {};
    if (options.debug === false) return { stats, buffers, debug: emptyDebugLayers(), ...patched };
    const names = options.debug === undefined || options.debug === true ? DEBUG_LAYER_NAMES : options.debug;
    return { stats, buffers, ...patched, ...copyDebugLayers(pipeline, names, options.debugWindow === true ? this.ownedScan(pipeline) : null) };
  }

  /** RunOptions.part asks for one active tube, a part that exists and none of the held-copy options. */
  private checkPart(options: RunOptions): void {
    const { index, of } = options.part!;
    if (!Number.isInteger(of) || of < 1 || !Number.isInteger(index) || index < 0 || index >= of) {
      throw new HairtubesError('invalid-argument', `run: part ${String(index)} of ${String(of)} does not exist`);
    }
    if (this.activeIds.length !== 1) throw new HairtubesError('invalid-argument', `run: a part needs exactly one active tube (${this.activeIds.length} are)`);
    if (options.reuse || options.recycle || options.deferStyle || options.debug !== false) {
      throw new HairtubesError('invalid-argument', 'run: a part is copied without reuse, recycle, deferStyle or debug layers');
    }
  }

  /**
   * Where the active tubes' per-vertex values can be: the core writes a tube's field, segment and geodesic only at
   * the clean vertices it owns (vertexTube), so debugWindow scans from the first to the last of those, not the
   * whole mesh (5 ms a tube of a 690 k-vertex mesh). All tubes active: the whole mesh.
   */
  private ownedScan(pipeline: Pipeline): [number, number] {
    if (this.activeIds.length === 0) return [0, Infinity];
    if (!this.ownedRanges) {
      const owner = pipeline.buffer('vertexTube');
      const tubes = this.tubeCount();
      const first = new Int32Array(tubes).fill(-1);
      const last = new Int32Array(tubes);
      for (let v = 0; v < owner.length; v++) {
        const id = owner[v];
        if (id >= tubes) continue;  // owned by no tube (0xffffffff)
        if (first[id] < 0) first[id] = v;
        last[id] = v + 1;
      }
      this.ownedRanges = { first, last };
    }
    const { first, last } = this.ownedRanges;
    let from = Infinity;
    let to = 0;
    for (const id of this.activeIds) {
      if (id >= first.length || first[id] < 0) continue;
      from = Math.min(from, first[id]);
      to = Math.max(to, last[id]);
    }
    return from < to ? [from, to] : [0, 0];
  }

  private copyStrandBuffers(
    pipeline: Pipeline,
    reuse: StrandBuffers | undefined,
    recycle: Partial<StrandBuffers> | undefined,
    leaveOut: ReadonlySet<string>,
    patch: SpanPatch | null,
  ): { buffers: StrandBuffers; timesPatch?: TimesPatch } {
    const last = reuse !== undefined && this.lastCopy?.buffers === reuse ? this.lastCopy : null;
    const out: Record<string, Float32Array | Uint32Array> = {};
    const versions = new Map<string, { version: number; length: number }>();
    const copyNames: Array<[string, BufferKind]> = [];
    const kept = new Set<ArrayBufferLike>();  // the buffers of arrays returned as they are: never recycled
    for (const [name, kind] of Object.entries(strandBufferKinds) as Array<[string, BufferKind]>) {
      if (leaveOut.has(name)) {
        out[name] = kind === 'f32' ? new Float32Array(0) : new Uint32Array(0);
        continue;  // not in versions: a later reuse copies it again
      }
      const version = pipeline.bufferVersion(name as BufferName);
      const held = last?.buffers[name as keyof StrandBuffers];
      const copied = last?.versions.get(name);
      // A transferred array is detached (length 0 since): it cannot stand in for its old contents.
      if (held !== undefined && copied !== undefined && version !== 0 && copied.version === version && held.length === copied.length) {
        out[name] = held;
        kept.add(held.buffer);
        versions.set(name, { version, length: held.length });
      } else {
        copyNames.push([name, kind]);
        versions.set(name, { version, length: 0 });
      }
    }
    const pointNames = copyNames.map(([name]) => name).filter((name): name is PointName => POINT_NAMES.has(name));
    const { arrays: points, timesPatch } = copySpans(pipeline, pointNames, recycle, kept, patch);
    const attributeNames = copyNames.map(([name]) => name).filter((name): name is AttributeName => ATTRIBUTE_NAMES.has(name));
    const attributes = copyAttributeSpans(pipeline, attributeNames, recycle, kept);
    for (const [name, kind] of copyNames) {
      const array = POINT_NAMES.has(name)
        ? points.get(name as PointName)!
        : attributes.get(name as AttributeName) ??
          copyOut(kind === 'f32' ? pipeline.buffer(name as Float32BufferName) : pipeline.buffer(name as Uint32BufferName),
            recycle?.[name as keyof StrandBuffers], kept);
      out[name] = array;
      versions.get(name)!.length = array.length;
    }
    const buffers = out as unknown as StrandBuffers;
    this.lastCopy = { buffers, versions };
    return timesPatch ? { buffers, timesPatch } : { buffers };
  }

  tubeCount(): number {
    return this.live().tubeCount();
  }

  /**
   * The tube's strands as data after the last run (docs/method.md §12c): its packed expansion descriptions,
   * copied out of the heap (the binding's words: a set count, then each set length-prefixed; expansion.ts reads
   * them). Empty when the tube was not groomed in the last run.
   */
  expansionWords(tube: number): Uint32Array {
    if (!Number.isInteger(tube) || tube < 0) throw new HairtubesError('invalid-argument', `expansion: bad tube id ${String(tube)}`);
    return this.live().expansion(tube).slice();
  }

  /**
   * The box of the last run's positions (web/core/positionsBox.ts), made by the core: the same box boxOf finds
   * over a copy of them, in a few ms where that JS pass takes ~20 ns a point.
   */
  positionsBox(): PositionsBox {
    const box = this.live().positionsBox();
    if (!isPositionsBox(box)) throw new HairtubesError('internal', `positionsBox: the core answered ${JSON.stringify(box)}`);
    return box;
  }

  /** The stats record of the last run. */
  stats(): GroomStats {
    return parseReply<GroomStats>(this.live().stats(), 'stats');
  }

  counters(): StageCounters {
    return parseReply<StageCounters>(this.live().counters(), 'counters');
  }

  /** The validation report of the loaded mesh. */
  report(): ValidationReport {
    return parseReply<ValidationReport>(this.live().report(), 'report');
  }

  /** Per tube: file vertex indices, oriented field values, eigenvalues, source. */
  field(): FieldRecord {
    return parseReply<FieldRecord>(this.live().field(), 'field');
  }

  /** Matrix Market text of L (mass = false) or the lumped M (mass = true) over the welded vertices. */
  matrixMarket(mass = false): string {
    const text = this.live().matrixMarket(mass);
    // Success is Matrix Market text; a failure is a status record, and no mesh is an empty string.
    if (text.startsWith('{')) parseReply(text, 'matrixMarket');
    if (text === '') throw new HairtubesError('empty-mesh', 'matrixMarket: no mesh loaded');
    return text;
  }

  /** File vertex → row of L/M. */
  fileVertexMap(): FileVertexMap {
    return parseReply<FileVertexMap>(this.live().fileVertexMap(), 'fileVertexMap');
  }

  /**
   * Test facility (README: window.hairtubes.debug): the next run() that grooms `tube` aborts the core for real
   * (a RuntimeError "Aborted()"; the module is unusable afterwards, as after an out-of-memory abort). -1 = off.
   */
  debugAbortOnTube(tube: number): void {
    if (!Number.isInteger(tube) || tube < -1) throw new HairtubesError('invalid-argument', `debugAbortOnTube: tube must be an integer ≥ -1, got ${String(tube)}`);
    this.live().debugAbortOnTube(tube);
  }

  /** Free the C++ pipeline; the session is unusable afterwards. */
  dispose(): void {
    this.pipeline?.delete();
    this.pipeline = null;
  }

  private live(): Pipeline {
    if (!this.pipeline) throw new HairtubesError('invalid-argument', 'CoreSession: used after dispose()');
    return this.pipeline;
  }
}

/**
 * An array of `view`'s type and `length` elements for a copy out of the heap: a view of the first elements of `into`
 * when that is an array of the same type whose buffer holds them (memory already touched), else a fresh one.
 * `kept`: buffers that must not be overwritten; the recycled one joins them.
 */
function destination(view: Float32Array | Uint32Array, length: number, into: Float32Array | Uint32Array | undefined, kept: Set<ArrayBufferLike>): Float32Array | Uint32Array {
  const f32 = view instanceof Float32Array;
  const recycled = into && !kept.has(into.buffer) ? viewIntoSpare(f32 ? 'f32' : 'u32', length, into) : null;
  if (recycled) {
    kept.add(recycled.buffer);
    return recycled;
  }
  return f32 ? new Float32Array(length) : new Uint32Array(length);
}

/** A copy of a heap view (taken right before, no call into the module since), into `into` where it can (destination). */
function copyOut(view: Float32Array | Uint32Array, into: Float32Array | Uint32Array | undefined, kept: Set<ArrayBufferLike>): Float32Array | Uint32Array {
  const out = destination(view, view.length, into, kept);
  out.set(view);
  return out;
}

/** The per-point strand buffers: the core keeps them per strand set (pointSpan), never concatenated. */
type PointName = 'positions' | 't' | 'width';
const POINT_NAMES: ReadonlySet<string> = new Set<PointName>(['positions', 't', 'width']);

/** Each span's size (its points or strands, by `sizeOf`) and their sum, asked before any span is read. */
function spanSizes(pipeline: Pipeline, sizeOf: (span: number) => number): { count: number; sizes: number[]; total: number } {
  const count = pipeline.pointSpanCount();
  const sizes: number[] = [];
  let total = 0;
  for (let i = 0; i < count; i++) {
    sizes.push(sizeOf(i));
    total += sizes[i];
  }
  return { count, sizes, total };
}

/** The strands of a times patch (RunOptions.patchTimes) and the run's point offsets (S + 1, from 0). */
interface SpanPatch {
  strands: Uint32Array;
  offsets: Uint32Array;
}

/** Strands [from, from + n) of a span, and its points per strand (RunOptions.part's window of each span). */
interface SpanWindow {
  from: number;
  n: number;
  perStrand: number;
}

/**
 * The concatenation of the spans' arrays of each of `names`, copied straight out of the heap into one array per name
 * (into `recycle`'s where it can, destination). Set by set, its arrays one after another: with the style on the core
 * styles a set when it is read (pointSpan), so its second and third arrays come free; so do the t and width of the
 * patch's strands in it. Each view is copied before the next call into the module, which may move the heap.
 * `windows` (RunOptions.part): of each span only its window's strands (pointSpanWindow: only those styled), the
 * patch's offsets then the windows' strands'. `afterSpan` is called right after a span's arrays are copied, while
 * the core's scratch still holds it.
 */
function copySpans(
  pipeline: Pipeline,
  names: readonly PointName[],
  recycle: Partial<StrandBuffers> | undefined,
  kept: Set<ArrayBufferLike>,
  patch: SpanPatch | null,
  windows: readonly SpanWindow[] | null = null,
  afterSpan?: (span: number) => void,
): { arrays: Map<PointName, Float32Array>; timesPatch?: TimesPatch } {
  const out = new Map<PointName, Float32Array>();
  if (names.length === 0 && !patch && !afterSpan) return { arrays: out };
  const { count, sizes: points, total } = windows
    ? spanSizes(pipeline, (i) => windows[i].n * windows[i].perStrand)
    : spanSizes(pipeline, (i) => pipeline.pointSpanPoints(i));
  const floatsPerPoint = (name: PointName) => (name === 'positions' ? 3 : 1);
  for (const name of names) {
    out.set(name, destination(new Float32Array(0), total * floatsPerPoint(name), recycle?.[name] as Float32Array | undefined, kept) as Float32Array);
  }
  const span = (name: PointName, i: number) => {
    const view = windows ? pipeline.pointSpanWindow(name, i, windows[i].from, windows[i].n) : pipeline.pointSpan(name, i);
    if (!view) throw new HairtubesError('resource-limit', `strand set ${i}: out of memory styling its points; lower hairs per tube`);
    if (view.length !== points[i] * floatsPerPoint(name)) throw new HairtubesError('internal', `pointSpan(${name}, ${i}) changed length while copied`);
    return view;
  };
  let patched: TimesPatch | undefined;
  let next = 0;  // the patch's next strand
  let patchAt = 0;  // and where its points go
  if (patch) {
    const { strands, offsets } = patch;
    let n = 0;
    for (let k = 0; k < strands.length; k++) {
      const s = strands[k];
      if (s + 1 >= offsets.length || (k > 0 && s <= strands[k - 1])) throw new HairtubesError('internal', `patchTimes: strand ${s} out of order or range`);
      n += offsets[s + 1] - offsets[s];
    }
    if ((offsets.length > 0 ? offsets[offsets.length - 1] : 0) !== total) throw new HairtubesError('internal', 'patchTimes: the offsets are not the spans\' points');
    patched = { strands, t: new Float32Array(n), width: new Float32Array(n) };
  }
  let at = 0;
  for (let i = 0; i < count; i++) {
    if (points[i] === 0) continue;
    for (const name of names) out.get(name)!.set(span(name, i), at * floatsPerPoint(name));
    afterSpan?.(i);
    if (patch && patched && next < patch.strands.length && patch.offsets[patch.strands[next]] < at + points[i]) {
      // Widths first: making them may grow the heap; t of the set in the scratch then comes without a call that can.
      const width = span('width', i);
      const t = span('t', i);
      for (; next < patch.strands.length && patch.offsets[patch.strands[next]] < at + points[i]; next++) {
        const s = patch.strands[next];
        const from = patch.offsets[s] - at;
        const n = patch.offsets[s + 1] - patch.offsets[s];
        patched.t.set(t.subarray(from, from + n), patchAt);
        patched.width.set(width.subarray(from, from + n), patchAt);
        patchAt += n;
      }
    }
    at += points[i];
  }
  return patched ? { arrays: out, timesPatch: patched } : { arrays: out };
}

/** The per-strand attributes the core keeps in its strand sets only (Pipeline.strandSpan), and floats per strand. */
type AttributeName = 'r' | 'theta' | 'rootUV' | 'color';
const ATTRIBUTE_WIDTH: Readonly<Record<AttributeName, number>> = { r: 1, theta: 1, rootUV: 2, color: 3 };
const ATTRIBUTE_NAMES: ReadonlySet<string> = new Set(Object.keys(ATTRIBUTE_WIDTH));

/**
 * The concatenation of the sets' arrays of each of `names`, copied straight out of the heap (into `recycle`'s where
 * it can, destination): the core holds them once, in its strand sets, and concatenates them only when buffer(name)
 * asks (12 MB for 400,000 strands). Each view is copied before the next call into the module.
 */
function copyAttributeSpans(
  pipeline: Pipeline,
  names: readonly AttributeName[],
  recycle: Partial<StrandBuffers> | undefined,
  kept: Set<ArrayBufferLike>,
): Map<AttributeName, Float32Array> {
  const out = new Map<AttributeName, Float32Array>();
  if (names.length === 0) return out;
  const { count, sizes: strands, total } = spanSizes(pipeline, (i) => pipeline.strandSpanStrands(i));
  for (const name of names) {
    const into = destination(new Float32Array(0), total * ATTRIBUTE_WIDTH[name], recycle?.[name] as Float32Array | undefined, kept) as Float32Array;
    let at = 0;
    for (let i = 0; i < count; i++) {
      const view = pipeline.strandSpan(name, i);
      if (!view || view.length !== strands[i] * ATTRIBUTE_WIDTH[name]) throw new HairtubesError('internal', `strandSpan(${name}, ${i}) is not the set's ${strands[i]} strands`);
      into.set(view, at);
      at += view.length;
    }
    out.set(name, into);
  }
  return out;
}

/**
 * Part `index` of `of` of the last run's strands (RunOptions.part), copied out of the heap span by span: the points
 * through pointSpanWindow (only the part's strands styled), the per-strand attributes and labels as slices, the
 * offsets from 0. And how many of its strands are strays.
 */
function copyPart(
  pipeline: Pipeline, index: number, of: number, leaveOut: ReadonlySet<string>, patchTimes?: (flags: Uint32Array) => Uint32Array | null,
): { buffers: StrandBuffers; strays: number; box: PositionsBox; strands: number; points: number; timesPatch?: TimesPatch } {
  const spans = spanSizes(pipeline, (i) => pipeline.strandSpanStrands(i));
  const { first, count } = partStrands(spans.total, index, of);
  // The part's point offsets (from 0), its strays, and the strands whose t and width go out as a patch (part-local).
  const allOffsets = pipeline.buffer('offsets');
  const offsets = new Uint32Array(count + 1);
  const base = allOffsets[first] ?? 0;
  for (let k = 0; k <= count; k++) offsets[k] = allOffsets[first + k] - base;
  const partFlags = pipeline.buffer('flags').subarray(first, first + count);  // a heap view: read before any call
  let strays = 0;
  for (let k = 0; k < count; k++) if (partFlags[k] & STRAND_STRAY) strays++;
  const patchStrands = patchTimes?.(partFlags) ?? null;
  // The part within each span: [from, from + n) of span i's strands.
  const windows: SpanWindow[] = [];
  let at = 0;
  for (let i = 0; i < spans.count; i++) {
    const S = spans.sizes[i];
    const from = Math.min(S, Math.max(0, first - at));
    const n = Math.max(0, Math.min(S, first + count - at) - from);
    windows.push({ from, n, perStrand: S > 0 ? pipeline.pointSpanPoints(i) / S : 0 });
    at += S;
  }
  // The points as a whole run's are copied, over the windows; the box of each while its points are in the scratch.
  const box = [Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity];
  const joinBox = (i: number) => {
    const spanBox = pipeline.pointSpanWindowBox(i, windows[i].from, windows[i].n);
    for (let c = 0; c < 3; c++) {
      box[c] = Math.min(box[c], spanBox[c]);
      box[c + 3] = Math.max(box[c + 3], spanBox[c + 3]);
    }
  };
  const pointNames = (['positions', 't', 'width'] as const).filter((name) => !leaveOut.has(name));
  const { arrays, timesPatch } = copySpans(pipeline, pointNames, undefined, new Set(), patchStrands ? { strands: patchStrands, offsets } : null, windows, joinBox);
  const points = offsets[count];
  // The attributes of the part's strands, span by span (views into the sets' own arrays).
  const sized = (name: string, n: number) => new Float32Array(leaveOut.has(name) ? 0 : n);
  const attributes: Record<AttributeName, Float32Array> = {
    r: sized('r', count), theta: sized('theta', count), rootUV: sized('rootUV', count * 2), color: sized('color', count * 3),
  };
  let strandAt = 0;
  for (let i = 0; i < spans.count; i++) {
    const { from, n } = windows[i];
    if (n === 0) continue;
    for (const name of Object.keys(ATTRIBUTE_WIDTH) as AttributeName[]) {
      if (attributes[name].length === 0) continue;
      const view = pipeline.strandSpan(name, i);
      const w = ATTRIBUTE_WIDTH[name];
      if (!view || view.length !== spans.sizes[i] * w) throw new HairtubesError('internal', `strandSpan(${name}, ${i}) is not the set's ${spans.sizes[i]} strands`);
      attributes[name].set(view.subarray(from * w, (from + n) * w), strandAt * w);
    }
    strandAt += n;
  }
  // The labels and the tube of every strand of the run (a strand set's, in the core's arrays), cut to the part.
  const slice = (name: 'flags' | 'clump' | 'tube') => (leaveOut.has(name) ? new Uint32Array(0) : pipeline.buffer(name).slice(first, first + count));
  const empty = new Float32Array(0);
  const buffers: StrandBuffers = {
    positions: arrays.get('positions') ?? empty, offsets: leaveOut.has('offsets') ? new Uint32Array(0) : offsets, tube: slice('tube'),
    r: attributes.r, theta: attributes.theta, flags: slice('flags'), rootUV: attributes.rootUV, color: attributes.color,
    clump: slice('clump'), t: arrays.get('t') ?? empty, width: arrays.get('width') ?? empty,
  };
  if (!isPositionsBox(box)) throw new HairtubesError('internal', `pointSpanWindowBox: the core answered ${JSON.stringify(box)}`);
  return { buffers, strays, box, strands: count, points, ...(timesPatch ? { timesPatch } : {}) };
}

/** The stats of a run of one active tube, `tube`, as those of the part copied (RunOptions.part). */
function partStats(stats: GroomStats, tube: number, part: { strands: number; points: number }, strays: number): GroomStats {
  const { strands, points } = part;
  const tubes = stats.tubes.map((t) => (t.id === tube && t.status === 'ok' ? { ...t, strands, points, strays } : t));
  return { ...stats, tubes, totals: { ...stats.totals, strands, points } };
}

/** The named debug layers copied out of the heap (the rest empty), the per-vertex ones over their window if asked. */
function copyDebugLayers(pipeline: Pipeline, names: readonly (keyof DebugLayers)[], scan: [number, number] | null): { debug: DebugLayers; debugVertexStart?: number } {
  const debug = emptyDebugLayers() as unknown as Record<string, Float32Array | Uint32Array>;
  const view = (name: keyof DebugLayers) => (debugLayerKinds[name] === 'f32'
    ? pipeline.buffer(name as Float32BufferName) : pipeline.buffer(name as Uint32BufferName));
  const wanted = new Set(names);
  const vertexNames = VERTEX_LAYER_NAMES.filter((n) => wanted.has(n));
  // Scanned on the heap views (no copy), within `scan`; then only the window is copied.
  const window = scan ? vertexLayerWindow(vertexNames.map((n) => view(n) as Float32Array), scan[0], scan[1]) : null;
  for (const name of wanted) {
    const v = view(name);
    const vertexLayer = window !== null && (VERTEX_LAYER_NAMES as readonly string[]).includes(name);
    debug[name] = vertexLayer && v.length > 0 ? v.slice(window![0], window![1]) : v.slice();
  }
  return { debug: debug as unknown as DebugLayers, ...(window ? { debugVertexStart: window[0] } : {}) };
}

function emptyDebugLayers(): DebugLayers {
  const out: Record<string, Float32Array | Uint32Array> = {};
  for (const [name, kind] of Object.entries(debugLayerKinds)) {
    out[name] = kind === 'f32' ? new Float32Array(0) : new Uint32Array(0);
  }
  return out as unknown as DebugLayers;
}
