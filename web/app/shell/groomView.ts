// Work → screen: what the groom loop (GroomController) and the open mesh (MeshDocument) show — the progress bar,
// hair as it streams in and when done, the debug overlays, the validation report, the perf readout, the tube card,
// and the banners about the groom, which belong to the mesh (MESH_SCOPE: another mesh opening dismisses them).
import type { GroomProgress, LoadResult, TubeResult } from '../../core/groomService';
import type { StrandBuffers, TubeReport, TubeStats, ValidationReport } from '../../core/session';
import type { StrandTexture } from '../../viewer/strandColors';
import type { ExpandedInfo } from '../../viewer/hairView';
import type { PreviewTimes } from '../../viewer/displayTypes';
import type { OpenedMesh } from '../document/meshDocument';
import { tubeCellsFor } from '../panel/styleBindings';
import type { AutomationStats } from '../state/buffers';
import type { GroomController } from '../state/controller';
import type { Signal } from '../state/signals';
import type { AppState } from '../state/state';
import { macrotask } from '../../core/macrotask';
import { MESH_SCOPE, type Notices } from './messages';

/** The parts of the screen the groom drives (the real Viewer, ReportPanel, … implement them). */
export interface GroomScreen {
  viewer: {
    setMesh(mesh: LoadResult['mesh']): void;
    /** Resolves true when this hair is up, false when newer hair or a mesh superseded it (void: up at once). */
    setHair(buffers: StrandBuffers): Promise<boolean> | void;
    /**
     * Show a restyle of the hair on screen, or new strands of its layout, from their descriptions (per tube, in
     * tube order), expanded on the GPU; null when it cannot (then the exact strands show when they come). Absent:
     * no GPU display path.
     */
    previewHair?(tubes: readonly Uint32Array[], times: PreviewTimes): Promise<ExpandedInfo | null>;
    /** Whether the hair on screen is such a preview. */
    readonly showingPreview?: boolean;
    /**
     * Whether grooms are running (from a groom's start to the controller's idle, a drag's steps included): a
     * software rasterizer's progressive frames wait meanwhile. Absent: nothing to hold back.
     */
    setGroomRunning?(running: boolean): void;
    setTubeDebug(tubes: TubeResult[], vertexCount: number): void;
    setTexture(texture: StrandTexture | null): void;
    setSelected(tube: number): void;
    applyDisplay(): void;
  };
  report: { show(name: string, report: ValidationReport | null, tubeStats?: TubeStats[]): void; setOpen(open: boolean): void };
  perf: { update(stats: AutomationStats | null): void };
  progress: { start(): void; update(p: GroomProgress): void; stop(): void };
  tubeCard: {
    show(tube: number, stats: TubeStats | undefined, report: TubeReport | undefined, flipped: boolean,
      fracture?: { enabled: boolean; cells: number; override: boolean }): void;
    hide(): void;
  };
  sampleMenu: { setCurrent(id: string): void };
  setTitle(title: string): void;
}

export interface GroomViewDeps {
  state: AppState;
  controller: GroomController;
  document: { readonly name: string; readonly opened: Signal<OpenedMesh>; readonly textureChanged: Signal<StrandTexture | null> };
  notices: Notices;
  screen: GroomScreen;
  /**
   * No progressive hair on a software rasterizer: each partial frame costs most of a second, and it delayed the
   * complete groom from ~1 s to 16 s (measured on the sample).
   */
  softwareRendering: boolean;
}

export function installGroomView({ state, controller, document, notices, screen, softwareRendering }: GroomViewDeps): void {
  const { viewer, report, tubeCard } = screen;
  /** The mesh and failure count last announced, so a regroom with the same failures does not say it again. */
  let announced = '';
  /** Bumped by each groom shown and each mesh opened: a deferred part of an older one is dropped. */
  let shown = 0;
  // The exact hair on screen stays pinned (controller.pin) until newer hair is up, so the groom loop never hands
  // its arrays back for reuse while the viewer draws or picks from them.
  let screenPin: (() => void) | null = null;
  const showExact = (buffers: StrandBuffers): void => {
    const pin = controller.pin(buffers);
    void Promise.resolve(viewer.setHair(buffers)).then((up) => {
      if (up === false) { pin(); return; }
      screenPin?.();
      screenPin = pin;
    });
  };

  const showTubeCard = (): void => {
    const tube = state.selectedTube;
    if (tube < 0) { tubeCard.hide(); return; }
    const stats = controller.last?.result.stats.tubes.find((t) => t.id === tube);
    const tubeReport = controller.loaded?.report.tubes.find((t) => t.id === tube);
    tubeCard.show(tube, stats, tubeReport, state.params.flip.includes(tube),
      { enabled: state.params.fracture.enabled, ...tubeCellsFor(state.params.fracture, tube) });
  };

  document.opened.add(({ name, sample, loaded }) => {
    announced = '';
    const mine = ++shown;
    screen.sampleMenu.setCurrent(sample);
    viewer.setMesh(loaded.mesh);
    screenPin?.();  // the old mesh's hair is off screen
    screenPin = null;
    screen.setTitle(`${name} — hairtubes`);
    // The report (a row per tube) in a task of its own, after the mesh.
    void macrotask().then(() => { if (mine === shown) report.show(name, loaded.report); });
  });
  document.textureChanged.add((texture) => viewer.setTexture(texture));
  state.displayChanged.add(() => viewer.applyDisplay());
  state.selectionChanged.add((tube) => { viewer.setSelected(tube); showTubeCard(); });

  controller.groomStarted.add(() => {
    screen.progress.start();
    viewer.setGroomRunning?.(true);
  });
  controller.progress.add((p) => screen.progress.update(p));
  controller.idle.add(() => {
    screen.progress.stop();
    viewer.setGroomRunning?.(false);
  });
  // Not even listened to on a software rasterizer, so the controller does not build it.
  if (!softwareRendering) controller.partial.add((buffers) => viewer.setHair(buffers));
  controller.groomCancelled.add(() => notices.show('Groom cancelled; showing the last finished hair.', 'info', { scope: MESH_SCOPE }));
  controller.error.add(({ message }) => notices.error(message, { scope: MESH_SCOPE }));
  // Restyles drawn from their descriptions first, where the viewer can expand them on the GPU.
  let previewShown = false;
  if (viewer.previewHair) {
    controller.previewReady.add(({ preview, times }) => {
      void viewer.previewHair?.(preview.tubes, times).then((info) => {
        const running = controller.running;
        if (running?.jobId !== preview.jobId) return;
        if (info) previewShown = true;
        controller.previewSettled(preview.jobId, info && {
          ms: performance.now() - running.started, describedMs: preview.ms, transferBytes: preview.transferBytes,
          strands: info.strands, points: info.points, uploadBytes: info.bytes, gpuMs: info.ms, on: info.on,
          firstStrands: info.firstStrands,
        });
      });
    });
    // A preview whose groom never finished (cancelled, failed): the last exact hair goes back on screen; not a
    // drag's, which stays until its release grooms exactly.
    controller.idle.add(() => {
      if (controller.livePreviewHeld) return;
      if (previewShown && viewer.showingPreview && controller.last) showExact(controller.last.buffers);
      previewShown = false;
    });
  }
  controller.groomDone.add((done) => {
    previewShown = false;
    const mine = ++shown;
    showExact(done.buffers);
    // The overlays and the report in later tasks: on a 1,000-tube groom each is a few hundred ms of main thread,
    // and the hair first. A newer groom or mesh drops what is left of this one.
    void (async () => {
      await macrotask();
      if (mine !== shown) return;
      if (done.tubes.some((t) => t.debug) && controller.loaded) {
        viewer.setTubeDebug(done.tubes, controller.loaded.mesh.meshPositions.length / 3);
      }
      await macrotask();
      if (mine !== shown) return;
      report.show(document.name, controller.loaded?.report ?? null, done.result.stats.tubes);
      screen.perf.update(done.stats);
      showTubeCard();
    })();
    const failed = done.stats.errors.length;
    const key = `${document.name}#${failed}`;
    if (failed > 0 && announced !== key) {
      announced = key;
      report.setOpen(true);
      notices.show(`${failed} of ${done.stats.tubes} tube(s) could not be groomed and were skipped: see the validation report.`, 'warning', { scope: MESH_SCOPE });
    }
  });

}
