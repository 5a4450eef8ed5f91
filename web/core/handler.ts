// The worker's brain, without the Worker: a message handler over one long-lived CoreSession (STYLE.md: one
// pipeline per worker). worker.ts feeds it `onmessage` events; tests call handle() directly with a recorder as
// `post`. Grooming goes one tube at a time (setActiveTubes([t]); run(); post the copies) and yields to the event
// loop between tubes, so a newer groom, a cancel or a load arriving meanwhile stops the stale job: a slider drag
// never queues stale work. The per-tube caches of the pipeline survive switching the active tube (pipeline.h),
// so a restyle re-runs only the stages whose inputs changed — and sends only the strands: a tube's debug layers go
// out again only when its rings were rebuilt or the app does not hold their current version.
import type { LoadResult, TubeResult } from './groomService';
import { HairtubesError, isHairtubesError } from './errors';
import type { CoreSession, DebugLayers, RunResult, StrandBuffers } from './session';
import { transferList, vertexLayerWindow } from './session';
import { failedTubeStats } from './merge';
import type { GroomRequest, LoadRequest, MainToWorker, Post, RecycleRequest, TimesPatchMessage, WireError } from './protocol';
import { STRAND_STRAY } from '../io/strandData';
import { macrotask } from './macrotask';
import { vertexNormals } from './normals';
import { sphereOf } from './positionsBox';
import {
  HELD_BUFFER_GROUPS, HELD_GROUP_NAMES, RECYCLE_KEEP_MS, RECYCLE_LIMIT_BYTES, STRAND_BUFFER_NAMES, STRAND_BUFFERS, type HeldBufferGroup, type StrandVersions,
} from './strandBuffers';

/** What the handler needs of a CoreSession (a fake in tests may implement just this). */
export type SessionLike = Pick<
  CoreSession,
  'loadMesh' | 'loadIndexed' | 'setParams' | 'params' | 'setActiveTubes' | 'run' | 'tubeCount' | 'report' | 'counters' | 'positionsBox'
> & Partial<Pick<CoreSession, 'debugAbortOnTube' | 'expansionWords'>>;

export interface HandlerOptions {
  /** Resolves after the event loop had a chance to deliver pending messages (default: a macrotask tick). */
  yieldToEventLoop?: () => Promise<void>;
}

const TUBE_DEBUG_NAMES = [
  'field', 'isolinePoints', 'isolineOffsets', 'ringPoints', 'ringOffsets', 'medialPoints', 'medialOffsets',
  'cellPoints', 'cellOffsets', 'cellTube', 'subTubeRingPoints', 'subTubeRingOffsets', 'subTubeInfo',
  'isolineFlags', 'ringFlags', 'geodesic', 'segment',
] as const;
const MESH_NAMES = ['meshPositions', 'meshTriangles', 'meshEdges', 'vertexTube'] as const;
/** RunOptions.leaveOut for a run whose strand buffers nobody reads (a preview's, the debug layers' second run). */
const leaveEverything = () => STRAND_BUFFER_NAMES;

export class Handler {
  /** The job being groomed; a newer groom, a cancel or a load replaces it, and its loop stops at the next tube. */
  private current: { jobId: number } | null = null;
  private readonly yieldToEventLoop: () => Promise<void>;
  /** Tube → version of its current debug layers; a new version whenever its rings or its fracture changed. */
  private readonly debugVersions = new Map<number, string>();
  /** The fracture params the current debug versions were made with (sub-tubes and cells are debug layers too). */
  private debugFracture = '';
  /**
   * Tube → versions of its held strand buffer groups as this worker's core has them (strandBuffers.ts), whether
   * its t and width are a stray restyle's (then the next restyle changes them, whatever it is), and the strands
   * whose t and width differ from the strands' own in that version (the strays that changed length).
   */
  private readonly strandVersions = new Map<number, { versions: StrandVersions; restyledTimes: boolean; modified: Uint32Array }>();
  private readonly nonce = Math.random().toString(36).slice(2, 10);
  private versionSeq = 0;
  /** Tube → arrays the page handed back (RecycleRequest): its next run copies into them. */
  private readonly recycled = new Map<number, { buffers: Partial<StrandBuffers>; bytes: number }>();
  private recycledBytes = 0;
  private recycleExpiry: ReturnType<typeof setTimeout> | null = null;

  constructor(
    private readonly session: SessionLike,
    private readonly post: Post,
    options: HandlerOptions = {},
  ) {
    this.yieldToEventLoop = options.yieldToEventLoop ?? macrotask;
  }

  /** Announce a fresh worker: its core version and default parameters. */
  ready(version: string): void {
    this.post({ type: 'ready', version, params: this.session.params() });
  }

  /** Handle one message. Never rejects: failures are posted as error messages (fatal ones ask for a new worker). */
  async handle(message: MainToWorker): Promise<void> {
    switch (message.type) {
      case 'load':
        this.load(message);
        return;
      case 'groom':
        return this.groom(message);
      case 'cancel':
        if (this.current?.jobId === message.jobId) this.current = null;
        return;
      case 'recycle':
        this.takeBack(message);
        return;
      default:
        this.post({
          type: 'error',
          id: -1,
          error: { code: 'invalid-argument', message: `worker: unknown message ${JSON.stringify(message)}`, tube: -1 },
        });
    }
  }

  /**
   * Keep the arrays of a RecycleRequest for their tubes' next runs: only typed arrays of each name's type, at most
   * RECYCLE_LIMIT_BYTES in all, and for RECYCLE_KEEP_MS after the last request (an idle tab does not hold them).
   */
  private takeBack(message: RecycleRequest): void {
    if (!Array.isArray(message.tubes)) return;
    for (const entry of message.tubes) {
      if (!entry || !Number.isInteger(entry.tube) || entry.tube < 0 || typeof entry.buffers !== 'object' || entry.buffers === null) continue;
      const buffers: Partial<Record<keyof StrandBuffers, Float32Array | Uint32Array>> = {};
      let bytes = 0;
      for (const name of STRAND_BUFFER_NAMES) {
        const array: unknown = entry.buffers[name];
        const kind = STRAND_BUFFERS[name].kind;
        if (kind === 'f32' ? !(array instanceof Float32Array) : !(array instanceof Uint32Array)) continue;
        buffers[name] = array as Float32Array | Uint32Array;
        bytes += (array as Float32Array | Uint32Array).buffer.byteLength;
      }
      this.dropRecycled(entry.tube);
      if (bytes === 0 || this.recycledBytes + bytes > RECYCLE_LIMIT_BYTES) continue;
      this.recycled.set(entry.tube, { buffers: buffers as Partial<StrandBuffers>, bytes });
      this.recycledBytes += bytes;
    }
    if (this.recycleExpiry !== null) clearTimeout(this.recycleExpiry);
    this.recycleExpiry = setTimeout(() => this.dropRecycled(), RECYCLE_KEEP_MS);
    (this.recycleExpiry as { unref?: () => void }).unref?.();  // Node (tests): never keeps the process up
  }

  /** The arrays handed back for this tube, taken (they leave with its result), or undefined. */
  private takeRecycled(tube: number): Partial<StrandBuffers> | undefined {
    const entry = this.recycled.get(tube);
    if (!entry) return undefined;
    this.dropRecycled(tube);
    return entry.buffers;
  }

  /** Forget the arrays handed back for one tube, or for all. */
  private dropRecycled(tube?: number): void {
    if (tube === undefined) {
      this.recycled.clear();
      this.recycledBytes = 0;
      return;
    }
    const entry = this.recycled.get(tube);
    if (!entry) return;
    this.recycled.delete(tube);
    this.recycledBytes -= entry.bytes;
  }

  private load(message: LoadRequest): void {
    this.current = null; // the mesh changes under any running job
    this.dropRecycled();  // sized for the old mesh's tubes
    const s = this.session;
    try {
      const source = message.source;
      if (source.kind === 'file') {
        s.loadMesh(source.bytes, source.format);
      } else if (source.kind === 'blob') {
        throw new HairtubesError('invalid-argument', 'load: a blob source must be read first (worker.ts does)');
      } else {
        s.loadIndexed(source.positions, source.indices, undefined, source.uvs, source.colors);
      }
      this.debugVersions.clear();
      this.strandVersions.clear();
      const tubeCount = s.tubeCount();
      const report = s.report();
      let mesh: LoadResult['mesh'] = {
        meshPositions: new Float32Array(0),
        meshTriangles: new Uint32Array(0),
        meshEdges: new Uint32Array(0),
        vertexTube: new Uint32Array(0),
      };
      if (message.withMesh !== false) {
        // The cleaned mesh layers are built at load; a run over a tube id that does not exist grooms nothing and
        // copies them out (cheap: no tube is touched, every cache survives).
        s.setActiveTubes([tubeCount]);
        mesh = pick(s.run({ debug: MESH_NAMES }).debug, MESH_NAMES);
        // Here, not on the main thread: half a second for a 1 M-face mesh.
        mesh.meshNormals = vertexNormals(mesh.meshPositions, mesh.meshTriangles);
        const sphere = sphereOf(mesh.meshPositions);  // and its bounding sphere (40 ms for 690 k vertices)
        if (sphere) mesh.meshSphere = sphere;
      }
      const result: LoadResult = { name: source.name, tubeCount, report, mesh };
      this.post({ type: 'loaded', id: message.id, result }, transferList(mesh));
    } catch (error) {
      this.fail(message.id, undefined, error, -1);
    }
  }

  private async groom(message: GroomRequest): Promise<void> {
    const job = { jobId: message.jobId };
    this.current = job;
    const s = this.session;
    const debug = message.debug !== false;
    try {
      s.setParams(message.params);
    } catch (error) {
      if (this.current === job) this.current = null;
      this.fail(message.id, message.jobId, error, -1);
      return;
    }
    const count = message.tubes.length;
    const held = message.debugVersions ?? {};
    const current = s.params();
    const fracture = JSON.stringify([current.fracture ?? null, current.geodesic ?? false]);
    if (fracture !== this.debugFracture) {
      this.debugVersions.clear();
      this.debugFracture = fracture;
    }
    // The counters before each tube's first run of this job: a preview's run may be the one that rebuilt it.
    const countersBefore = new Map<number, ReturnType<SessionLike['counters']>>();
    if (message.preview) {
      if (!(await this.preview(message, job, countersBefore))) return this.done(message, true);
    }
    if (message.previewOnly) {  // a drag's step: its release grooms exactly
      if (this.current === job) this.current = null;
      return this.done(message, true);
    }
    for (let index = 0; index < count; index++) {
      if (this.current !== job) return this.done(message, true);
      const tube = message.tubes[index];
      const part = message.parts?.[tube];  // one part of a huge tube's strands (its held groups are the part's)
      this.post({ type: 'progress', jobId: message.jobId, tube, stage: 'operators', index, count });
      let result: TubeResult;
      let debugVersion: string | undefined;
      let strandVersions: StrandVersions | undefined;
      let omitted: HeldBufferGroup[] = [];
      let timesBase: string | undefined;  // the held times version this tube's t and width go out as a patch over
      let lengthChange = false;
      let timesRefreshed = false;
      let timesPatch: TimesPatchMessage | undefined;
      let previouslyModified: Uint32Array = new Uint32Array(0);
      try {
        const before = countersBefore.get(tube) ?? s.counters();
        const ringsBefore = before.rings;
        s.setActiveTubes([tube]);
        if (message.abortOnTube === tube) {
          // Test facility (protocol.ts): the run below aborts the core for real.
          if (!s.debugAbortOnTube) throw new HairtubesError('invalid-argument', 'this core cannot abort on request (no debugAbortOnTube)');
          s.debugAbortOnTube(tube);
        }
        // After the core ran, before the copy: the held groups the page has in this tube's current version stay in
        // the heap (merge.ts hashes the merged positions, so no checksum here either).
        const leaveOut = () => {
          const rebuilt = s.counters().strands !== before.strands;
          const had = this.strandVersions.get(tube);
          previouslyModified = had?.modified ?? previouslyModified;
          ({ versions: strandVersions, lengthChange, timesRefreshed } = this.nextStrandVersions(tube, rebuilt, current));
          omitted = heldGroups(strandVersions, message.strandVersions?.[tube]);
          // New t and width of the same strands differ from the held ones on strays only: a patch over those.
          const heldTimes = message.strandVersions?.[tube]?.times;
          timesBase = !rebuilt && timesRefreshed && heldTimes !== undefined && heldTimes === had?.versions.times ? heldTimes : undefined;
          const out: string[] = omitted.flatMap((g) => HELD_BUFFER_GROUPS[g]);
          return timesBase ? [...out, ...HELD_BUFFER_GROUPS.times] : out;
        };
        // The strands whose t and width a new times version changed (this run's strays, when they change length) are
        // recorded; against the held version the patch also carries those it had changed (back to the strands' own).
        const patchTimes = (flags: Uint32Array) => {
          const entry = this.strandVersions.get(tube);
          if (!entry || !timesRefreshed) return null;
          entry.modified = lengthChange ? strandsFlagged(flags, STRAND_STRAY) : new Uint32Array(0);
          return timesBase ? unionAscending(previouslyModified, entry.modified) : null;
        };
        const run = part
          ? s.run({ debug: false, checksum: false, part, leaveOut, patchTimes })
          : s.run({ debug: false, checksum: false, leaveOut, patchTimes, recycle: this.takeRecycled(tube) });
        result = tubeResult(tube, run);
        if (result.buffers && timesBase !== undefined && run.timesPatch) timesPatch = { base: timesBase, ...run.timesPatch };
        // Here, not on the main thread; by the core (a JS pass over the copy cost the worker ~20 ns a point).
        if (result.buffers) result.positionsBox = part ? run.positionsBox : s.positionsBox();
        if (!result.buffers) {
          strandVersions = undefined;
          omitted = [];
          this.strandVersions.delete(tube);
        } else if (timesBase !== undefined && !timesPatch) {
          throw new HairtubesError('internal', `tube ${tube}: its t and width were left out without a patch`);
        }
        const first = !part || part.index === 0;  // the tube's layers and descriptions come with its first part
        if (message.expansion && result.buffers && first) {
          if (!s.expansionWords) throw new HairtubesError('invalid-argument', 'this core cannot describe its strands (no expansionWords)');
          result.expansion = s.expansionWords(tube);  // before the debug run below, which leaves the same buffers
        }
        if (s.counters().rings !== ringsBefore || !this.debugVersions.has(tube)) {
          this.debugVersions.set(tube, `${this.nonce}:${++this.versionSeq}`);
        }
        const version = this.debugVersions.get(tube);
        if (debug && result.buffers && held[tube] !== version && first) {
          // Everything is cached now: this second run only copies the layers out.
          // Only this tube's layers, its vertex layers over its own window (a 300-tube groom copied the whole
          // mesh's layers for every tube: 10–23 s of a 0.7 s groom).
          const run = s.run({ debug: TUBE_DEBUG_NAMES, debugWindow: true, checksum: false, leaveOut: leaveEverything });
          result.debug = run.debugVertexStart !== undefined
            ? { ...pick(run.debug, TUBE_DEBUG_NAMES), vertexStart: run.debugVertexStart }
            : windowVertexLayers(pick(run.debug, TUBE_DEBUG_NAMES));
          debugVersion = version;
        }
      } catch (error) {
        if (this.current === job) this.current = null;
        this.fail(message.id, message.jobId, error, tube);
        return;
      }
      const transfer = transferList(...[result.buffers, result.debug].filter((g) => g !== undefined));
      if (result.expansion) transfer.push(result.expansion.buffer as ArrayBuffer);  // a slice() of the heap: never shared
      if (timesPatch) transfer.push(...[timesPatch.strands, timesPatch.t, timesPatch.width].map((a) => a.buffer as ArrayBuffer));
      this.post({
        type: 'tube', jobId: message.jobId, result, ...(part ? { part } : {}), ...(debugVersion ? { debugVersion } : {}),
        ...(strandVersions ? { strandVersions } : {}), ...(omitted.length > 0 ? { omitted } : {}),
        ...(timesPatch ? { timesPatch } : {}),
      }, transfer);
      // Let a newer groom / cancel / load in before the next tube.
      if (index + 1 < count) await this.yieldToEventLoop();
    }
    const cancelled = this.current !== job;
    if (!cancelled) this.current = null;
    this.done(message, cancelled);
  }

  /**
   * The preview phase of a groom (GroomRequest.preview): each tube of the share described with its style deferred
   * — only strays and the other strands a description carries as points are styled, nothing is copied out but
   * the words — and posted. A tube that cannot be described posts empty words: its exact groom below says why.
   * False when a newer job superseded this one meanwhile.
   */
  private async preview(message: GroomRequest, job: { jobId: number }, countersBefore: Map<number, ReturnType<SessionLike['counters']>>): Promise<boolean> {
    const s = this.session;
    for (let index = 0; index < message.tubes.length; index++) {
      if (this.current !== job) return false;
      const tube = message.tubes[index];
      if ((message.parts?.[tube]?.index ?? 0) > 0) continue;  // the worker of its first part describes the tube
      let words: Uint32Array = new Uint32Array(0);
      try {
        const before = s.counters();
        countersBefore.set(tube, before);
        s.setActiveTubes([tube]);
        s.run({ debug: false, checksum: false, deferStyle: true, leaveOut: leaveEverything });
        // New strands (a density preview): the page's held groups of this tube are the old strands' from now on,
        // even if this job is superseded before its exact half and the next one finds the strands current.
        if (s.counters().strands !== before.strands) this.strandVersions.delete(tube);
        if (s.expansionWords) words = s.expansionWords(tube);
      } catch {
        words = new Uint32Array(0);  // the exact groom of this tube reports the failure
      }
      this.post({ type: 'expansion', jobId: message.jobId, tube, words }, [words.buffer as ArrayBuffer]);
      if (index + 1 < message.tubes.length) await this.yieldToEventLoop();
    }
    return this.current === job;
  }

  /**
   * The tube's held-group versions after a run: new ones when its strands were rebuilt (or it has none yet);
   * t and width also whenever strays change length or changed them in the run before (back to the plain t).
   */
  private nextStrandVersions(tube: number, rebuilt: boolean, params: ReturnType<SessionLike['params']>): { versions: StrandVersions; lengthChange: boolean; timesRefreshed: boolean } {
    const fresh = () => `${this.nonce}:${++this.versionSeq}`;
    const had = this.strandVersions.get(tube);
    const strays = params.strays;
    const lengthChange = (strays?.percent ?? 0) > 0 && (strays?.length ?? 0) !== 0;
    const timesRefreshed = !had || rebuilt || lengthChange || had.restyledTimes;
    const versions: StrandVersions = {
      times: timesRefreshed ? fresh() : had.versions.times,
      perStrand: !had || rebuilt ? fresh() : had.versions.perStrand,
    };
    // modified: what patchTimes records for a new times version (none until it does).
    const modified = timesRefreshed ? new Uint32Array(0) : had.modified;
    this.strandVersions.set(tube, { versions, restyledTimes: lengthChange, modified });
    return { versions, lengthChange, timesRefreshed };
  }

  private done(message: GroomRequest, cancelled: boolean): void {
    try {
      this.post({
        type: 'done',
        id: message.id,
        jobId: message.jobId,
        cancelled,
        counters: this.session.counters(),
        params: this.session.params(),
      });
    } catch (error) {
      this.fail(message.id, message.jobId, error, -1);
    }
  }

  /** A HairtubesError is data (the request failed, the core is fine); anything else means the core is gone. */
  private fail(id: number, jobId: number | undefined, error: unknown, tube: number): void {
    const wire = toWireError(error, tube);
    const fatal = !isHairtubesError(error);
    this.post({ type: 'error', id, ...(jobId === undefined ? {} : { jobId }), error: wire, ...(fatal ? { fatal } : {}) });
  }
}

export function toWireError(error: unknown, tube = -1): WireError {
  if (isHairtubesError(error)) return { code: error.code, message: error.message, tube: error.tube >= 0 ? error.tube : tube };
  const message = error instanceof Error ? `${error.name}: ${error.message}` : String(error);
  return { code: 'internal', message, tube };
}

/** The strands whose flags have `bit`, ascending. */
export function strandsFlagged(flags: Uint32Array, bit: number): Uint32Array {
  let n = 0;
  for (let s = 0; s < flags.length; s++) if (flags[s] & bit) n++;
  const out = new Uint32Array(n);
  for (let s = 0, k = 0; s < flags.length; s++) if (flags[s] & bit) out[k++] = s;
  return out;
}

/** The union of two ascending lists, ascending, each value once. */
export function unionAscending(a: Uint32Array, b: Uint32Array): Uint32Array {
  const out = new Uint32Array(a.length + b.length);
  let i = 0, j = 0, k = 0;
  while (i < a.length || j < b.length) {
    const v = j >= b.length || (i < a.length && a[i] <= b[j]) ? a[i] : b[j];
    if (i < a.length && a[i] === v) i++;
    if (j < b.length && b[j] === v) j++;
    out[k++] = v;
  }
  return out.slice(0, k);
}

/**
 * The held groups whose version the app already holds: the worker leaves them out, and the pool puts its own
 * copies back before anything reads the result (pool.ts, fillHeld).
 */
export function heldGroups(versions: StrandVersions, held: StrandVersions | undefined): HeldBufferGroup[] {
  return held ? HELD_GROUP_NAMES.filter((g) => held[g] === versions[g]) : [];
}

/** One tube's result out of a run restricted to that tube (its buffers hold exactly that tube's strands). */
function tubeResult(tube: number, run: RunResult): TubeResult {
  const stats = run.stats.tubes.find((t) => t.id === tube);
  if (!stats) {
    return { tube, stats: failedTubeStats(tube, 'invalid-argument', `tube ${tube} does not exist`) };
  }
  if (stats.status !== 'ok') return { tube, stats };
  return { tube, stats, buffers: run.buffers };
}

/**
 * Cut a tube's per-vertex layers (field, segment, geodesic: the whole clean mesh, NaN off the tube) to the window
 * from the first to the last vertex any of them has a value for (TubeResult.debug.vertexStart).
 */
export function windowVertexLayers<T extends Pick<DebugLayers, 'field' | 'segment' | 'geodesic'>>(layers: T): T & { vertexStart: number } {
  const [start, end] = vertexLayerWindow([layers.field, layers.segment, layers.geodesic]);
  const cut = (a: Float32Array) => (a.length === 0 ? a : a.slice(start, end));
  return { ...layers, field: cut(layers.field), segment: cut(layers.segment), geodesic: cut(layers.geodesic), vertexStart: start };
}

function pick<K extends keyof DebugLayers>(layers: DebugLayers, names: readonly K[]): Pick<DebugLayers, K> {
  const out = {} as Pick<DebugLayers, K>;
  for (const name of names) out[name] = layers[name];
  return out;
}

export { macrotask } from './macrotask';
