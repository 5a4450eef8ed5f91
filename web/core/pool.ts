// The worker pool behind GroomService (groomService.ts). Each worker holds one long-lived CoreSession with the
// full mesh (the bytes are copied into every worker; the app keeps its own), and grooms a fixed share of the tubes.
// Shares balance cost (tubeCost: vertices + hairs × points per strand), greedily, biggest tube first; they are
// fixed at the first groom of a loaded mesh and kept until the next load, so each worker's caches stay warm for its
// own tubes across restyles and a restyle never re-solves an eigenvector. Results stream per tube (onTube); the
// final result merges the tubes in tube order (merge.ts), so its checksum equals the CLI's whatever the split. A tube's debug layers (field, isolines, rings) come
// with its result only when they changed since the version the app last received (a restyle sends strands only;
// the app keeps the layers it has).
//
// Latest wins: a new groom() supersedes the running job at once (its promise resolves with cancelled = true, not
// merged, and none of its later tube results reach the app); the workers drop it at their next tube boundary.
// A worker that crashes is terminated and replaced by a fresh one that reloads the mesh (STYLE.md: manifold's
// discipline); the job names the tube it was on in `crashes`, and the fresh worker grooms the rest of its share.
// A crash is any of: an error event, a messageerror, a wasm abort reported as fatal, the worker's thread ending
// (its life lock is released: protocol.ts, AliveMessage), or the watchdog: no word from a worker the pool waits on
// for longer than the work in front of it allows (WatchdogLimits). A user's Cancel also replaces a worker that has
// been inside one tube for cancelReplaceMs, so a huge tube cannot hold the next groom back.
import type {
  GroomHandlers,
  GroomOptions,
  GroomPreview,
  GroomResult,
  GroomService,
  LoadResult,
  MeshSource,
  TubeResult,
  WorkerInfo,
} from './groomService';
import { HairtubesError } from './errors';
import type { StatusCode } from './errors';
import type { GroomParams, GroomParamsPatch, StageCounters, TubeReport } from './session';
import { macrotask } from './macrotask';
import { failedTubeStats, mergeTubeResults, mergeTubeResultsInSlices, sumCounters, zeroCounters } from './merge';
import { frameOf } from './frame';
import { FNV1A32_START, fnv1a32Update } from './checksum';
import {
  bufferFromSpare, emptyBuffers, HELD_BUFFER_GROUPS, HELD_GROUP_NAMES, RECYCLE_KEEP_MS, spareWithinLimit, STRAND_BUFFER_NAMES, type StrandBufferName, type StrandVersions,
  applyTimesPatch, timesPatchProblem,
} from './strandBuffers';
import type { StrandBuffers } from './session';
import type { MainToWorker, RecycleRequest, TimesPatchMessage, TubeMessage, TubePart, WireError, WorkerLike, WorkerToMain } from './protocol';
import { joinParts, MIN_PART_STRANDS, partCounts, splitTubes } from './tubeParts';

export type { WorkerLike };

export interface PoolOptions {
  /** Number of workers; default min(hardwareConcurrency − 1, 4), at least 1. */
  workers?: number;
  /**
   * Makes a worker (tests pass an in-process fake); default the module worker worker.ts. `name` is the worker's
   * name, which the module worker uses as the name of its life lock.
   */
  workerFactory?: (name: string) => WorkerLike;
  /** Copy the per-tube debug layers (field, isolines, rings, medial axis) into each TubeResult; default true. */
  debug?: boolean;
  /** A worker slot that crashes this many times in a row without one successful reply is given up; default 3. */
  maxConsecutiveCrashes?: number;
  /** How long a worker may stay silent; defaults DEFAULT_WATCHDOG. */
  watchdog?: Partial<WatchdogLimits>;
  /**
   * Calls onGone once the lock `name` is free, i.e. once the worker holding it is gone; default the page's Web
   * Locks (navigator.locks), none where they are missing (then a silent exit is the watchdog's to catch).
   */
  watchLock?: ((name: string, onGone: () => void) => void) | null;
  /** A user's cancel() replaces a worker that has been grooming one tube for this long; default 2000 ms. */
  cancelReplaceMs?: number;
  /**
   * A huge tube is split over workers (tubeParts.ts) into parts of at least this many strands; default
   * MIN_PART_STRANDS (4096). Infinity: never split.
   */
  minPartStrands?: number;
}

/**
 * The watchdog: while the pool waits on a worker, each message from it re-arms a timer for the work now in front
 * of it — baseMs, plus per tube msPerVertex × its vertices + msPerPoint × its hairs × points per strand (the tube
 * it reported starting, or the next of its share, plus one it may still be finishing), plus msPerByte × the mesh
 * bytes of a load it was sent. The defaults are several times the slowest groom measured (a 1 M-face tube: about
 * 200 µs per vertex in wasm), so only a worker that hangs meets them.
 */
export interface WatchdogLimits {
  baseMs: number;
  msPerVertex: number;
  msPerPoint: number;
  msPerByte: number;
}

export const DEFAULT_WATCHDOG: WatchdogLimits = { baseMs: 10000, msPerVertex: 1, msPerPoint: 0.001, msPerByte: 0.001 };

/** A tube's share of the work (shares and the watchdog): its vertices + hairs × points per strand. */
export function tubeCost(report: Pick<TubeReport, 'vertices'> | undefined, params: GroomParamsPatch): number {
  return (report?.vertices ?? 0) + tubePoints(params);
}

/** Hairs × points per strand: (isolines − 1) × upsample + 1 points ("auto" isolines counted as 32). */
function tubePoints(params: GroomParamsPatch): number {
  const hairs = typeof params.hairsPerTube === 'number' ? params.hairsPerTube : 0;
  const isolines = typeof params.isolines === 'number' ? params.isolines : 32;
  const upsample = typeof params.upsample === 'number' ? params.upsample : 1;
  return hairs * ((isolines - 1) * upsample + 1);
}

/**
 * Split tubes over `workers` by cost: biggest first (ties: lower id), each to the worker with the least cost so
 * far (ties: lower index); each share in tube order. Equal costs give t mod n.
 */
export function splitByCost(costs: readonly number[], workers: number): number[][] {
  const order = costs.map((c, t) => [c, t] as const).sort((a, b) => b[0] - a[0] || a[1] - b[1]);
  const load = new Array<number>(workers).fill(0);
  const shares: number[][] = Array.from({ length: workers }, () => []);
  for (const [cost, tube] of order) {
    let best = 0;
    for (let w = 1; w < workers; w++) if (load[w] < load[best]) best = w;
    load[best] += cost;
    shares[best].push(tube);
  }
  for (const share of shares) share.sort((a, b) => a - b);
  return shares;
}

export function defaultWorkerCount(): number {
  const cores = typeof navigator !== 'undefined' && navigator.hardwareConcurrency ? navigator.hardwareConcurrency : 2;
  return Math.max(1, Math.min(cores - 1, 4));
}

function moduleWorker(name: string): WorkerLike {
  // Written out literally so Vite sees and bundles the worker.
  return new Worker(new URL('./worker.ts', import.meta.url), { type: 'module', name }) as unknown as WorkerLike;
}

function webLocks(): ((name: string, onGone: () => void) => void) | null {
  const locks = typeof navigator !== 'undefined' ? (navigator as { locks?: LockManager }).locks : undefined;
  if (!locks) return null;
  return (name, onGone) => {
    locks.request(name, () => onGone()).catch(() => {});
  };
}

export function createGroomService(options: PoolOptions = {}): GroomService {
  return new Pool(options);
}

class WorkerCrash extends Error {}

interface PendingLoad {
  resolve: (result: LoadResult) => void;
  reject: (error: Error) => void;
}

interface Slot {
  index: number;
  worker: WorkerLike;
  /** Bumped when the worker is replaced: events of a terminated worker are ignored. */
  generation: number;
  /** The live worker's name, which is its life lock's. */
  name: string;
  ready: boolean;
  /** Crashes since the slot's last successful reply (a load, a tube, a done). */
  crashes: number;
  dead: boolean;
  loads: Map<number, PendingLoad>;
  /** The live worker's cumulative counters (from its last done). */
  counters: StageCounters;
  /** The tube the worker said it started (a progress message) and has not answered yet. */
  busy: { tube: number; since: number } | null;
  /** Bytes of the loads sent and not answered (the watchdog's allowance). */
  loadBytes: number;
  watchdog: ReturnType<typeof setTimeout> | null;
  /** Workers this slot has had replaced (crashes and cancels). */
  replaced: number;
}



interface Job {
  jobId: number;
  params: GroomParamsPatch;
  expansion: boolean;
  /** GroomOptions.preview: tube → its descriptions as they arrive, until every tube's are handed to onPreview. */
  preview: { tubes: Map<number, Uint32Array>; transferBytes: number; sent: Omit<GroomPreview, 'tubes'> | null } | null;
  /** GroomOptions.previewOnly (with preview): the workers stop after describing; the job ends cancelled. */
  previewOnly: boolean;
  handlers: GroomHandlers;
  total: number;
  shares: Map<number, number[]>;
  /** Slot → id of its outstanding groom request; a slot leaves the map when its share is finished. */
  requests: Map<number, number>;
  results: Map<number, TubeResult>;
  /** Bytes of typed arrays posted by the workers for this job, as they arrived. */
  transferBytes: number;
  /** The positions merged and hashed as the tubes arrive, while the layout is the last merge's (null: not). */
  early: EarlyMerge | null;
  /** Merged arrays handed back that this job's merges write into (takeSpare; the early merge takes positions). */
  spare: Partial<StrandBuffers>;
  /** Tube → the versions of its result's held groups (TubeMessage.strandVersions). */
  strandVersions: Map<number, StrandVersions>;
  /** Slot → index into its share before which every tube has a result (nextPending's cursor). */
  cursors: Map<number, number>;
  /** Slot → the parts of split tubes in its share (tubeParts.ts), as sent. */
  parts: Map<number, Record<number, TubePart>>;
  /** A split tube → its parts' results as they arrive, until the last one joins them (joinParts). */
  partResults: Map<number, Array<TubeResult | undefined>>;
  /** A split tube → per part, the versions of its held groups and its size (holdMerged holds each part's slice). */
  partVersions: Map<number, Array<{ versions: StrandVersions; strands: number; points: number }>>;
  crashes: Array<{ tube: number; message: string }>;
  started: number;
  validated: boolean;
  settled: boolean;
  resolve: (result: GroomResult) => void;
  reject: (error: Error) => void;
}

class Pool implements GroomService {
  readonly workerCount: number;
  private readonly factory: (name: string) => WorkerLike;
  private readonly debug: boolean;
  private readonly maxCrashes: number;
  private readonly limits: WatchdogLimits;
  private readonly watchLock: ((name: string, onGone: () => void) => void) | null;
  private readonly cancelReplaceMs: number;
  private readonly nonce = Math.random().toString(36).slice(2, 10);
  private readonly slots: Slot[] = [];
  /** Slot → its whole tubes, fixed at the first groom after a load (splitByCost), null until then. */
  private assignment: number[][] | null = null;
  /** The assignment with the parts of huge tubes added (splitTubes), for the current part counts. */
  private split: { counts: number[]; live: string; shares: number[][]; parts: Array<Record<number, TubePart>> } | null = null;
  private readonly minPartStrands: number;
  /** Tube → tubeCost with the params of that first groom. */
  private costs: number[] = [];
  /** Test facility: the tube whose next groom aborts the core (debugAbortOnTube), or null. */
  private abortArmed: number | null = null;
  private nextId = 1;
  private nextJobId = 1;
  private job: Job | null = null;
  private disposed = false;

  /** The mesh every worker holds (a copy of the last source that loaded), and what its load returned. */
  private source: MeshSource | null = null;
  private loaded: LoadResult | null = null;
  private loadMs = 0;
  private loading: Promise<void> | null = null;

  /** Core defaults (from the first ready worker), the accumulated patch, and the last patch the core accepted. */
  private defaults: GroomParams | null = null;
  private accum: GroomParamsPatch = {};
  private validAccum: GroomParamsPatch = {};
  private retiredCounters: StageCounters = zeroCounters();
  /** Tube → version of the debug layers the app was handed (protocol.ts, GroomRequest.debugVersions). */
  private debugHeld = new Map<number, string>();
  /**
   * Tube → per held strand buffer group (strandBuffers.ts HELD_BUFFER_GROUPS) its last two versions with their
   * arrays (views into a merged buffer, offsets from 0), newest first, put back into a result whose worker left
   * them out. Two: a groom may be asked while the previous one's merge is still running.
   */
  private strandHeld = new Map<number, HeldGroups>();
  /** The same for each part of a split tube (tubeParts.ts), by partKey: the part's slice of the merged buffers. */
  private partHeld = new Map<string, HeldGroups>();
  /** The last merge's buffers and layout (groomed tubes and their sizes): unchanged held arrays are reused whole. */
  private lastMerge: { parts: LayoutPart[]; buffers: StrandBuffers; versions: Map<number, StrandVersions> } | null = null;
  /** The ArrayBuffers workers posted in tube results and not handed back yet (recycle() sends only these). */
  private readonly posted = new WeakSet<ArrayBufferLike>();
  /** Tube → the slot whose worker posted its last result. */
  private readonly postedBy = new Map<number, Slot>();
  /** Merged arrays handed back (recycle): the next merge writes into them (MergeInfo.spare), each once. */
  private spare: Partial<StrandBuffers> = {};
  /** Merges running in slices: each ends by holding its groups, so the older held versions are still wanted. */
  private merging = 0;
  private spareExpiry: ReturnType<typeof setTimeout> | null = null;

  constructor(options: PoolOptions) {
    const n = options.workers ?? defaultWorkerCount();
    if (!Number.isInteger(n) || n < 1) throw new HairtubesError('invalid-argument', `createGroomService: workers must be a positive integer, got ${String(n)}`);
    this.workerCount = n;
    this.factory = options.workerFactory ?? moduleWorker;
    this.debug = options.debug !== false;
    this.maxCrashes = options.maxConsecutiveCrashes ?? 3;
    this.limits = { ...DEFAULT_WATCHDOG, ...options.watchdog };
    for (const [key, value] of Object.entries(this.limits)) {
      if (typeof value !== 'number' || !(value >= 0)) throw new HairtubesError('invalid-argument', `createGroomService: watchdog.${key} must be a number ≥ 0, got ${String(value)}`);
    }
    this.watchLock = options.watchLock === undefined ? webLocks() : options.watchLock;
    this.cancelReplaceMs = options.cancelReplaceMs ?? 2000;
    this.minPartStrands = options.minPartStrands ?? MIN_PART_STRANDS;
    if (!(this.minPartStrands >= 1)) throw new HairtubesError('invalid-argument', `createGroomService: minPartStrands must be ≥ 1, got ${String(options.minPartStrands)}`);
    for (let i = 0; i < n; i++) {
      const slot: Slot = {
        index: i, worker: null as unknown as WorkerLike, generation: 0, name: '', ready: false, crashes: 0,
        dead: false, loads: new Map(), counters: zeroCounters(), busy: null, loadBytes: 0, watchdog: null, replaced: 0,
      };
      this.slots.push(slot);
      this.spawn(slot);
    }
  }

  // --- GroomService ------------------------------------------------------------------------------------------------

  load(source: MeshSource): Promise<LoadResult> {
    if (this.disposed) return Promise.reject(new HairtubesError('internal', 'GroomService: used after dispose()'));
    let copy: MeshSource;
    try {
      copy = copySource(source);
    } catch (error) {
      return Promise.reject(error);
    }
    this.supersede();
    const started = now();
    const run = (async () => {
      const live = this.slots.filter((s) => !s.dead);
      if (live.length === 0) throw new HairtubesError('internal', 'no worker could be started');
      const outcomes = await Promise.allSettled(live.map((slot, i) => this.loadOnSlot(slot, copy, i === 0, 1)));
      const failure = outcomes.find((o): o is PromiseRejectedResult => o.status === 'rejected');
      if (failure) {
        // Every worker parses the same bytes, so they normally fail together; if some took the new mesh, put the
        // previous one back so all workers agree with `this.source`.
        const previous = this.source;
        if (previous) {
          live.forEach((slot, i) => {
            if (outcomes[i].status === 'fulfilled') this.loadOnSlot(slot, previous, false, 0).catch(() => {});
          });
        }
        throw failure.reason instanceof WorkerCrash
          ? new HairtubesError('internal', `a worker crashed while loading ${source.name}: ${failure.reason.message}`)
          : failure.reason;
      }
      const result = (outcomes[0] as PromiseFulfilledResult<LoadResult>).value;
      this.source = copy;
      this.loaded = result;
      this.assignment = null;
      this.split = null;
      this.abortArmed = null;
      this.debugHeld.clear();
      this.strandHeld.clear();
      this.partHeld.clear();
      this.lastMerge = null;
      this.spare = {};  // the old mesh's sizes
      this.loadMs = now() - started;
      return result;
    })();
    const settled = run.then(() => undefined, () => undefined);
    this.loading = settled;
    void settled.then(() => {
      if (this.loading === settled) this.loading = null;
    });
    return run;
  }

  groom(patch: GroomParamsPatch, handlers: GroomHandlers = {}, options: GroomOptions = {}): { jobId: number; done: Promise<GroomResult> } {
    const jobId = this.nextJobId++;
    if (this.disposed) return { jobId, done: Promise.reject(new HairtubesError('internal', 'GroomService: used after dispose()')) };
    if (typeof patch !== 'object' || patch === null || Array.isArray(patch)) {
      return { jobId, done: Promise.reject(new HairtubesError('invalid-argument', 'groom: params must be an object')) };
    }
    this.supersede();
    const params = { ...this.accum, ...patch };
    this.accum = params;
    let resolve!: (r: GroomResult) => void;
    let reject!: (e: Error) => void;
    const done = new Promise<GroomResult>((res, rej) => {
      resolve = res;
      reject = rej;
    });
    const job: Job = {
      jobId, params, expansion: options.expansion === true, preview: options.preview === true ? { tubes: new Map(), transferBytes: 0, sent: null } : null, previewOnly: options.preview === true && options.previewOnly === true, handlers, total: 0, shares: new Map(), requests: new Map(), results: new Map(), transferBytes: 0, early: null, spare: {}, strandVersions: new Map(), cursors: new Map(), parts: new Map(), partResults: new Map(), partVersions: new Map(), crashes: [],
      started: now(), validated: false, settled: false, resolve, reject,
    };
    this.job = job;
    if (this.loading) {
      const loading = this.loading;
      void loading.then(() => this.dispatch(job));
    } else {
      this.dispatch(job);
    }
    return { jobId, done };
  }

  cancel(): void {
    const job = this.job;
    if (!job) return;
    for (const slot of this.slots) if (!slot.dead) this.send(slot, { type: 'cancel', jobId: job.jobId });
    this.finish(job, true);
    // A worker deep inside one tube would see the cancel only when that tube ends (a 1 M-face tube: minutes) and
    // hold the next groom back that long: replace it (it loses its caches; the others keep theirs).
    const t = now();
    for (const slot of this.slots) {
      if (!slot.dead && slot.busy && t - slot.busy.since >= this.cancelReplaceMs) this.replace(slot);
    }
  }

  /**
   * Test facility (window.hairtubes.debug.abortOnTube): the next groom of `tube` aborts its worker's core for
   * real; null disarms. One abort per arming; loading a mesh disarms.
   */
  debugAbortOnTube(tube: number | null): void {
    if (tube === null) {
      this.abortArmed = null;
      return;
    }
    const count = this.loaded?.tubeCount ?? 0;
    if (!Number.isInteger(tube) || tube < 0 || tube >= count) {
      throw new HairtubesError('invalid-argument', `debug.abortOnTube: tube must be an integer in [0, ${count}) (the loaded mesh's tubes) or null, got ${String(tube)}`);
    }
    this.abortArmed = tube;
  }

  /** The workers as they are now (window.hairtubes.debug.workers()). */
  workers(): WorkerInfo[] {
    return this.slots.map((s) => ({
      slot: s.index, replacements: s.replaced, dead: s.dead, busyTube: s.busy?.tube ?? -1,
      tubes: [...(this.split?.shares[s.index] ?? this.assignment?.[s.index] ?? [])],
      parts: Object.entries(this.split?.parts[s.index] ?? {}).map(([tube, p]) => ({ tube: Number(tube), index: p.index, of: p.of })),
    }));
  }

  params(): GroomParams {
    return { ...(this.defaults ?? {}), ...this.accum } as GroomParams;
  }

  dispose(): void {
    if (this.disposed) return;
    if (this.job) this.finish(this.job, true);
    this.disposed = true;
    if (this.spareExpiry !== null) clearTimeout(this.spareExpiry);
    this.spare = {};
    for (const slot of this.slots) {
      slot.generation++;
      this.disarm(slot);
      slot.worker.terminate();
      for (const pending of slot.loads.values()) pending.reject(new HairtubesError('internal', 'GroomService disposed'));
      slot.loads.clear();
    }
  }

  // --- workers -----------------------------------------------------------------------------------------------------

  private spawn(slot: Slot): void {
    const generation = ++slot.generation;
    slot.ready = false;
    slot.counters = zeroCounters();
    slot.busy = null;
    slot.loadBytes = 0;
    this.disarm(slot);
    slot.name = `hairtubes-worker:${this.nonce}:${slot.index}:${generation}`;
    let worker: WorkerLike;
    try {
      worker = this.factory(slot.name);
    } catch (error) {
      slot.dead = true;
      slot.worker = { postMessage() {}, addEventListener() {}, terminate() {} };
      console.error('hairtubes: cannot start a worker', error);
      return;
    }
    slot.worker = worker;
    worker.addEventListener('message', (event) => {
      if (slot.generation !== generation) return;
      const message = event.data;
      if (message.type === 'alive') {
        // The worker holds its life lock: ours is granted when its thread ends, however it ends.
        if (message.lock === slot.name && this.watchLock) {
          this.watchLock(message.lock, () => {
            if (slot.generation === generation) this.crash(slot, 'the worker stopped without a word (its thread ended)');
          });
        }
        return;
      }
      this.onMessage(slot, message);
      this.rearm(slot);
    });
    worker.addEventListener('error', (event) => {
      if (slot.generation === generation) this.crash(slot, describeEvent(event, 'worker error'));
    });
    worker.addEventListener('messageerror', (event) => {
      if (slot.generation === generation) this.crash(slot, describeEvent(event, 'message could not be deserialized'));
    });
  }

  private send(slot: Slot, message: MainToWorker, transfer?: Transferable[]): void {
    if (message.type === 'load') slot.loadBytes += sourceBytes(message.source);
    try {
      slot.worker.postMessage(message, transfer);
      if (message.type !== 'cancel' && message.type !== 'recycle') this.rearm(slot);  // neither is answered
    } catch (error) {
      // A DataCloneError would be our bug; a terminated worker cannot throw here. Report it as a crash.
      queueMicrotask(() => this.crash(slot, `postMessage failed: ${String(error)}`));
    }
  }

  private loadOnSlot(slot: Slot, source: MeshSource, withMesh: boolean, retries: number): Promise<LoadResult> {
    if (slot.dead) return Promise.reject(new WorkerCrash('the worker could not be started'));
    const id = this.nextId++;
    const request = new Promise<LoadResult>((resolve, reject) => slot.loads.set(id, { resolve, reject }));
    this.send(slot, { type: 'load', id, source, withMesh });
    return request.catch((error: unknown) => {
      if (error instanceof WorkerCrash && retries > 0 && !this.disposed) return this.loadOnSlot(slot, source, withMesh, retries - 1);
      throw error;
    });
  }

  private onMessage(slot: Slot, message: WorkerToMain): void {
    const job = this.job;
    switch (message.type) {
      case 'ready':
        slot.ready = true;
        this.defaults ??= message.params;
        return;
      case 'loaded': {
        slot.crashes = 0;
        slot.loadBytes = 0;
        const pending = slot.loads.get(message.id);
        slot.loads.delete(message.id);
        pending?.resolve(message.result);
        return;
      }
      case 'progress':
        slot.busy = { tube: message.tube, since: now() };
        if (job && job.jobId === message.jobId && job.requests.has(slot.index)) {
          job.handlers.onProgress?.({
            jobId: job.jobId, done: job.results.size, total: job.total, tube: message.tube, stage: message.stage,
          });
        }
        return;
      case 'tube':
        slot.crashes = 0;
        slot.busy = null;
        if (message.part) {
          if (job && job.jobId === message.jobId && job.requests.has(slot.index)) this.onPart(slot, job, message);
          return;
        }
        if (job && job.jobId === message.jobId && job.requests.has(slot.index) && !job.results.has(message.result.tube)) {
          this.validated(job);
          if (message.result.debug && message.debugVersion) this.debugHeld.set(message.result.tube, message.debugVersion);
          const tube = message.result.tube;
          job.transferBytes += postedBytes(message.result) + patchBytes(message.timesPatch);
          // Before fillHeld adds the held views: only what the worker posted can go back to it (recycle).
          for (const array of Object.values(message.result.buffers ?? {})) if (ArrayBuffer.isView(array)) this.posted.add(array.buffer);
          this.postedBy.set(tube, slot);
          const problem = this.fillHeld(message.result, message.omitted ?? [], message.strandVersions, message.timesPatch);
          if (problem !== null) {
            this.deliver(job, { tube, stats: failedTubeStats(tube, 'internal', `tube ${tube}: ${problem}; groom again`, this.loaded?.report.tubes[tube]) });
            return;
          }
          this.arrived(job, message.result, message.strandVersions);
        }
        return;
      case 'expansion': {
        const preview = job && job.jobId === message.jobId && job.requests.has(slot.index) ? job.preview : null;
        if (!job || !preview || preview.sent) return;
        preview.tubes.set(message.tube, message.words);
        preview.transferBytes += message.words.byteLength;
        job.transferBytes += message.words.byteLength;
        if (preview.tubes.size === job.total) {
          preview.sent = { jobId: job.jobId, transferBytes: preview.transferBytes, ms: now() - job.started };
          const tubes = Array.from({ length: job.total }, (_, t) => preview.tubes.get(t) ?? new Uint32Array(0));
          preview.tubes.clear();
          job.handlers.onPreview?.({ ...preview.sent, tubes });
        }
        return;
      }
      case 'done':
        slot.crashes = 0;
        slot.busy = null;
        slot.counters = message.counters;
        if (job && job.jobId === message.jobId && job.requests.get(slot.index) === message.id) {
          this.defaults ??= message.params;
          this.validated(job);
          job.requests.delete(slot.index);
          this.maybeFinish(job);
        }
        return;
      case 'error':
        slot.busy = null;
        if (slot.loads.has(message.id)) slot.loadBytes = 0;
        this.onError(slot, message.id, message.jobId, message.error, message.fatal === true);
        return;
    }
  }

  /** One part of a split tube (TubeMessage.part): kept until the last part joins them into the tube's result. */
  private onPart(slot: Slot, job: Job, message: TubeMessage): void {
    const { tube } = message.result;
    const part = message.part!;
    const expected = job.parts.get(slot.index)?.[tube];
    if (!expected || expected.index !== part.index || expected.of !== part.of || job.results.has(tube)) return;
    const arrived = job.partResults.get(tube) ?? new Array<TubeResult | undefined>(part.of).fill(undefined);
    if (arrived[part.index]) return;
    this.validated(job);
    if (message.result.debug && message.debugVersion) this.debugHeld.set(tube, message.debugVersion);
    job.transferBytes += postedBytes(message.result) + patchBytes(message.timesPatch);
    // The groups the worker left out, and the t and width a times patch goes over, are the part's held slices.
    const problem = this.fillHeld(message.result, message.omitted ?? [], message.strandVersions, message.timesPatch, this.partHeld.get(partKey(tube, part)));
    if (problem !== null) {
      this.deliver(job, { tube, stats: failedTubeStats(tube, 'internal', `tube ${tube}: ${problem}; groom again`, this.loaded?.report.tubes[tube]) });
      return;
    }
    arrived[part.index] = message.result;
    job.partResults.set(tube, arrived);
    if (message.strandVersions && message.result.buffers) {
      const versions = job.partVersions.get(tube) ?? [];
      versions[part.index] = { versions: message.strandVersions, strands: message.result.stats.strands, points: message.result.stats.points };
      job.partVersions.set(tube, versions);
    }
    if (arrived.some((r) => r === undefined)) return;
    job.partResults.delete(tube);
    const result = joinParts(tube, arrived as TubeResult[]);
    const versions = job.partVersions.get(tube);
    // (Every part's, holes included: a part without versions holds nothing.)
    if (result.stats.status !== 'ok' || !versions || Array.from({ length: part.of }, (_, k) => versions[k]).some((v) => v === undefined)) {
      job.partVersions.delete(tube);
      this.arrived(job, result, undefined);
    } else {
      // The tube's versions are its parts' (the merge keeps the last merge's arrays of a group no part changed).
      const joined = (g: keyof StrandVersions) => versions.map((v) => v.versions[g]).join('|');
      this.arrived(job, result, { times: joined('times'), perStrand: joined('perStrand') });
    }
  }

  /** A tube's result is in (a worker's, or its parts' joined): its versions noted, merged early, delivered. */
  private arrived(job: Job, result: TubeResult, versions: StrandVersions | undefined): void {
    if (versions) job.strandVersions.set(result.tube, versions);
    // The hair on screen is handed back once the viewer has newer hair up: maybe only after this job began.
    if (job.early && !job.early.positions && !job.spare.positions) Object.assign(job.spare, this.takeSpare());
    if (job.early && !addEarly(job.early, result, job.spare)) job.early = null;
    this.deliver(job, result);
  }

  private onError(slot: Slot, id: number, jobId: number | undefined, error: WireError, fatal: boolean): void {
    if (fatal) {
      this.crash(slot, error.message);
      return;
    }
    const pending = slot.loads.get(id);
    if (pending) {
      slot.loads.delete(id);
      pending.reject(new HairtubesError(error.code, error.message, error.tube));
      return;
    }
    const job = this.job;
    if (!job || job.jobId !== jobId || job.requests.get(slot.index) !== id) return;
    if (error.tube < 0 && error.code === 'invalid-argument') {
      // setParams refused the patch: the job fails, and later grooms build on the last accepted parameters.
      if (this.accum === job.params) this.accum = this.validAccum;
      for (const other of this.slots) if (other !== slot && !other.dead) this.send(other, { type: 'cancel', jobId: job.jobId });
      job.settled = true;
      this.job = null;
      job.reject(new HairtubesError(error.code, error.message, error.tube));
      return;
    }
    // Any other request failure: the rest of this worker's share fails with that status.
    this.failRest(job, slot.index, error.code, error.message);
    job.requests.delete(slot.index);
    this.maybeFinish(job);
  }

  /** Terminate a broken worker, start a fresh one with the mesh, and let it finish the share (minus the bad tube). */
  private crash(slot: Slot, message: string): void {
    if (this.disposed || slot.dead) return;
    const busy = slot.busy?.tube;
    this.disarm(slot);
    slot.worker.terminate();
    this.retiredCounters = sumCounters([this.retiredCounters, slot.counters]);
    slot.crashes++;
    slot.replaced++;
    for (const pending of slot.loads.values()) pending.reject(new WorkerCrash(message));
    slot.loads.clear();
    const job = this.job;
    const inJob = job !== null && job.requests.has(slot.index);
    if (job && inJob) {
      const rest = this.remaining(job, slot.index);
      // The tube it said it was on, else the next of its share.
      const tube = busy !== undefined && rest.includes(busy) ? busy : rest[0];
      if (tube !== undefined) {
        if (this.abortArmed === tube) this.abortArmed = null;
        job.crashes.push({ tube, message });
        this.deliver(job, {
          tube,
          stats: failedTubeStats(tube, 'internal', `worker crashed on tube ${tube}: ${message}`, this.loaded?.report.tubes[tube]),
        });
      }
    }
    if (slot.crashes >= this.maxCrashes) {
      slot.dead = true;
      slot.generation++;
      console.error(`hairtubes: worker ${slot.index} crashed ${slot.crashes} times in a row; giving up on it: ${message}`);
      if (job && inJob) {
        this.failRest(job, slot.index, 'internal', `worker ${slot.index} could not be started: ${message}`);
        job.requests.delete(slot.index);
        this.maybeFinish(job);
      }
      return;
    }
    this.spawn(slot);
    if (this.source) this.loadOnSlot(slot, this.source, false, 0).catch(() => {});
    if (job && inJob) {
      const rest = this.remaining(job, slot.index);
      if (rest.length === 0) {
        job.requests.delete(slot.index);
        this.maybeFinish(job);
      } else {
        this.sendGroom(job, slot, rest);
      }
    }
  }

  /** Replace a healthy but busy worker (a user's cancel): not a crash, nothing is reported. */
  private replace(slot: Slot): void {
    this.disarm(slot);
    slot.worker.terminate();
    this.retiredCounters = sumCounters([this.retiredCounters, slot.counters]);
    slot.replaced++;
    for (const pending of slot.loads.values()) pending.reject(new WorkerCrash('the worker was replaced'));
    slot.loads.clear();
    this.spawn(slot);
    if (this.source) this.loadOnSlot(slot, this.source, false, 0).catch(() => {});
  }

  // --- the watchdog ------------------------------------------------------------------------------------------------

  /** Whether the pool waits on this worker: a load or a groom request it has not finished. */
  private awaited(slot: Slot): boolean {
    return slot.loads.size > 0 || (this.job !== null && this.job.requests.has(slot.index));
  }

  /** Restart the slot's timer for the work in front of it (WatchdogLimits), or stop it when nothing is awaited. */
  private rearm(slot: Slot): void {
    this.disarm(slot);
    if (this.disposed || slot.dead || !this.awaited(slot)) return;
    const L = this.limits;
    const tubeMs = (tube: number | undefined) => (tube === undefined ? 0
      : L.msPerVertex * (this.loaded?.report.tubes[tube]?.vertices ?? 0) + L.msPerPoint * tubePoints(this.job?.params ?? this.accum));
    let allowed = L.baseMs + L.msPerByte * slot.loadBytes + tubeMs(slot.busy?.tube);
    const job = this.job;
    if (job && job.requests.has(slot.index)) allowed += tubeMs(this.nextPending(job, slot.index, slot.busy?.tube));
    const generation = slot.generation;
    slot.watchdog = setTimeout(() => {
      slot.watchdog = null;
      if (slot.generation !== generation || this.disposed) return;
      const current = this.job;
      const tube = slot.busy?.tube ?? (current?.requests.has(slot.index) ? this.nextPending(current, slot.index) : undefined);
      const on = tube !== undefined ? `on tube ${tube}` : 'loading the mesh';
      this.crash(slot, `no answer for ${(allowed / 1000).toFixed(1)} s ${on} (watchdog); the worker was replaced`);
    }, allowed);
  }

  private disarm(slot: Slot): void {
    if (slot.watchdog !== null) clearTimeout(slot.watchdog);
    slot.watchdog = null;
  }

  // --- jobs --------------------------------------------------------------------------------------------------------

  private dispatch(job: Job): void {
    if (this.job !== job || job.settled) return;
    const tubeCount = this.source && this.loaded ? this.loaded.tubeCount : 0;
    job.total = tubeCount;
    job.started = now();
    job.spare = this.takeSpare();
    job.early = this.lastMerge ? startEarlyMerge(this.lastMerge.parts) : null;
    if (!this.assignment) {
      // Fixed for this mesh from here on (warm caches), by the params of its first groom.
      const report = this.loaded?.report.tubes ?? [];
      const params = { ...(this.defaults ?? {}), ...job.params };
      this.costs = Array.from({ length: tubeCount }, (_, t) => tubeCost(report[t], params));
      const live = this.slots.filter((s) => !s.dead);
      const split = splitByCost(this.costs, Math.max(1, live.length));
      this.assignment = this.slots.map(() => []);
      live.forEach((slot, i) => { this.assignment![slot.index] = split[i]; });
      if (live.length === 0) this.assignment[0] = split[0];
    }
    const { shares, parts } = this.splitFor(job.params);
    for (const slot of this.slots) {
      const share = [...shares[slot.index]];
      job.shares.set(slot.index, share);
      job.parts.set(slot.index, parts[slot.index]);
      if (slot.dead) continue;
      this.sendGroom(job, slot, share);
    }
    for (const slot of this.slots) {
      if (slot.dead) this.failRest(job, slot.index, 'internal', `worker ${slot.index} could not be started`);
    }
    this.maybeFinish(job);
  }

  /**
   * The shares for a groom of these params: the whole tubes' assignment with the parts of huge tubes added
   * (tubeParts.ts). Recomputed only when a tube's part count changes (hairs per tube, isolines): the whole tubes
   * never move, so a split costs the field of that tube once in each worker that takes a part of it.
   */
  private splitFor(patch: GroomParamsPatch): { shares: number[][]; parts: Array<Record<number, TubePart>> } {
    const assignment = this.assignment ?? [];
    const live = this.slots.filter((s) => !s.dead).map((s) => s.index);
    const params = { ...(this.defaults ?? {}), ...patch };
    const report = this.loaded?.report.tubes ?? [];
    const costs = Array.from({ length: this.loaded?.tubeCount ?? 0 }, (_, t) => tubeCost(report[t], params));
    const hairs = typeof params.hairsPerTube === 'number' ? params.hairsPerTube : 0;
    const counts = partCounts(costs.map(() => tubePoints(params)), hairs, live.length, this.minPartStrands);
    // The same counts over the same live workers: the same shares (a slot given up moves its tubes' parts).
    const same = this.split !== null && this.split.live === live.join(',') && this.split.counts.length === counts.length && this.split.counts.every((c, t) => c === counts[t]);
    if (!same) {
      // Over the live workers only; a dead slot keeps its whole tubes (they fail as its share does).
      const joined = splitTubes(live.map((w) => assignment[w] ?? []), costs, counts);
      const shares = this.slots.map((s) => [...(assignment[s.index] ?? [])]);
      const parts: Array<Record<number, TubePart>> = this.slots.map(() => ({}));
      live.forEach((w, i) => {
        shares[w] = joined.shares[i];
        parts[w] = joined.parts[i];
      });
      this.split = { counts, live: live.join(','), shares, parts };
      this.partHeld.clear();  // the parts' ranges are those of the old counts
    }
    return this.split!;
  }

  private sendGroom(job: Job, slot: Slot, tubes: number[]): void {
    const id = this.nextId++;
    job.requests.set(slot.index, id);
    const all = job.parts.get(slot.index) ?? {};
    const parts: Record<number, TubePart> = {};
    for (const t of tubes) if (all[t]) parts[t] = all[t];
    // A split tube aborts in the worker of its first part only: one abort per arming.
    const armed = this.abortArmed;
    const abort = armed !== null && tubes.includes(armed) && (parts[armed]?.index ?? 0) === 0 ? { abortOnTube: armed } : {};
    this.send(slot, { type: 'groom', id, jobId: job.jobId, params: job.params, tubes, ...(Object.keys(parts).length > 0 ? { parts } : {}), debug: this.debug, debugVersions: this.held(tubes), strandVersions: this.heldStrands(tubes, parts), ...(job.expansion ? { expansion: true } : {}), ...(job.preview && !job.preview.sent ? { preview: true } : {}), ...(job.previewOnly ? { previewOnly: true } : {}), ...abort });
  }

  /**
   * GroomService.recycle: each tube's strand arrays that its worker posted go back to that worker (transferred:
   * empty here afterwards). Views the pool made (held groups, merges) and arrays of a dead slot stay.
   */
  recycle(tubes: readonly TubeResult[], merged?: StrandBuffers): void {
    if (merged && !this.disposed) {
      this.spare = spareWithinLimit(merged);
      this.expireSpare();
    }
    const bySlot = new Map<Slot, { entries: RecycleRequest['tubes']; transfer: ArrayBuffer[] }>();
    for (const result of tubes) {
      const slot = this.postedBy.get(result.tube);
      if (!result.buffers || !slot || slot.dead || this.disposed) continue;
      const buffers: Partial<Record<StrandBufferName, Float32Array | Uint32Array>> = {};
      const transfer: ArrayBuffer[] = [];
      for (const name of STRAND_BUFFER_NAMES) {
        const array = result.buffers[name];
        // A posted array is the only view of its buffer (a recycled one may be shorter than it).
        if (array.byteOffset !== 0 || array.buffer.byteLength === 0 || !this.posted.has(array.buffer) || !(array.buffer instanceof ArrayBuffer)) continue;
        this.posted.delete(array.buffer);
        buffers[name] = array;
        transfer.push(array.buffer);
      }
      if (transfer.length === 0) continue;
      const batch = bySlot.get(slot) ?? { entries: [], transfer: [] };
      batch.entries.push({ tube: result.tube, buffers: buffers as Partial<StrandBuffers> });
      batch.transfer.push(...transfer);
      bySlot.set(slot, batch);
    }
    for (const [slot, batch] of bySlot) this.send(slot, { type: 'recycle', tubes: batch.entries }, batch.transfer);
  }

  /** An idle page does not keep a second groom's worth of arrays (the workers drop theirs after as long). */
  private expireSpare(): void {
    if (this.spareExpiry !== null) clearTimeout(this.spareExpiry);
    this.spareExpiry = setTimeout(() => { this.spare = {}; this.spareExpiry = null; }, RECYCLE_KEEP_MS);
    (this.spareExpiry as { unref?: () => void }).unref?.();  // Node (tests): never keeps the process up
  }

  /**
   * The spare merged arrays a job's merges may write into, taken at its start: none that the last merge still uses
   * (a reused group is the same array in both) or that a held group's latest version views (this job's requests
   * name those). An older version's views (kept for a job asked while a merge ran, which the merge then shifts
   * down) stand in nothing once no merge is running: such an entry goes, and its arrays are taken.
   */
  private takeSpare(): Partial<StrandBuffers> {
    const inUse = new Set<ArrayBufferLike>();
    const older = new Set<ArrayBufferLike>();
    for (const a of Object.values(this.lastMerge?.buffers ?? {})) inUse.add((a as Float32Array).buffer);
    for (const held of this.allHeld()) {
      for (const list of Object.values(held)) {
        (list ?? []).forEach((entry, k) => {
          for (const a of Object.values(entry.arrays)) if (a) (k === 0 || this.merging > 0 ? inUse : older).add(a.buffer);
        });
      }
    }
    const out: Partial<Record<StrandBufferName, Float32Array | Uint32Array>> = {};
    const taken = new Set<ArrayBufferLike>();
    for (const name of STRAND_BUFFER_NAMES) {
      const a = this.spare[name];
      if (a && a.buffer.byteLength > 0 && !inUse.has(a.buffer)) {
        out[name] = a;
        if (older.has(a.buffer)) taken.add(a.buffer);
      }
    }
    // The older held versions viewing a taken array go (the merge will write over it).
    if (taken.size > 0) {
      for (const held of this.allHeld()) {
        for (const [group, list] of Object.entries(held)) {
          held[group] = (list ?? []).filter((entry, k) => k === 0 || !Object.values(entry.arrays).some((a) => a && taken.has(a.buffer)));
        }
      }
    }
    this.spare = {};
    return out as Partial<StrandBuffers>;
  }

  /** Every held group's entries: the whole tubes' and the split tubes' parts'. */
  private *allHeld(): Iterable<HeldGroups> {
    yield* this.strandHeld.values();
    yield* this.partHeld.values();
  }

  /** The versions held of each tube (of `parts`: of the part this worker grooms), for GroomRequest.strandVersions. */
  private heldStrands(tubes: number[], parts: Record<number, TubePart> = {}): Record<number, StrandVersions> {
    const out: Record<number, StrandVersions> = {};
    for (const t of tubes) {
      const h = parts[t] ? this.partHeld.get(partKey(t, parts[t])) : this.strandHeld.get(t);
      const times = h?.times?.[0];
      const perStrand = h?.perStrand?.[0];
      if (times && perStrand) out[t] = { times: times.version, perStrand: perStrand.version };
    }
    return out;
  }

  /**
   * Put the held arrays back into a result whose worker left groups out, and with a times patch the held t and
   * width it applies to (result.timesPatch: the merge writes it over them). What is wrong, or null.
   */
  private fillHeld(result: TubeResult, omitted: readonly string[], versions: StrandVersions | undefined, patch?: TimesPatchMessage, held = this.strandHeld.get(result.tube)): string | null {
    const missing = 'its worker left out strand arrays the app does not hold';
    const buffers = result.buffers as unknown as Record<string, Float32Array | Uint32Array> | undefined;
    if (!buffers || !versions) return omitted.length === 0 && !patch ? null : missing;
    const fill = (g: keyof typeof HELD_BUFFER_GROUPS, version: string) => {
      const entry = held?.[g]?.find((e) => e.version === version);
      if (!entry) return false;
      for (const name of HELD_BUFFER_GROUPS[g]) {
        const array = entry.arrays[name];
        if (!array) return false;
        buffers[name] = array;
      }
      return true;
    };
    for (const group of omitted) {
      if (!(HELD_GROUP_NAMES as string[]).includes(group) || !fill(group as keyof typeof HELD_BUFFER_GROUPS, versions[group as keyof typeof HELD_BUFFER_GROUPS])) return missing;
    }
    if (patch) {
      if (!fill('times', patch.base)) return missing;
      const { strands, t, width } = patch;
      const problem = timesPatchProblem({ strands, t, width }, result.buffers!.offsets);
      if (problem !== null) return `its t and width patch does not fit its strands (${problem})`;
      result.timesPatch = { strands, t, width };
    }
    return null;
  }

  /** After a merge: hold each groomed tube's groups (a split tube's: each part's too) as views into the merged buffers. */
  private holdMerged(job: Job, merged: { tubes: TubeResult[]; buffers: StrandBuffers }): void {
    let strandAt = 0;
    let pointAt = 0;
    const b = merged.buffers;
    for (const r of merged.tubes) {
      if (r.stats.status !== 'ok' || !r.buffers) continue;
      const S = Math.max(0, r.buffers.offsets.length - 1);
      const P = r.buffers.positions.length / 3;
      const versions = job.strandVersions.get(r.tube);
      const parts = job.partVersions.get(r.tube);
      // (A split tube's versions are its parts', held per part below.)
      if (versions && !parts) this.strandHeld.set(r.tube, holdRange(this.strandHeld.get(r.tube) ?? {}, versions, b, strandAt, pointAt, S, P));
      if (parts) {
        let s = strandAt;
        let p = pointAt;
        for (const [index, part] of parts.entries()) {
          const key = partKey(r.tube, { index, of: parts.length });
          this.partHeld.set(key, holdRange(this.partHeld.get(key) ?? {}, part.versions, b, s, p, part.strands, part.points));
          s += part.strands;
          p += part.points;
        }
      }
      if (r.timesPatch) {
        // Its t and width were the held version's until here: from now on the merge's, with the patch written in.
        r.buffers.t = b.t.subarray(pointAt, pointAt + P);
        r.buffers.width = b.width.subarray(pointAt, pointAt + P);
        delete r.timesPatch;
      }
      strandAt += S;
      pointAt += P;
    }
  }

  /**
   * The last merge's arrays of every held group whose version is the same in this job for every groomed tube, when
   * the layout is the same: the merge keeps those arrays as they are (no copy), and the viewer sees the same
   * offsets and tube arrays.
   */
  private reusable(job: Job, parts: readonly LayoutPart[]): Partial<StrandBuffers> {
    const arrays: Partial<Record<StrandBufferName, Float32Array | Uint32Array>> = {};
    const last = this.lastMerge;
    if (!last || parts.length === 0 || !sameLayout(last.parts, parts)) return {};
    for (const group of HELD_GROUP_NAMES) {
      const same = (tube: number) => {
        const now = job.strandVersions.get(tube)?.[group];
        return now !== undefined && now === last.versions.get(tube)?.[group];
      };
      if (!parts.every((p) => same(p.tube))) continue;
      for (const name of HELD_BUFFER_GROUPS[group]) arrays[name] = last.buffers[name];
    }
    return arrays as Partial<StrandBuffers>;
  }

  private held(tubes: number[]): Record<number, string> {
    const out: Record<number, string> = {};
    for (const t of tubes) {
      const v = this.debugHeld.get(t);
      if (v !== undefined) out[t] = v;
    }
    return out;
  }

  /** Whether the slot's work on this tube is in: the tube's result, or the slot's part of a split tube. */
  private answered(job: Job, slotIndex: number, tube: number): boolean {
    if (job.results.has(tube)) return true;
    const part = job.parts.get(slotIndex)?.[tube];
    return part !== undefined && job.partResults.get(tube)?.[part.index] !== undefined;
  }

  /** The first tube of the slot's share without a result (other than `skip`); amortised O(1) per call. */
  private nextPending(job: Job, slotIndex: number, skip?: number): number | undefined {
    const share = job.shares.get(slotIndex) ?? [];
    let c = job.cursors.get(slotIndex) ?? 0;
    while (c < share.length && this.answered(job, slotIndex, share[c])) c++;
    job.cursors.set(slotIndex, c);
    for (let i = c; i < share.length; i++) {
      if (share[i] !== skip && !this.answered(job, slotIndex, share[i])) return share[i];
    }
    return undefined;
  }

  private remaining(job: Job, slotIndex: number): number[] {
    return (job.shares.get(slotIndex) ?? []).filter((t) => !this.answered(job, slotIndex, t));
  }

  private failRest(job: Job, slotIndex: number, code: StatusCode | string, message: string): void {
    job.early = null;  // a tube the layout expected has no strands
    for (const tube of this.remaining(job, slotIndex)) {
      this.deliver(job, { tube, stats: failedTubeStats(tube, code, message, this.loaded?.report.tubes[tube]) });
    }
  }

  private deliver(job: Job, result: TubeResult): void {
    job.results.set(result.tube, result);
    job.handlers.onTube?.(result, job.jobId);
    job.handlers.onProgress?.({
      jobId: job.jobId, done: job.results.size, total: job.total, tube: result.tube, stage: 'buffers',
    });
  }

  private validated(job: Job): void {
    if (job.validated) return;
    job.validated = true;
    this.validAccum = job.params;
  }

  private maybeFinish(job: Job): void {
    if (!job.settled && job.requests.size === 0 && this.job === job) this.finish(job, job.previewOnly);
  }

  private supersede(): void {
    if (this.job) this.finish(this.job, true);
  }

  /**
   * A superseded or cancelled job is not merged: nobody shows it (GroomResult.cancelled), and merging and hashing
   * each one that had tubes in was most of the main thread's work in a drag. Its tubes are what arrived, its
   * buffers empty, its stats theirs without a checksum; the merge state (lastMerge, the held groups) stays the last
   * finished groom's, and the spare arrays the job took go back for the next merge.
   */
  private dropCancelled(job: Job, counters: StageCounters): void {
    const taken: Partial<Record<StrandBufferName, Float32Array | Uint32Array>> = { ...job.spare };
    if (job.early?.positions && !taken.positions) taken.positions = job.early.positions;
    const spare = this.spare as Partial<Record<StrandBufferName, Float32Array | Uint32Array>>;
    let returned = false;
    for (const name of STRAND_BUFFER_NAMES) {
      if (taken[name] && !spare[name] && !this.disposed) {
        spare[name] = taken[name];
        returned = true;
      }
    }
    if (returned) this.expireSpare();
    const tubes = [...job.results.values()].sort((a, b) => a.tube - b.tube);
    // Not merged: a patched tube gets its own t and width, the held ones with the patch written over a copy.
    for (const r of tubes) {
      if (!r.timesPatch || !r.buffers) continue;
      const t = r.buffers.t.slice();
      const width = r.buffers.width.slice();
      applyTimesPatch(r.timesPatch, r.buffers.offsets, t, width);
      r.buffers.t = t;
      r.buffers.width = width;
      delete r.timesPatch;
    }
    const stats = mergeTubeResults(tubes.map((t) => ({ tube: t.tube, stats: t.stats })), {
      counters, loadMs: this.loadMs, runMs: now() - job.started, frame: frameOf(this.loaded?.report), warnings: this.loaded?.report.warnings,
    }).stats;
    job.resolve({
      jobId: job.jobId, cancelled: true, tubes, stats: { ...stats, checksum: '' }, buffers: emptyBuffers(), crashes: job.crashes,
      transferBytes: job.transferBytes, ...(job.preview?.sent ? { preview: job.preview.sent } : {}),
    });
  }

  private finish(job: Job, cancelled: boolean): void {
    if (job.settled) return;
    job.settled = true;
    if (this.job === job) this.job = null;
    for (const slot of this.slots) if (!this.awaited(slot)) this.disarm(slot);
    const counters = sumCounters([this.retiredCounters, ...this.slots.map((s) => s.counters)]);
    if (cancelled) {
      this.dropCancelled(job, counters);
      return;
    }
    // In slices: a big groom's merge is seconds of work, and the page must keep drawing meanwhile.
    const results = [...job.results.values()];
    const parts = layoutParts(results);
    const reuse = this.reusable(job, parts);
    const early = job.early?.positions && earlyComplete(job.early, parts) ? job.early : null;
    if (early?.positions) reuse.positions = early.positions;
    // The spare arrays the early merge did not take, and any handed back since.
    const spare = Object.assign(job.spare, this.takeSpare());
    for (const name of Object.keys(reuse) as StrandBufferName[]) delete spare[name];
    this.merging++;
    mergeTubeResultsInSlices(results, { counters, loadMs: this.loadMs, runMs: now() - job.started, frame: frameOf(this.loaded?.report), warnings: this.loaded?.report.warnings, reuse, spare, ...(early ? { positionsHash: early.hash } : {}) }, { yieldToEventLoop: macrotask })
      .finally(() => { this.merging--; })
      .then((merged) => {
        this.holdMerged(job, merged);
        this.lastMerge = { parts, buffers: merged.buffers, versions: job.strandVersions };
        return merged;
      })
      .then((merged) => job.resolve({
        jobId: job.jobId,
        cancelled: false,
        tubes: merged.tubes,
        stats: merged.stats,
        buffers: merged.buffers,
        crashes: job.crashes,
        transferBytes: job.transferBytes,
        ...(job.preview?.sent ? { preview: job.preview.sent } : {}),
      }), (error: unknown) => job.reject(error instanceof Error ? error : new Error(String(error))));
  }
}

/** Per held group (strandBuffers.ts HELD_BUFFER_GROUPS) its last two versions with their arrays, newest first. */
type HeldGroups = Partial<Record<string, Array<{ version: string; arrays: Partial<Record<StrandBufferName, Float32Array | Uint32Array>> }>>>;

/** The key of a split tube's part in Pool.partHeld. */
function partKey(tube: number, part: TubePart): string {
  return `${tube}:${part.index}/${part.of}`;
}

/**
 * Hold the groups of strands [strandAt, +S) and points [pointAt, +P) of the merged buffers `b` (a tube's, or a
 * split tube's part's) under these versions, offsets from 0; the two newest versions of each group are kept.
 */
function holdRange(held: HeldGroups, versions: StrandVersions, b: StrandBuffers, strandAt: number, pointAt: number, S: number, P: number): HeldGroups {
  const remember = (group: keyof typeof HELD_BUFFER_GROUPS, arrays: Partial<Record<StrandBufferName, Float32Array | Uint32Array>>) => {
    const list = (held[group] ?? []).filter((e) => e.version !== versions[group]);
    held[group] = [{ version: versions[group], arrays }, ...list].slice(0, 2);
  };
  remember('times', { t: b.t.subarray(pointAt, pointAt + P), width: b.width.subarray(pointAt, pointAt + P) });
  const offsets = new Uint32Array(S + 1);
  for (let k = 0; k <= S; k++) offsets[k] = b.offsets[strandAt + k] - pointAt;
  remember('perStrand', {
    offsets, tube: b.tube.subarray(strandAt, strandAt + S), r: b.r.subarray(strandAt, strandAt + S),
    theta: b.theta.subarray(strandAt, strandAt + S), rootUV: b.rootUV.subarray(2 * strandAt, 2 * (strandAt + S)),
    color: b.color.subarray(3 * strandAt, 3 * (strandAt + S)),
  });
  return held;
}

/** One groomed tube of a merge's layout: its strands and points, in tube order. */
interface LayoutPart {
  tube: number;
  strands: number;
  points: number;
}

function layoutParts(results: readonly TubeResult[]): LayoutPart[] {
  return [...results].sort((a, b) => a.tube - b.tube)
    .filter((r) => r.stats.status === 'ok' && r.buffers)
    .map((r) => ({ tube: r.tube, strands: (r.buffers as StrandBuffers).offsets.length - 1, points: (r.buffers as StrandBuffers).positions.length / 3 }));
}

/**
 * The merged positions of a restyle that keeps the last merge's layout, copied in as each tube arrives and hashed
 * over the longest run of arrived tubes from the first, so the merge at the end has neither left to do: the main
 * thread's share of a restyle then overlaps the workers' (a 92 MB copy and hash for the sample at 4000 hairs).
 */
interface EarlyMerge {
  parts: LayoutPart[];
  index: Map<number, number>;  // tube → its part
  pointAt: number[];           // each part's first point
  arrived: boolean[];
  /** Allocated when the first tube fits the layout (a hairs change is off it from the first tube: no 92 MB then). */
  positions: Float32Array | null;
  points: number;
  hashed: number;              // parts hashed so far (a prefix)
  hash: number;
}

function startEarlyMerge(parts: LayoutPart[]): EarlyMerge {
  const pointAt: number[] = [];
  let points = 0;
  for (const p of parts) {
    pointAt.push(points);
    points += p.points;
  }
  return {
    parts, index: new Map(parts.map((p, k) => [p.tube, k])), pointAt, arrived: parts.map(() => false),
    positions: null, points, hashed: 0, hash: FNV1A32_START,
  };
}

/** Copy an arrived tube in and hash what can be; false when it does not fit the layout (the merge then does it all). */
function addEarly(e: EarlyMerge, result: TubeResult, spare: Partial<StrandBuffers>): boolean {
  const k = e.index.get(result.tube);
  const b = result.buffers;
  if (result.stats.status !== 'ok' || !b) return k === undefined;
  if (k === undefined || e.arrived[k] || b.positions.length !== e.parts[k].points * 3 || b.offsets.length - 1 !== e.parts[k].strands) return false;
  if (!e.positions) {
    // Every part is copied in before the merge takes it (earlyComplete), so a spare array needs no zeroing.
    e.positions = (bufferFromSpare('positions', e.points * 3, spare.positions) as Float32Array | null) ?? new Float32Array(e.points * 3);
    delete spare.positions;
  }
  const positions = e.positions;
  positions.set(b.positions, e.pointAt[k] * 3);
  e.arrived[k] = true;
  while (e.hashed < e.parts.length && e.arrived[e.hashed]) {
    const from = e.pointAt[e.hashed] * 3;
    const part = positions.subarray(from, from + e.parts[e.hashed].points * 3);
    e.hash = fnv1a32Update(e.hash, new Uint8Array(part.buffer, part.byteOffset, part.byteLength));
    e.hashed++;
  }
  return true;
}

/** Every part arrived and hashed, and the job groomed exactly the layout's tubes. */
function earlyComplete(e: EarlyMerge, parts: readonly LayoutPart[]): boolean {
  return e.hashed === e.parts.length && sameLayout(e.parts, parts);
}

/** The same groomed tubes with the same sizes, in order: equal layouts concatenate alike. */
function sameLayout(a: readonly LayoutPart[], b: readonly LayoutPart[]): boolean {
  return a.length === b.length && a.every((p, k) => p.tube === b[k].tube && p.strands === b[k].strands && p.points === b[k].points);
}

/** The bytes of a times patch's arrays (none without one). */
function patchBytes(patch: TimesPatchMessage | undefined): number {
  return patch ? patch.strands.byteLength + patch.t.byteLength + patch.width.byteLength : 0;
}

/** The bytes of the typed arrays a worker posted in a tube result. */
function postedBytes(result: TubeResult): number {
  let n = result.expansion?.byteLength ?? 0;
  for (const group of [result.buffers, result.debug]) {
    for (const v of Object.values(group ?? {})) if (ArrayBuffer.isView(v)) n += v.byteLength;
  }
  return n;
}

function copySource(source: MeshSource): MeshSource {
  if (source.kind === 'blob') {
    if (!(source.blob instanceof Blob)) throw new HairtubesError('invalid-argument', 'load: blob must be a Blob');
    return source; // immutable: shared, never copied (a 60 MB drop cost 220 ms of main thread in copies)
  }
  if (source.kind === 'file') {
    if (!(source.bytes instanceof Uint8Array)) throw new HairtubesError('invalid-argument', 'load: bytes must be a Uint8Array');
    return { ...source, bytes: source.bytes.slice() };
  }
  return {
    ...source,
    positions: source.positions.slice(),
    indices: source.indices.slice(),
    ...(source.uvs ? { uvs: source.uvs.slice() } : {}),
    ...(source.colors ? { colors: source.colors.slice() } : {}),
  };
}

function sourceBytes(source: MeshSource): number {
  if (source.kind === 'file') return source.bytes.byteLength;
  if (source.kind === 'blob') return source.blob.size;
  return source.positions.byteLength + source.indices.byteLength + (source.uvs?.byteLength ?? 0) + (source.colors?.byteLength ?? 0);
}

function describeEvent(event: { message?: string; error?: unknown }, fallback: string): string {
  if (event && typeof event.message === 'string' && event.message) return event.message;
  if (event && event.error instanceof Error) return event.error.message;
  return fallback;
}

function now(): number {
  return typeof performance !== 'undefined' ? performance.now() : Date.now();
}
