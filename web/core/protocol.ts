// The messages between the worker pool (pool.ts, main thread) and one worker (worker.ts → handler.ts).
// Request ids pair a request with its reply (meshoptimizer's `{id, resolve|reject}` RPC); groom jobs also carry
// a jobId, shared by every worker of the pool, so a reply of a superseded job is recognised and dropped.
// Latest wins: a worker grooms one tube at a time and yields between tubes, so a newer groom/cancel/load is seen
// and the stale job stops. Typed arrays in replies are copies out of the wasm heap and travel in transfer lists.
import type { HeldBufferGroup, StrandVersions, TimesPatch } from './strandBuffers';
import type { GroomProgress, LoadResult, MeshSource, Stage, TubeResult } from './groomService';
import type { GroomParams, GroomParamsPatch, StageCounters, StrandBuffers } from './session';
import type { StatusCode } from './errors';

// --- main → worker -----------------------------------------------------------------------------------------------

export interface LoadRequest {
  type: 'load';
  id: number;
  /** Structured-cloned (copied) into the worker: the app keeps its bytes. */
  source: MeshSource;
  /** Copy the cleaned mesh layers into the reply (one worker of the pool does; the others skip the copy). */
  withMesh?: boolean;
}

export interface GroomRequest {
  type: 'groom';
  id: number;
  jobId: number;
  /** The accumulated patch over the core defaults (keys replace whole), so every worker ends up identical. */
  params: GroomParamsPatch;
  /** This worker's share, groomed in this order, one at a time. */
  tubes: number[];
  /**
   * Tube → the part of its strands this worker grooms, when the pool split the tube over workers (tubeParts.ts):
   * RunOptions.part. Such a tube's result holds that part only (TubeMessage.part; its held groups and times patch
   * are the part's, strandVersions below names the part's), and only part 0 sends the tube's debug layers,
   * descriptions and preview.
   */
  parts?: Record<number, TubePart>;
  /** Copy the per-tube debug layers (field, isolines, rings, medial axis); default true. */
  debug?: boolean;
  /**
   * Tube → version of the debug layers the app already holds (from an earlier TubeMessage.debugVersion). A tube's
   * layers are copied and sent only when its version differs: they change only when its field or rings are
   * recomputed, so a restyle (hairs, ramps, seed) sends strands alone.
   */
  debugVersions?: Record<number, string>;
  /** Also send each groomed tube's expansion description (TubeResult.expansion). */
  expansion?: boolean;
  /**
   * Before grooming the share, describe each of its tubes with the style deferred (CoreSession.run deferStyle:
   * only the strands a description carries as points are styled) and post an ExpansionMessage per tube; then
   * groom the share as usual. The page draws the descriptions on the GPU while the exact strands are made.
   */
  preview?: boolean;
  /** With preview: stop after the descriptions (a drag's step; its release grooms exactly): done, cancelled. */
  previewOnly?: boolean;
  /**
   * Tube → versions of the strand buffer groups the app holds (strandBuffers.ts HELD_BUFFER_GROUPS, from an
   * earlier TubeMessage.strandVersions): a group whose version is unchanged is left out of the tube's result (its
   * arrays empty, listed in TubeMessage.omitted), so a frizz restyle sends positions and labels, not t, width or
   * the per-strand arrays. For a tube of `parts`: the versions the app holds of this worker's part.
   */
  strandVersions?: Record<number, StrandVersions>;
  /**
   * Test facility (window.hairtubes.debug.abortOnTube, README): the core aborts for real when it grooms this tube
   * (CoreSession.debugAbortOnTube). Sent in one request at most per arming.
   */
  abortOnTube?: number;
}

export interface CancelRequest {
  type: 'cancel';
  jobId: number;
}

/**
 * Strand arrays of an earlier groom that the page no longer holds, handed back (transferred) to the worker that
 * posted them. Its next run of that tube copies out of the heap into them (RunOptions.recycle), not into fresh
 * memory: faulting a fresh array in cost several times the copy itself (a restyle of the sample at 4000 hairs per
 * tube spent 100–380 ms of its worker's time in those copies, 15–30 ms into touched memory). No reply.
 */
export interface RecycleRequest {
  type: 'recycle';
  tubes: Array<{ tube: number; buffers: Partial<StrandBuffers> }>;
}

export type MainToWorker = LoadRequest | GroomRequest | CancelRequest | RecycleRequest;

// --- worker → main -----------------------------------------------------------------------------------------------

/** Posted once by a fresh worker when its core is up: the core version and its default parameters. */
export interface ReadyMessage {
  type: 'ready';
  version: string;
  params: GroomParams;
}

/**
 * Posted by a fresh worker once it holds its life lock (a Web Lock named after the worker, held until the
 * worker's thread ends): the pool then waits on the same lock, which it is granted the moment the worker is
 * gone, however it went (terminated, closed, killed out of memory), with or without an error event.
 */
export interface AliveMessage {
  type: 'alive';
  lock: string;
}

export interface LoadedMessage {
  type: 'loaded';
  id: number;
  result: LoadResult;
}

/** Part `index` of `of` of a tube's strands (session.ts partStrands). */
export interface TubePart {
  index: number;
  of: number;
}

export interface TubeMessage {
  type: 'tube';
  jobId: number;
  /** The part of the tube's strands the result holds (GroomRequest.parts); absent: all of them. */
  part?: TubePart;
  /** Its typed arrays are transferred. */
  result: TubeResult;
  /** Present with result.debug: the version of those layers (unique across workers and restarts). */
  debugVersion?: string;
  /** Present with result.buffers: the versions of its held groups. */
  strandVersions?: StrandVersions;
  /** Groups left out of result.buffers (empty arrays) because the app holds these versions. */
  omitted?: HeldBufferGroup[];
  /**
   * t and width left out of result.buffers (empty) too, though their version (strandVersions.times) is new: they are
   * the held version `base` with the patch's strands written over (a restyle with strays that change length
   * rewrites only the strays'). The pool puts the held arrays in and the merge writes the patch over them.
   */
  timesPatch?: TimesPatchMessage;
}

/** A TimesPatch (strandBuffers.ts) and the held times version it applies to; its arrays are transferred. */
export interface TimesPatchMessage extends TimesPatch {
  base: string;
}

/** A tube's strands as descriptions, from a GroomRequest with `preview` (before its exact strands). */
export interface ExpansionMessage {
  type: 'expansion';
  jobId: number;
  tube: number;
  /** CoreSession.expansionWords (empty: the tube has no strands); transferred. */
  words: Uint32Array;
}

/** A tube is about to be groomed (its worker's share position `index` of `count`). */
export interface ProgressMessage {
  type: 'progress';
  jobId: number;
  tube: number;
  stage: Stage;
  index: number;
  count: number;
}

export interface DoneMessage {
  type: 'done';
  id: number;
  jobId: number;
  /** true when a newer request stopped this job before its last tube. */
  cancelled: boolean;
  /** This worker's pipeline counters (cumulative over the worker's life). */
  counters: StageCounters;
  /** The worker's full parameters after the job's patch. */
  params: GroomParams;
}

export interface WireError {
  code: StatusCode;
  message: string;
  /** The tube the error concerns, -1 for the whole request. */
  tube: number;
}

export interface ErrorMessage {
  type: 'error';
  /** The request id, -1 for an error outside any request (a failed start). */
  id: number;
  jobId?: number;
  error: WireError;
  /**
   * The worker's core is unusable (a wasm abort, a failed start): the pool terminates it and starts a fresh one
   * (STYLE.md, manifold's discipline).
   */
  fatal?: boolean;
}

export type WorkerToMain = AliveMessage | ReadyMessage | LoadedMessage | TubeMessage | ExpansionMessage | ProgressMessage | DoneMessage | ErrorMessage;

/** What a worker (or a fake in a test) must offer the pool: the subset of the DOM Worker the pool uses. */
export interface WorkerLike {
  postMessage(message: MainToWorker, transfer?: Transferable[]): void;
  addEventListener(type: 'message', listener: (event: { data: WorkerToMain }) => void): void;
  addEventListener(type: 'error' | 'messageerror', listener: (event: { message?: string; error?: unknown }) => void): void;
  terminate(): void;
}

/** The function a handler posts with (worker.ts: `self.postMessage`; tests: a recorder). */
export type Post = (message: WorkerToMain, transfer?: Transferable[]) => void;

export type { GroomProgress };
