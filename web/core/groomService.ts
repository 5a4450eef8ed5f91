// The contract between the app (web/app, web/viewer) and the worker pool (web/core/pool.ts): what the main thread
// may ask of the core and what comes back. Everything here is plain records and typed arrays, so it can cross
// postMessage; strand buffers arrive as transferred copies and the main thread never copies them again.
import type {
  DebugLayers,
  GroomParams,
  GroomParamsPatch,
  GroomStats,
  StrandBuffers,
  TubeStats,
  ValidationReport,
} from './session';
import type { PositionsBox } from './positionsBox';
import type { TimesPatch } from './strandBuffers';

/** A mesh as the app hands it over: file bytes the core parses (OBJ, PLY) or indexed triangles (glTF via three.js). */
export type MeshSource =
  | { kind: 'file'; name: string; format: 'obj' | 'ply'; bytes: Uint8Array }
  /** A dropped file, not read on the main thread: each worker reads it (a Blob crosses to a worker by reference). */
  | { kind: 'blob'; name: string; format: 'obj' | 'ply'; blob: Blob }
  | {
      kind: 'indexed';
      name: string;
      positions: Float32Array;
      indices: Uint32Array;
      uvs?: Float32Array;
      colors?: Float32Array;
    };

export interface LoadResult {
  name: string;
  tubeCount: number;
  report: ValidationReport;
  /**
   * The cleaned mesh for display (positions, fan triangles, polygon edges, vertex → tube), and its vertex normals
   * when the worker made them (normals.ts; three.js's computeVertexNormals, byte for byte).
   */
  mesh: Pick<DebugLayers, 'meshPositions' | 'meshTriangles' | 'meshEdges' | 'vertexTube'> & {
    meshNormals?: Float32Array;
    /** three.js's bounding sphere of meshPositions, [cx, cy, cz, radius], made by the worker (positionsBox.ts sphereOf). */
    meshSphere?: [number, number, number, number];
  };
}

/** One tube's hair, streamed as soon as its worker has it. */
export interface TubeResult {
  tube: number;
  stats: TubeStats;
  /** Absent when the tube failed (stats.status !== 'ok'). */
  buffers?: StrandBuffers;
  /**
   * Only between the pool and its merge (never in a settled GroomResult): buffers.t and width are a held version
   * of the tube's, and these strands' t and width (the strays') are to be written over them (protocol.ts
   * TubeMessage.timesPatch). A listener of GroomHandlers.onTube sees such a tube before the merge.
   */
  timesPatch?: TimesPatch;
  /** The box of buffers.positions, made by the worker as it copied them (positionsBox.ts); with buffers. */
  positionsBox?: PositionsBox;
  /**
   * The tube's strands as data (docs/method.md §12c; expansion.ts reads it), when the groom asked for it
   * (GroomOptions.expansion) and the tube was groomed.
   */
  expansion?: Uint32Array;
  /**
   * Field values of this tube's clean vertices (NaN elsewhere), its isolines, rings and medial axis. The
   * per-vertex layers (field, segment, geodesic) hold the window of clean vertices from the tube's first to its
   * last (the pool's worker cuts them: a thousand full-length copies of mostly NaN were 832 MB); value i is
   * vertex vertexStart + i. Absent vertexStart: 0 (the layers span the whole mesh, as CoreSession.run gives them).
   */
  debug?: Pick<
    DebugLayers,
    | 'field' | 'isolinePoints' | 'isolineOffsets' | 'ringPoints' | 'ringOffsets' | 'medialPoints' | 'medialOffsets'
    | 'cellPoints' | 'cellOffsets' | 'cellTube' | 'subTubeRingPoints' | 'subTubeRingOffsets' | 'subTubeInfo'
    | 'isolineFlags' | 'ringFlags' | 'geodesic' | 'segment'
  > & { vertexStart?: number };
}

export type Stage = 'load' | 'operators' | 'field' | 'rings' | 'strands' | 'buffers';

export interface GroomProgress {
  jobId: number;
  /** Tubes finished so far, of `total`. */
  done: number;
  total: number;
  /** The tube and stage being worked on, when known. */
  tube?: number;
  stage?: Stage;
}

export interface GroomResult {
  jobId: number;
  /**
   * true when a newer groom() or cancel() superseded this job (or it was previewOnly). Such a job is not merged:
   * `tubes` are the results that arrived, `buffers` are empty and `stats` count those tubes without a checksum.
   */
  cancelled: boolean;
  /** All tubes in tube order (failed ones included, with their status and message). */
  tubes: TubeResult[];
  /** Merged like the CLI's --stats (same checksum over the concatenated positions). */
  stats: GroomStats;
  /** All groomed tubes' strands concatenated in tube order. */
  buffers: StrandBuffers;
  /** Worker crashes during this job, each naming the tube it was grooming. */
  crashes: Array<{ tube: number; message: string }>;
  /** Bytes of typed arrays the workers posted for this job (strands, debug layers, descriptions). */
  transferBytes?: number;
  /** The preview handed to onPreview (GroomOptions.preview), without its words; absent: none was made. */
  preview?: Omit<GroomPreview, 'tubes'>;
}

export interface GroomHandlers {
  onTube?: (result: TubeResult, jobId: number) => void;
  onProgress?: (progress: GroomProgress) => void;
  /** A groom asked with GroomOptions.preview: every tube's descriptions, before any exact strands. */
  onPreview?: (preview: GroomPreview) => void;
}

/** The descriptions of every tube of a groom (GroomOptions.preview), sent ahead of its exact strands. */
export interface GroomPreview {
  jobId: number;
  /** Per tube of the mesh, in tube order: its expansion words (empty: no strands; expansion.ts reads them). */
  tubes: Uint32Array[];
  /** Bytes the workers posted for them. */
  transferBytes: number;
  /** From the groom's start to the last tube's descriptions. */
  ms: number;
}

export interface GroomOptions {
  /** Also send each groomed tube's expansion description (TubeResult.expansion); default false. */
  expansion?: boolean;
  /**
   * First describe every tube with the style deferred and hand the descriptions to onPreview, then groom as usual
   * (docs/method.md §12d); default false. For restyles and new strands of the same layout (previewableChange): the page shows the descriptions on the
   * GPU while the exact strands are made.
   */
  preview?: boolean;
  /**
   * With preview: the descriptions only, no exact strands (a control's drag: its release grooms exactly). The job
   * resolves cancelled, with no tube results, once every worker has described its share.
   */
  previewOnly?: boolean;
}

export interface GroomService {
  /** Load a mesh into every worker. Rejects with a HairtubesError for a bad file; the previous mesh stays loaded. */
  load(source: MeshSource): Promise<LoadResult>;
  /**
   * Groom with these parameters (a patch over the current ones). Latest wins: starting a job supersedes the
   * previous one, whose promise resolves with cancelled = true. Rejects only for invalid parameters.
   */
  groom(params: GroomParamsPatch, handlers?: GroomHandlers, options?: GroomOptions): { jobId: number; done: Promise<GroomResult> };
  /** Supersede the running job (its promise resolves with cancelled = true); caches stay warm. */
  cancel(): void;
  /** The full current parameters. */
  params(): GroomParams;
  readonly workerCount: number;
  dispose(): void;
  /**
   * Test facility (window.hairtubes.debug.abortOnTube, README): the next groom of this tube aborts its worker's
   * core for real; null disarms. Throws invalid-argument for a tube the loaded mesh does not have.
   */
  debugAbortOnTube?(tube: number | null): void;
  /**
   * Hand a groom back when the page holds it no more (the controller: its tube results when a newer groom is done,
   * its merged buffers once nothing pins them, e.g. the viewer has newer hair up). The tubes' strand arrays go back
   * to the workers that posted them, whose next runs of those tubes copy into them instead of into fresh memory
   * (protocol.ts RecycleRequest; the arrays are empty here afterwards), and the next merge writes into the merged
   * arrays (`merged`) where no later merge or held group still uses them.
   */
  recycle?(tubes: readonly TubeResult[], merged?: StrandBuffers): void;
  /** The workers as they are now (window.hairtubes.debug.workers()). */
  workers?(): WorkerInfo[];
}

/** One worker of the pool. */
export interface WorkerInfo {
  slot: number;
  /** Workers of this slot replaced so far (crashes, the watchdog, a cancel of a stuck worker). */
  replacements: number;
  /** Set when the slot gave up after repeated crashes. */
  dead: boolean;
  /** The tube it is grooming, or -1. */
  busyTube: number;
  /** Its tubes (the cost split of the loaded mesh; empty before the first groom), whole or a part. */
  tubes: number[];
  /** The huge tubes among them it grooms a part of (tubeParts.ts): part `index` of `of` of their strands. */
  parts?: Array<{ tube: number; index: number; of: number }>;
}
