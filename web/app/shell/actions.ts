// What a user (through the panel, the sample menu, a drop, a key) or a script (window.hairtubes, automation.ts) can
// do to the app: one object, so both take the same paths. Every params change goes through setParams here, then
// AppState.setParams; every mesh open through the MeshDocument. Promises resolve with the stats of the groom the
// action started (null without a mesh) and reject, after a message, when the action failed.
import type { GroomParamsPatch } from '../../core/session';
import { collectChunksAsync } from '../../io/chunks';
import { EXPORT_KIND_NAMES, EXPORT_KINDS, exportFileName, exportParts, isExportKind } from '../../io/exports';
import type { MeshDocument, Stats } from '../document/meshDocument';
import type { AppLink } from '../link/appLink';
import type { EducationStep, LinkCamera, LinkState } from '../link/linkSchema';
import { restoreState } from '../link/urlSync';
import type { GroomController } from '../state/controller';
import { type AppState, defaultDisplay, defaultParams, type DisplaySettings } from '../state/state';
import type { Notices } from './messages';

/** The browser's part: pickers, prompts, the clipboard, downloads (tests pass their own). */
export interface ActionsUi {
  pickFile(): void;
  promptUrl(): string | null;
  copyText(text: string): Promise<void>;
  download(name: string, parts: BlobPart[], mime: string): void;
  /** A transient note while an export is built ('' clears it). */
  exportNote(text: string): void;
}

export interface ActionsDeps {
  state: AppState;
  document: MeshDocument;
  controller: Pick<GroomController, 'cancel' | 'last' | 'pin'>;
  link: Pick<AppLink, 'shareLink' | 'autosave'>;
  notices: Notices;
  education: { setStep(step: EducationStep): Promise<void> };
  camera: { set(camera: LinkCamera): void };
  ui: ActionsUi;
  /** Stamped into the style export. */
  appVersion: string;
}

export type AppActions = ReturnType<typeof createActions>;

export function createActions({ state, document, controller, link, notices, education, camera, ui, appVersion }: ActionsDeps) {
  const actions = {
    /**
     * Resolves with the stats once nothing is opening, scheduled or grooming: asked at startup, before the first
     * mesh is even fetched, it waits for that mesh's groom (the controller alone would answer null).
     */
    ready: (): Promise<Stats> => document.ready(),

    /**
     * Patch params (nested objects merge key by key, checked against the core's schema) and regroom; `live` while a
     * control is being dragged. A refused patch changes nothing: it is said, and the promise rejects with why.
     */
    setParams(patch: GroomParamsPatch, live = false): Promise<Stats> {
      const update = state.setParams(patch, live);
      if (!update.ok) {
        notices.show(`Not applied: ${update.message}.`, 'warning');
        return Promise.reject(new Error(update.message));
      }
      return actions.ready();
    },

    /** Display settings: the viewer only, never a regroom. */
    setDisplay(patch: Partial<DisplaySettings>): void {
      state.setDisplay(patch);
    },

    /** The app's defaults, keeping the flipped tubes (they are the user's fixes to this mesh). */
    resetParams(): void {
      void actions.setParams({ ...defaultParams(), flip: state.params.flip }).catch(() => {});
      actions.setDisplay(defaultDisplay());
    },

    select(tube: number): void {
      state.select(tube);
    },

    toggleFlip(tube: number): void {
      void actions.setParams({ flip: toggled(state.params.flip, tube) }).catch(() => {});
    },

    cancel(): void {
      controller.cancel();
    },

    loadSample: (id: string): Promise<Stats> => document.openSample(id),
    openFiles: (files: readonly File[]): Promise<void> => document.openFiles(files),
    /** As if dropped: a mesh, or a texture image for the mesh that is open. */
    openFile: (name: string, bytes: Uint8Array): Promise<Stats> => document.openFile(name, bytes),
    openUrl: (url: string): Promise<Stats> => document.openUrl(url),
    pickFile: (): void => ui.pickFile(),
    promptUrl(): void {
      const url = ui.promptUrl();
      if (url) void actions.openUrl(url).catch(() => {});
    },

    /** A link's state in place: its settings and mesh, then its camera and education step. */
    async openLink(link: LinkState): Promise<Stats> {
      const stats = await document.applyLink(link);
      if (link.camera) actions.setCamera(link.camera);
      await education.setStep(link.education?.step ?? 'off').catch(() => {});
      return stats;
    },

    /** A link's fragment ('#s=2.…' or a v1 '#g=…'); rejects when it holds no readable state. */
    openLinkFragment(hash: string): Promise<Stats> {
      const result = restoreState(hash, null);
      if (result.from === 'none') return Promise.reject(new Error(result.linkError ?? 'no hairtubes state in that fragment'));
      return actions.openLink(result.state);
    },

    link: (): string => link.shareLink(),

    async copyLink(): Promise<void> {
      const url = link.shareLink();
      const source = document.source;
      const note = source?.kind === 'file'
        ? `Link copied. It names the local file "${source.name}": whoever opens it is asked to drop that same file.`
        : 'Link copied: it reproduces this groom exactly (same mesh, settings, camera).';
      await ui.copyText(url).then(
        () => { notices.show(note, 'info'); },
        () => { notices.show(url, 'info', 15000); },
      );
    },

    setCamera(view: LinkCamera): void {
      camera.set(view);
      link.autosave();
    },

    /**
     * Build an export of the current settings' exact hair (after the groom in progress) and download it (text
     * formats in chunks that yield to the page: no freeze). Resolves with the file name; rejects, after saying
     * why, when there is nothing to export.
     */
    async exportFile(kind: string): Promise<string> {
      if (!isExportKind(kind)) throw new Error(`no export "${kind}" (have: ${EXPORT_KIND_NAMES.join(', ')})`);
      // The groom of the current settings first: what is exported is their exact hair, never a preview on screen.
      await actions.ready();
      const last = controller.last;
      if (kind !== 'style' && (!last || last.buffers.offsets.length < 2)) {
        notices.show('No finished hair to export yet.', 'warning');
        throw new Error('no finished hair to export');
      }
      if (kind === 'subtubes' && !last?.tubes.some((t) => (t.debug?.subTubeInfo.length ?? 0) > 0)) {
        notices.show('No sub-tubes to export: turn Fracture on first.', 'warning');
        throw new Error('no sub-tubes');
      }
      const started = performance.now();
      const onProgress = (fraction: number): void => {
        if (performance.now() - started > 300) ui.exportNote(`exporting ${Math.round(fraction * 100)} %`);
      };
      // Its chunks yield to the page, and a groom finishing meanwhile must not hand these buffers back for reuse.
      const release = last ? controller.pin(last.buffers) : () => {};
      let blobParts: BlobPart[];
      try {
        const parts = exportParts(kind, { buffers: last?.buffers, tubes: last?.tubes, params: state.params, app: appVersion, frame: last?.stats.frame }, { onProgress });
        blobParts = 'bytes' in parts ? [parts.bytes as Uint8Array<ArrayBuffer>] : await collectChunksAsync(parts.text);
      } finally {
        release();
      }
      ui.exportNote('');
      const name = exportFileName(document.name, kind);
      ui.download(name, blobParts, EXPORT_KINDS[kind].mime);
      return name;
    },
  };
  return actions;
}

function toggled(ids: readonly number[], id: number): number[] {
  const set = new Set(ids);
  if (set.has(id)) set.delete(id); else set.add(id);
  return [...set].sort((a, b) => a - b);
}
