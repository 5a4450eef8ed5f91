// The whole groom as a link: the snapshot of the app's state (mesh source, params, display, camera, education
// step), written to the URL and the autosave on every change (UrlSync debounces; a new mesh pushes a history
// entry), and the share link. Nothing is written before the first mesh is open, nor while a link is being
// restored (restore() notifies with the old mesh still open: writing then would pair the link's settings with it).
import type { GroomParams } from '../../core/session';
import type { EducationStep } from './linkSchema';
import { LINK_SCHEMA_VERSION, type LinkCamera, type LinkSource, type LinkState } from './linkSchema';
import type { UrlSync } from './urlSync';
import { DEFAULT_SAMPLE } from '../shell/samples';
import type { AppState } from '../state/state';

/** A signal whose value does not matter here. */
interface Changes { add(listener: () => void): unknown }

export interface AppLinkDeps {
  state: AppState;
  document: { readonly source: LinkSource | null; readonly opened: Changes };
  camera: { get(): LinkCamera };
  /** The education mode: its step, and the user's own field/geodesic while it forces its own. */
  education: { readonly step: EducationStep; withUserParams(params: GroomParams): GroomParams; readonly changed: Changes };
  sync: Pick<UrlSync, 'update' | 'shareLink'>;
}

export class AppLink {
  constructor(private readonly deps: AppLinkDeps) {
    const save = (): void => this.autosave();
    // Mid-drag changes are not saved: the commit on release is (a link per pointer move is work for nothing).
    deps.state.paramsChanged.add((change) => { if (!change.live) save(); });
    deps.state.displayChanged.add(save);
    deps.document.opened.add(save);
    deps.education.changed.add(save);
  }

  snapshot(): LinkState {
    const { state, document, camera, education } = this.deps;
    return {
      v: LINK_SCHEMA_VERSION,
      source: document.source ?? { kind: 'sample', id: DEFAULT_SAMPLE },
      // The user's params: while the education mode is on it forces field/geodesic, and a reload must not keep that.
      params: education.withUserParams(structuredClone(state.params)),
      display: { ...state.display },
      camera: camera.get(),
      ...(education.step === 'off' ? {} : { education: { step: education.step } }),
    };
  }

  /** Write the state soon (the camera calls this when a drag ends). */
  autosave(): void {
    if (!this.deps.document.source || this.deps.state.restoring) return;
    this.deps.sync.update(this.snapshot());
  }

  shareLink(): string {
    return this.deps.sync.shareLink(this.snapshot());
  }
}
