// Hand-written declarations of the wasm module built from embind.cpp (checked against the runtime module
// by tests/unit/bindings.test.ts). Every method returns a JSON string or a typed array; nothing throws.

/** Every call that can fail returns this, as JSON. */
export type StatusRecord =
  | { ok: true }
  | { ok: false; code: StatusCode; message: string; tube: number };

export type StatusCode =
  | 'invalid-argument'
  | 'parse-error'
  | 'empty-mesh'
  | 'non-finite'
  | 'unsupported-topology'
  | 'no-valid-field'
  | 'solver-failed'
  | 'resource-limit'
  | 'internal';

export type MeshFormat = 'obj' | 'ply' | 'auto';

/** Strand buffers (docs/method.md §11) and debug layers. */
export type Float32BufferName =
  | 'positions' | 'r' | 'theta' | 'rootUV' | 'color' | 't' | 'width'
  | 'meshPositions' | 'field' | 'isolinePoints' | 'ringPoints' | 'medialPoints' | 'cellPoints' | 'subTubeRingPoints' | 'geodesic' | 'segment';
export type Uint32BufferName =
  | 'offsets' | 'tube' | 'flags' | 'clump'
  | 'meshTriangles' | 'meshEdges' | 'vertexTube' | 'isolineOffsets' | 'ringOffsets' | 'medialOffsets'
  | 'cellOffsets' | 'cellTube' | 'subTubeRingOffsets' | 'subTubeInfo' | 'isolineFlags' | 'ringFlags';
export type BufferName = Float32BufferName | Uint32BufferName;

export interface Pipeline {
  /** Parse and load a mesh file (bytes are copied in). A parse error keeps the previous mesh. */
  loadMesh(bytes: Uint8Array, format: MeshFormat): string;
  /** Load positions + indices (glTF via three.js). Empty faceSizes = triangles; empty uvs/colors = none. */
  loadIndexed(positions: Float32Array, indices: Uint32Array, faceSizes: Uint32Array, uvs: Float32Array,
              colors: Float32Array): string;
  /** Apply the keys present in the JSON params object on top of the current ones (README: Parameters). */
  setParams(json: string): string;
  /** The current parameters as a full JSON params object. */
  params(): string;
  /** JSON: the parameter schema, {"params": ParamSpec[]} (web/core/params.ts; README: Parameters). */
  schema(): string;
  /** JSON array of tube ids this pipeline grooms ([] = all). */
  setActiveTubes(idsJson: string): string;
  /**
   * Deferred style (default false; kept across runs): run() writes flags and clump as always, but styled
   * positions, t and width only for the strands the expansion descriptions carry as explicit points, and no
   * per-strand array (offsets, tube, r, theta, rootUV, color); every other value of those is unspecified (a GPU
   * preview expands the strands from expansion()). stats() then has "checksum": "". Turning it off makes the next
   * run rewrite every array it left stale; bufferVersion moves for every array a run writes.
   */
  setStyleDeferred(deferred: boolean): void;
  /** Bring the groom up to date; per-tube failures are in stats(), not in this status. */
  run(): string;
  tubeCount(): number;
  /** JSON: validation report. */
  report(): string;
  /** JSON: the `--stats` record (per tube, totals, checksum, counters). */
  stats(): string;
  /** The same record with `"checksum": ""`: hashing the positions is serial (~200 ms for 12.8 M points). */
  statsWithoutChecksum(): string;
  /** JSON: per tube file vertex indices and field values, eigenvalues. */
  field(): string;
  /** JSON: stage recomputation counters. */
  counters(): string;
  /** Matrix Market text of L (mass = false) or M (mass = true) over the welded vertices. */
  matrixMarket(mass: boolean): string;
  /** JSON: { fileToRow: number[] } (-1 for dropped vertices). */
  fileVertexMap(): string;
  /**
   * A VIEW into the wasm heap, valid only until the next call into the module. Copy it (slice()) before
   * keeping or transferring it: Chromium refuses to transfer a heap view.
   */
  buffer(name: Float32BufferName): Float32Array;
  buffer(name: Uint32BufferName): Uint32Array;
  /**
   * A strand buffer's version: it grows whenever run() rewrites that array, so an unchanged version means an
   * earlier copy is still exact. 0 for a name that is not a strand buffer.
   */
  bufferVersion(name: BufferName): number;
  /**
   * The box of the last run's positions: [minX, minY, minZ, maxX, maxY, maxZ] (a NaN coordinate left out of its
   * axis; no points: +∞ … −∞). web/core/positionsBox.ts boxOf computes the same box in JS.
   */
  positionsBox(): number[];
  /** The last run's strand sets, in buffer order: one span of positions, t and width each (pointSpan). */
  pointSpanCount(): number;
  /** Span `index`'s point count, without reading its points (0 past pointSpanCount()). */
  pointSpanPoints(index: number): number;
  /**
   * Span `index`'s positions (points × 3), t or width (points): a VIEW into the heap, valid until the next call
   * into the module (copy it). Concatenated in index order they are buffer(name), which the core would have to
   * copy them all to make; null for another name or an index past pointSpanCount(). With the style on, the set is
   * styled when read, into one scratch: read each set's arrays one after another (its second and third arrays
   * cost nothing then), not every set's positions and then every set's t.
   */
  pointSpan(name: 'positions' | 't' | 'width', index: number): Float32Array | null;
  /**
   * pointSpan of strands [first, first + count) of span `index` only (count clipped to the span's strands): with
   * the style on, only those strands are styled, and their floats are those pointSpan gives them. A VIEW into the
   * heap, valid until the next call into the module (copy it); null as pointSpan.
   */
  pointSpanWindow(name: 'positions' | 't' | 'width', index: number, first: number, count: number): Float32Array | null;
  /** The box (as positionsBox) of pointSpanWindow('positions', index, first, count); none styles again. */
  pointSpanWindowBox(index: number, first: number, count: number): number[];
  /** Span `index`'s strand count (0 past pointSpanCount()); its points are these strands' (pointSpanPoints). */
  strandSpanStrands(index: number): number;
  /**
   * Span `index`'s r and theta (strands), rootUV (strands × 2) or color (strands × 3): a VIEW into the set's own
   * arrays in the heap, valid until the next call into the module (copy it). Concatenated in index order they are
   * buffer(name), which the core concatenates only when asked; null for another name or an index past
   * pointSpanCount().
   */
  strandSpan(name: 'r' | 'theta' | 'rootUV' | 'color', index: number): Float32Array | null;
  /**
   * The tube's expansion descriptions after the last run (docs/method.md §12c, README "Expansion format"): the
   * number of strand sets, then per set its length in words and its words. A view into the heap, valid until the
   * next call (copy it); empty when the tube was not groomed.
   */
  expansion(tube: number): Uint32Array;
  /**
   * Test facility (README: window.hairtubes.debug): the next run() that grooms this tube aborts the runtime, as
   * an out-of-memory abort does (a RuntimeError "Aborted()"; the module is unusable after it). -1 = off.
   */
  debugAbortOnTube(tube: number): void;
  /** Free the C++ object. */
  delete(): void;
}

export interface HairtubesCore {
  Pipeline: { new (): Pipeline };
  /** The version, package.json's (compiled in by wasm/CMakeLists.txt), e.g. "0.1.0". */
  version(): string;
}

export interface CoreOptions {
  wasmBinary?: ArrayBuffer | Uint8Array;
  locateFile?: (path: string, prefix: string) => string;
}

export default function createHairtubesCore(options?: CoreOptions): Promise<HairtubesCore>;
