// The open mesh: what it is (name, sample id, the LinkSource a share link names) and every way to open one — a
// sample, a dropped or picked file (with its texture), an https URL, a link's state, the default sample. A failed
// open says why and keeps the current mesh, settings and hair. The screen follows `opened` and `textureChanged`.
// A link that names a local file this machine does not have waits for the user to drop it (awaited file): then its
// per-tube settings (flip, per-tube fracture cells) are put back, if it is the same file.
import type { LoadResult, MeshSource } from '../../core/groomService';
import { checkSize, LoadError, meshSourceFromBytes, readDroppedFile } from '../../io/loaders';
import { normalizeColorSource, type StrandTexture } from '../../viewer/strandColors';
import { isTextureName, type TextureImage } from '../../viewer/textureColors';
import type { LinkSource, LinkState } from '../link/linkSchema';
import { checkMeshMatch, hashBlob, type MeshMeta, type MeshStore } from '../link/meshStore';
import { meshNameFromUrl } from '../link/meshUrl';
import { partitionDrop } from '../shell/dropZone';
import { MESH_SCOPE, type Notices } from '../shell/messages';
import { DEFAULT_SAMPLE, type SampleEntry } from '../shell/samples';
import type { AutomationStats } from '../state/buffers';
import type { GroomController } from '../state/controller';
import { Signal } from '../state/signals';
import type { AppState } from '../state/state';

export type Stats = AutomationStats | null;

export interface OpenedMesh {
  name: string;
  /** The sample id, '' for a file or a URL. */
  sample: string;
  source: LinkSource;
  loaded: LoadResult;
}

export interface MeshDocumentDeps {
  state: AppState;
  controller: Pick<GroomController, 'load' | 'requestGroom' | 'ready'>;
  notices: Notices;
  /** The sample list; [] when there is none (whoever fetched it said why). */
  samples: Promise<readonly SampleEntry[]>;
  fetchSample(entry: SampleEntry): Promise<Uint8Array>;
  /** An https mesh URL's bytes; rejects with the message to show (CORS, network, HTTP). */
  fetchUrl(url: string): Promise<Uint8Array>;
  meshStore: Pick<MeshStore, 'saveMesh' | 'loadMesh'>;
  decodeTexture(blob: Blob): Promise<TextureImage>;
  /** SHA-256 of a dropped file; default meshStore.hashBlob (in a worker, in the page). */
  hashFile?(file: Blob): Promise<string>;
}

/** The params that name tubes by id: they belong to one mesh. */
interface TubeSettings {
  flip: number[];
  tubeCells: Array<[number, number]>;
}

/** A link's local file, not on this machine: what to ask for, and its per-tube settings for when it comes. */
interface AwaitedFile extends TubeSettings {
  meta: MeshMeta;
}

interface OpenOptions {
  /** The per-tube params after the load: 'keep' (a link's, for this mesh), these, or 'clear' (the default). */
  tubes?: 'keep' | 'clear' | TubeSettings;
  /** A texture came with the mesh: keep it (else the old mesh's texture goes). */
  keepTexture?: boolean;
}

function errorText(error: unknown): string {
  return error instanceof Error ? error.message : String(error);
}

export class MeshDocument {
  /** A mesh opened (after its load, before its groom). */
  readonly opened = new Signal<OpenedMesh>();
  /** The strands' texture: a decoded image, or null when a mesh without one opened (the old one was its mesh's). */
  readonly textureChanged = new Signal<StrandTexture | null>();

  private current: { name: string; sample: string; source: LinkSource | null } = { name: '', sample: '', source: null };
  private awaited: AwaitedFile | null = null;
  private readonly inflight = new Set<Promise<unknown>>();

  constructor(private readonly deps: MeshDocumentDeps) {}

  get name(): string { return this.current.name; }
  /** The sample id of the open mesh ('' for a file or URL). */
  get sample(): string { return this.current.sample; }
  /** What a share link names; null until the first mesh is open. */
  get source(): LinkSource | null { return this.current.source; }
  /** Resolves with the stats once no open is in flight and the groom it started (or any later one) is done. */
  async ready(): Promise<Stats> {
    while (this.inflight.size > 0) await Promise.allSettled([...this.inflight]);
    return this.deps.controller.ready();
  }

  /** A sample by id; an id not in the list rejects with the ids there are (no banner: a script asked). */
  openSample(id: string): Promise<Stats> {
    return this.track(async () => {
      const samples = await this.deps.samples;
      const entry = samples.find((e) => e.id === id);
      if (!entry) throw new Error(`no sample "${id}" (have: ${samples.map((e) => e.id).join(', ') || 'none'})`);
      return this.openEntry(entry);
    });
  }

  /** The default sample (else the first); null when there are no samples or it failed (after saying why). */
  openDefault(): Promise<Stats> {
    return this.track(async () => {
      const samples = await this.deps.samples;
      const entry = samples.find((e) => e.id === DEFAULT_SAMPLE) ?? samples[0];
      return entry ? this.openEntry(entry).catch(() => null) : null;
    });
  }

  /** A drop or a pick: one mesh and one texture image for it (or a texture for the mesh already open). */
  openFiles(files: readonly File[]): Promise<void> {
    return this.track(async () => {
      const { mesh, texture, ignored } = partitionDrop(files);
      if (ignored.length) {
        const opened = [mesh, texture].flatMap((f) => (f ? [`"${f.name}"`] : [])).join(' and ');
        this.deps.notices.show(`${files.length} files dropped; opening ${opened} (one mesh and one texture at a time).`, 'info');
      }
      // Decode the texture while the mesh loads; a glTF's UVs have v down, OBJ/PLY's v up.
      const textureDone = texture ? this.openTexture(texture.name, texture, mesh?.name ?? this.current.name).catch(() => {}) : Promise.resolve();
      if (mesh) await this.openDroppedMesh(mesh, texture !== null).catch(() => {});
      await textureDone;
    });
  }

  /** As if dropped: a mesh, or a texture image (.png/.jpg/.jpeg/.webp) for the mesh that is open. */
  openFile(name: string, bytes: Uint8Array): Promise<Stats> {
    return this.track(async () => {
      if (!isTextureName(name)) return this.openDroppedMesh(new File([bytes.slice()], name), false);
      await this.openTexture(name, new Blob([bytes.slice()]), this.current.name);
      return this.deps.controller.ready();
    });
  }

  /** A mesh from an https URL (File → Open mesh from URL, or a link's source). */
  openUrl(url: string, keepFlip = false): Promise<Stats> {
    return this.track(async () => {
      let bytes: Uint8Array;
      try {
        bytes = await this.deps.fetchUrl(url);
      } catch (error) {
        this.deps.notices.error(`${errorText(error)} The current groom is unchanged.`);
        throw error;
      }
      const name = meshNameFromUrl(url);
      return this.openMesh(name, () => meshSourceFromBytes(name, bytes), { kind: 'url', url: new URL(url).href }, { tubes: keepFlip ? 'keep' : 'clear' });
    });
  }

  /**
   * A link's (or the autosave's) state: its settings, then its mesh — a sample, a URL, or a local file from the
   * mesh store (else the user is asked to drop it, and the default sample shows meanwhile). Its camera and
   * education step are the caller's (actions.openLink). Never rejects: every failure is a message.
   */
  applyLink(link: LinkState): Promise<Stats> {
    return this.track(async () => {
      const { state, notices } = this.deps;
      const restored = state.restore(structuredClone(link.params), { ...link.display, colorSource: normalizeColorSource(link.display.colorSource) });
      if (!restored.ok) notices.show(`The link's parameters were not applied (${restored.message}); the current ones are kept.`, 'warning');
      const samples = await this.deps.samples;
      const source = link.source;
      if (source.kind === 'url') return this.openUrl(source.url, true).catch(() => this.openDefault());
      if (source.kind === 'file') {
        const stored = await this.deps.meshStore.loadMesh(source.sha256).catch(() => null);
        const meta: MeshMeta = { name: source.name, bytes: source.bytes, sha256: source.sha256 };
        if (stored) {
          const bytes = new Uint8Array(stored.data);
          return this.openMesh(source.name, () => meshSourceFromBytes(source.name, bytes), { kind: 'file', ...meta }, { tubes: 'keep' })
            .catch(() => this.openDefault());
        }
        this.awaited = { meta, flip: link.params.flip, tubeCells: link.params.fracture.tubeCells };
        notices.show(`This link was made with the local file "${source.name}" (${source.bytes.toLocaleString()} bytes): drop that file to see its groom. Showing the sample meanwhile.`, 'warning', 30000);
        return this.openDefault();
      }
      const entry = samples.find((e) => e.id === source.id);
      if (!entry) notices.show(`The link's sample "${source.id}" is not in this version; opening the default sample.`, 'warning');
      return (entry ? this.openEntry(entry, true) : this.openDefault()).catch(() => null);
    });
  }

  /** Run an open, counted as in flight until it settles (ready() waits for it). */
  private track<T>(open: () => Promise<T>): Promise<T> {
    const work = open();
    this.inflight.add(work);
    const done = (): void => { this.inflight.delete(work); };
    work.then(done, done);
    return work;
  }

  private openEntry(entry: SampleEntry, keepFlip = false): Promise<Stats> {
    return this.openMesh(entry.name || entry.id, async () => meshSourceFromBytes(entry.file, await this.deps.fetchSample(entry)),
      { kind: 'sample', id: entry.id }, { tubes: keepFlip ? 'keep' : 'clear' });
  }

  /**
   * A dropped (or picked) mesh file: hashed and kept in the mesh store, so a link naming it (name + sha256)
   * reopens on this machine. When a link asked for a file, a different one is flagged but opened.
   */
  private async openDroppedMesh(file: File, keepTexture: boolean): Promise<Stats> {
    const { notices } = this.deps;
    try {
      checkSize(file.name, file.size);
    } catch (error) {
      const text = error instanceof LoadError ? error.message : `Could not read "${file.name}": ${errorText(error)}`;
      notices.error(`${text} The current groom is unchanged.`);
      throw error;
    }
    // The file's bytes never come to this thread for an OBJ or PLY: it is hashed in a worker, read by the groom
    // workers and stored as a Blob (a 60 MB drop took over a second of main thread in copies and digests).
    let meta: MeshMeta;
    try {
      meta = { name: file.name, bytes: file.size, sha256: await (this.deps.hashFile ?? hashBlob)(file) };
    } catch {
      meta = { name: file.name, bytes: file.size, sha256: '0'.repeat(64) }; // no crypto.subtle (not https)
    }
    const awaited = this.awaited;
    let tubes: OpenOptions['tubes'] = 'clear';
    if (awaited) {
      const match = checkMeshMatch(meta, awaited.meta);
      if (match.ok) tubes = awaited;
      else notices.show(`This is not the mesh the link was made with (${match.message}); its per-tube settings are not applied.`, 'warning', 12000);
    }
    const stats = await this.openMesh(file.name, () => readDroppedFile(file), { kind: 'file', ...meta }, { tubes, keepTexture });
    this.awaited = null;
    const known = /^0+$/.test(meta.sha256) ? undefined : meta.sha256;
    void this.deps.meshStore.saveMesh(file.name, file, known).catch(() => {});
    return stats;
  }

  /** Load a mesh and groom it. Rejects after saying why; the current mesh stays. */
  private async openMesh(name: string, source: () => Promise<MeshSource>, origin: LinkSource, options: OpenOptions = {}): Promise<Stats> {
    const { state, controller, notices } = this.deps;
    let loaded: LoadResult;
    try {
      loaded = await controller.load(await source());
    } catch (error) {
      const text = error instanceof LoadError ? error.message : `Could not open "${name}": ${errorText(error)}`;
      notices.error(`${text}${/[.!?]$/.test(text) ? '' : '.'} The current groom is unchanged.`);
      throw error;
    }
    const sample = origin.kind === 'sample' ? origin.id : '';
    this.current = { name, sample, source: origin };
    notices.dismissScope(MESH_SCOPE); // "3 of 51 tubes could not be groomed", crashes, colour notes: the old mesh's
    state.select(-1);
    const tubes = options.tubes ?? 'clear';
    if (tubes !== 'keep') {
      const { flip, tubeCells } = tubes === 'clear' ? { flip: [], tubeCells: [] } : tubes;
      const p = state.params;
      // Only what differs: an unchanged param must not notify (a regroom request, an autosave).
      if (JSON.stringify([p.flip, p.fracture.tubeCells]) !== JSON.stringify([flip, tubeCells])) {
        state.setParams({ flip, fracture: { ...p.fracture, tubeCells } });
      }
    }
    if (!options.keepTexture) this.textureChanged.dispatch(null);
    this.opened.dispatch({ name, sample, source: origin, loaded });
    return controller.requestGroom();
  }

  /** Decode a texture image and colour the strands by it (Display → colour: texture). Rejects after saying why. */
  private async openTexture(name: string, blob: Blob, meshName: string): Promise<void> {
    let image: TextureImage;
    try {
      image = await this.deps.decodeTexture(blob);
    } catch (error) {
      this.deps.notices.error(`Could not read the texture "${name}": ${errorText(error)}. The strand colours are unchanged.`);
      throw error;
    }
    this.textureChanged.dispatch({ image, flipV: !/\.(glb|gltf)$/i.test(meshName) });
    this.deps.state.setDisplay({ colorSource: 'texture' });
    this.deps.notices.show(`Texture "${name}" (${image.width} × ${image.height}): each strand takes its colour at its root UV (Display → colour).`, 'info');
  }
}
