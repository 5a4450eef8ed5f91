// The groom loop between the state and the GroomService: load a mesh, (re)groom when params change — coalesced
// to one request per animation frame while a slider is dragged, latest wins in the pool — and publish results.
// Errors never lose work: a failed load keeps the current mesh, settings and hair; a cancelled or superseded job
// leaves the last hair on screen; a worker crash keeps that tube's previous hair and names it. Only the user's
// Cancel is reported as a cancel: a job a new mesh superseded just ends.
// The pool resends a tube's debug layers only when they changed, so the last ones are kept per tube here until the
// mesh changes (clearing them per groom lost every tube not resent: the overlays showed only a flipped tube).
import type { GroomPreview, GroomProgress, GroomResult, GroomService, LoadResult, MeshSource, TubeResult } from '../../core/groomService';
import { strandBudgetRefusal } from '../../core/budget';
import { CORE_SCHEMA } from '../../core/coreSchema';
import { previewableChange, type GroomParams } from '../../core/params';
import type { StrandBuffers } from '../../core/session';
import { concatBuffers } from '../../core/strandBuffers';
import { automationStats, StreamedHair, type AutomationStats, type DisplayPreview } from './buffers';
import { Signal } from './signals';
import type { AppState } from './state';
import type { PreviewTimes } from '../../viewer/displayTypes';

export interface GroomDone {
  result: GroomResult;
  /** result.tubes with each groomed tube's latest debug layers (this groom's, or the last ones sent). */
  tubes: TubeResult[];
  /** What to display: the result's buffers, or with crashed tubes' previous hair spliced back in. */
  buffers: StrandBuffers;
  stats: AutomationStats;
  wallMs: number;
  /** The params this groom ran with. */
  params: GroomParams;
}

export class GroomController {
  loaded: LoadResult | null = null;
  /** The last groom that completed (not cancelled) for the loaded mesh. */
  last: GroomDone | null = null;
  /** The running job; `live`: a control is being dragged and this job's exact half waits for its release. */
  running: { jobId: number; started: number; live: boolean } | null = null;

  readonly loadedSignal = new Signal<LoadResult>();
  readonly groomStarted = new Signal<number>();
  readonly progress = new Signal<GroomProgress>();
  /** A tube streamed in (partial display while the groom runs). */
  readonly partial = new Signal<StrandBuffers>();
  readonly tubeArrived = new Signal<TubeResult>();
  readonly groomDone = new Signal<GroomDone>();
  readonly groomCancelled = new Signal<void>();
  readonly error = new Signal<{ message: string; error: unknown }>();
  /** Fired whenever the controller becomes idle (no scheduled or running groom). */
  readonly idle = new Signal<AutomationStats | null>();
  /**
   * A restyle's descriptions, ahead of its exact strands (docs/method.md §12d): listened to by a screen that can
   * draw them, which then says what it showed (previewSettled). No listener, no preview asked.
   * times: which shown strands' t the screen sums again from the descriptions (PreviewTimes).
   */
  readonly previewReady = new Signal<{ preview: GroomPreview; times: PreviewTimes }>();

  private scheduled = false;
  private waiters: Array<(stats: AutomationStats | null) => void> = [];
  private readonly streamed = new StreamedHair();
  /** When the next partial display may be sent: each waits 4× as long as the last one took (at least 200 ms). */
  private nextPartial = 0;
  /** Whether the hair on screen belongs to the loaded mesh (else stream tubes in as they come). */
  private hairOnScreen = false;
  /** The job the user cancelled (cancel()); any other cancelled job was superseded. */
  private userCancelled: number | null = null;
  private readonly debug = new Map<number, NonNullable<TubeResult['debug']>>();
  /** The running job's preview as the screen showed it (previewShown), for its stats. */
  private shownPreview: { jobId: number; preview: DisplayPreview } | null = null;
  /**
   * The running job whose preview the screen has not shown yet, and whether a newer groom waits for it. A slider
   * drag asks a groom every frame; superseding each before its preview is up would show nothing until the drag
   * stops, so the next one starts when the preview is on screen (or the job ends): the hair follows the drag at
   * the previews' pace, and only the exact half of each step is dropped.
   */
  private previewPending: number | null = null;
  private startAfterPreview = false;
  /** Whether restyles are previewed at all (window.hairtubes.debug.expandOn('off') turns them off: the exact hair only). */
  previewsOn = true;
  /** Whether every change asked since the last start was live (a control being dragged); null: none asked. */
  private pendingLive: boolean | null = null;
  /**
   * The screen holds a live groom's preview whose exact half was dropped: a drag shows previews only, and its
   * release (a change that is not live) grooms exactly. The screen keeps the preview meanwhile, not `last`.
   */
  livePreviewHeld = false;
  /** A drag step's job the workers finished (previewOnly) before the screen settled its preview: ends there. */
  private liveFinished: number | null = null;
  /** The last 100 previews shown (window.hairtubes.debug.previews: what a drag showed, and when). */
  readonly previewLog: Array<DisplayPreview & { jobId: number; at: number }> = [];

  /** Merged buffers something still reads (the hair on screen, an export in chunks), with their pin counts. */
  private readonly pinned = new Map<StrandBuffers, number>();
  /** Merged buffers of grooms no longer `last` that were pinned then: handed back when their last pin goes. */
  private readonly retired = new Set<StrandBuffers>();

  /**
   * Keep these buffers from being handed back for reuse (recycle) until the returned release is called: for what
   * reads a groom's hair across tasks while newer grooms may finish (the viewer until newer hair is up, an export).
   */
  pin(buffers: StrandBuffers): () => void {
    this.pinned.set(buffers, (this.pinned.get(buffers) ?? 0) + 1);
    let released = false;
    return () => {
      if (released) return;
      released = true;
      const n = (this.pinned.get(buffers) ?? 1) - 1;
      if (n > 0) {
        this.pinned.set(buffers, n);
        return;
      }
      this.pinned.delete(buffers);
      if (this.retired.delete(buffers) && buffers !== this.last?.buffers) this.service.recycle?.([], buffers);
    };
  }

  /** A groom's merged buffers are no longer `last`: handed back now, or when nothing pins them any more. */
  private retire(buffers: StrandBuffers): void {
    if (this.pinned.has(buffers)) this.retired.add(buffers);
    else this.service.recycle?.([], buffers);
  }

  constructor(private service: GroomService, private state: AppState) {
    // A params change whose strands would not fit is refused before it regrooms: the hair on screen stays.
    state.budgetCheck = (params) => {
      const last = this.last;
      return last ? strandBudgetRefusal(params, last.params, last.result.stats.tubes) : null;
    };
  }

  /** Load a mesh; on failure the previous mesh, params and hair are untouched and the error is rethrown. */
  async load(source: MeshSource): Promise<LoadResult> {
    this.service.cancel();
    const result = await this.service.load(source);
    this.loaded = result;
    this.last = null;
    this.hairOnScreen = false;
    this.debug.clear();
    this.loadedSignal.dispatch(result);
    return result;
  }

  /**
   * Ask for a groom with the current params; returns when that groom (or a later one) has finished. `live`: the
   * change comes from a control being dragged (AppState's ParamsChange.live); a preview of it is then all the
   * drag shows, and the exact hair comes with the release.
   */
  requestGroom(options: { live?: boolean } = {}): Promise<AutomationStats | null> {
    const live = options.live === true;
    this.pendingLive = this.pendingLive === null ? live : this.pendingLive && live;
    if (!this.loaded) return this.ready();
    if (!this.scheduled) {
      this.scheduled = true;
      let fired = false;
      const fire = (): void => {
        if (fired) return;
        fired = true;
        this.scheduled = false;
        if (this.running && this.previewPending === this.running.jobId) {
          this.startAfterPreview = true;  // started when the running job's preview is up (previewSettled)
          return;
        }
        this.start();
      };
      // One request per frame while dragging; the timeout covers hidden tabs, where rAF stops.
      if (typeof requestAnimationFrame === 'function') requestAnimationFrame(fire);
      setTimeout(fire, 100);
    }
    return this.ready();
  }

  /** Resolves with the stats once nothing is scheduled or running. */
  ready(): Promise<AutomationStats | null> {
    if (!this.scheduled && !this.running) return Promise.resolve(this.last?.stats ?? null);
    return new Promise((resolve) => this.waiters.push(resolve));
  }

  /** The user's Cancel: the running job stops, the last hair stays, groomCancelled says so. */
  cancel(): void {
    if (this.running) this.userCancelled = this.running.jobId;
    this.service.cancel();
  }

  private start(): void {
    this.startAfterPreview = false;
    this.previewPending = null;
    const live = this.pendingLive === true;
    this.pendingLive = null;
    if (!live) this.livePreviewHeld = false;
    const started = performance.now();
    let job: { jobId: number; done: Promise<GroomResult> };
    let groomedWith: GroomParams;
    this.streamed.clear();
    this.nextPartial = 0;
    try {
      const params = structuredClone(this.state.params);
      groomedWith = params;
      // A restyle of the hair on screen can be shown from descriptions while its exact strands are made.
      const shownWith = this.hairOnScreen ? this.last?.params : undefined;
      // New strands of the same layout too (a density drag).
      const change = shownWith !== undefined ? previewableChange(CORE_SCHEMA, shownWith, params) : null;
      const preview = this.previewsOn && this.previewReady.listened && change !== null;
      const times: PreviewTimes = change === 'strands' ? 'all'
        : shownWith !== undefined && shownWith.strays.percent > 0 && shownWith.strays.length !== 0 ? 'strays' : 'kept';
      job = this.service.groom(params, {
        onTube: (tube, jobId) => this.onTube(tube, jobId),
        onProgress: (p) => { if (this.running?.jobId === p.jobId) this.progress.dispatch(p); },
        onPreview: (p) => { if (this.running?.jobId === p.jobId) this.previewReady.dispatch({ preview: p, times }); },
      }, { preview, previewOnly: live && preview });
      if (preview) this.previewPending = job.jobId;
    } catch (error) {
      this.fail(error);
      return;
    }
    this.running = { jobId: job.jobId, started, live: live && this.previewPending === job.jobId };
    this.groomStarted.dispatch(job.jobId);
    job.done.then(
      (result) => this.finish(result, started, groomedWith),
      (error: unknown) => { if (this.running?.jobId === job.jobId) this.fail(error); },
    );
  }

  /**
   * The screen is done with the running job's preview: shown (its figures go into that groom's stats, display)
   * or not (null). A groom asked meanwhile starts now.
   */
  previewSettled(jobId: number, preview: DisplayPreview | null): void {
    if (this.running?.jobId !== jobId) return;
    if (preview) {
      this.shownPreview = { jobId, preview };
      this.previewLog.push({ jobId, at: performance.now(), ...preview });
      if (this.previewLog.length > 100) this.previewLog.shift();
    }
    if (this.previewPending === jobId) this.previewPending = null;
    const live = this.running.live;
    // A drag's step shows its preview and nothing else (its job asked no exact strands: they would only be
    // superseded, and their merge and checksum take the main thread from the drag); the release grooms exactly.
    // A step whose preview could not be shown grooms exactly now.
    const finished = this.liveFinished === jobId;  // its job ended already (previewOnly)
    if (finished) this.liveFinished = null;
    if (live && preview) this.livePreviewHeld = true;
    if (live && !preview) this.pendingLive = false;  // the groom started next is exact
    if (this.startAfterPreview) {
      this.start();
    } else if (live && !preview) {
      if (finished) this.running = null;
      void this.requestGroom();
    } else if (finished) {
      this.running = null;
      this.settle();
    }
  }

  private onTube(tube: TubeResult, jobId: number): void {
    if (this.running?.jobId !== jobId) return;
    if (tube.debug) this.debug.set(tube.tube, tube.debug);
    else if (tube.stats.status !== 'ok') this.debug.delete(tube.tube);
    this.tubeArrived.dispatch(tube);
    // Nothing of this mesh on screen yet: show tubes as they arrive (throttled; the final result replaces it).
    if (this.hairOnScreen || !this.partial.listened) return;
    if (tube.buffers) this.streamed.append(tube.buffers);
    const start = performance.now();
    if (start < this.nextPartial) return;
    this.partial.dispatch(this.streamed.view());
    const end = performance.now();
    // Throttled by its own cost, so partial frames take at most a fifth of the main thread; one that took over
    // 100 ms (a big groom on a slow machine) is the last of this groom: the progress bar carries on alone.
    this.nextPartial = end - start > 100 ? Infinity : end + Math.max(200, 4 * (end - start));
  }

  private finish(result: GroomResult, started: number, params: GroomParams): void {
    if (this.running?.jobId !== result.jobId) return; // superseded: a newer job owns the screen
    if (result.cancelled && this.running.live && this.previewPending === result.jobId) {
      // A drag's step, described: it ends when the screen has settled its preview (the next step waits for it).
      this.liveFinished = result.jobId;
      return;
    }
    this.running = null;
    this.previewPending = null;
    if (this.startAfterPreview) {
      // A newer groom waited on this one's preview, which never came: it starts now, and this result still shows.
      this.startAfterPreview = false;
      this.scheduled = true;
      queueMicrotask(() => { this.scheduled = false; this.start(); });
    }
    if (result.cancelled) {
      if (this.userCancelled === result.jobId) this.groomCancelled.dispatch();
      this.settle();
      return;
    }
    const wallMs = performance.now() - started;
    let buffers = result.buffers;
    if (result.crashes.length > 0 && this.last) {
      buffers = this.spliceCrashed(result, this.last.result);
    }
    const tubes = result.tubes.map((t) => (t.debug || t.stats.status !== 'ok' || !this.debug.has(t.tube) ? t : { ...t, debug: this.debug.get(t.tube) }));
    const preview = this.shownPreview?.jobId === result.jobId ? this.shownPreview.preview : null;
    this.shownPreview = null;
    const done: GroomDone = { result, tubes, buffers, stats: automationStats(result, wallMs, preview), wallMs, params };
    const previous = this.last;
    this.last = done;
    this.hairOnScreen = true;
    this.groomDone.dispatch(done);
    // Everything shows this groom now, and a crash splice reads `last` only: the groom before goes back to the
    // service, its tube arrays to the workers and its merged buffers to the next merge, unless an export still
    // reads them (pin).
    if (previous && previous.result !== result) {
      this.service.recycle?.(previous.result.tubes);
      this.retire(previous.buffers);
    }
    if (result.crashes.length > 0) {
      const names = result.crashes.map((c) => `tube ${c.tube}: ${c.message}`).join('; ');
      this.error.dispatch({
        message: `A worker crashed (${names}). ${this.last ? 'That tube keeps its previous hair; ' : ''}the worker was restarted.`,
        error: result.crashes,
      });
    }
    this.settle();
  }

  /** New hair for good tubes, the previous result's hair for tubes that crashed this time. */
  private spliceCrashed(result: GroomResult, previous: GroomResult): StrandBuffers {
    const crashed = new Set(result.crashes.map((c) => c.tube));
    const old = new Map(previous.tubes.map((t) => [t.tube, t]));
    const parts: StrandBuffers[] = [];
    const ids = new Set([...result.tubes.map((t) => t.tube), ...crashed]);
    for (const id of [...ids].sort((a, b) => a - b)) {
      const now = result.tubes.find((t) => t.tube === id);
      const buffers = crashed.has(id) ? old.get(id)?.buffers : now?.buffers;
      if (buffers) parts.push(buffers);
    }
    return concatBuffers(parts);
  }

  private fail(error: unknown): void {
    this.running = null;
    this.previewPending = null;
    if (this.startAfterPreview) {
      this.startAfterPreview = false;
      this.scheduled = true;
      queueMicrotask(() => { this.scheduled = false; this.start(); });
    }
    this.error.dispatch({ message: `Groom failed: ${error instanceof Error ? error.message : String(error)}`, error });
    this.settle();
  }

  private settle(): void {
    if (this.scheduled || this.running) return;
    const stats = this.last?.stats ?? null;
    const waiters = this.waiters;
    this.waiters = [];
    for (const resolve of waiters) resolve(stats);
    this.idle.dispatch(stats);
  }
}
