// What the education mode draws from: the cleaned mesh, every tube's latest debug layers, and the last groom's
// strand buffers. The pool sends a tube's debug layers only when they changed (a restyle sends strands only), so
// they are kept per tube here across grooms, exactly as the pool assumes the app holds them; a tube that failed
// drops its entry (its old layers belong to a field it no longer has). Merged per-vertex arrays are cached per
// version of the data.
import type { LoadResult, TubeResult } from '../../core/groomService';
import type { StrandBuffers } from '../../core/session';
import type { EducationSource, MeshData, TubeDebug, TubeLayers } from '../../viewer/displayTypes';
import { mergeFields } from '../../viewer/debugLayers';
import { normalizePerTube } from './fieldDistancePlot';

export type { MeshData, TubeDebug, TubeLayers };

export class EducationData implements EducationSource {
  mesh: MeshData | null = null;
  buffers: StrandBuffers | null = null;
  /** Bumped whenever anything here changes (the layers and plots rebuild on a new version). */
  version = 0;
  private readonly debug = new Map<number, TubeDebug>();
  private merged: { version: number; field: Float32Array | null; geodesic: Float32Array | null; segment: Float32Array | null } | null = null;
  private lists: { mesh: MeshData; byTube: Map<number, Uint32Array> } | null = null;

  /** A new mesh: every tube's layers and the hair belong to the old one. */
  setMesh(mesh: MeshData | null): void {
    this.mesh = mesh;
    this.debug.clear();
    this.buffers = null;
    this.version++;
  }

  /** A tube streamed in (GroomController.tubeArrived). */
  tubeArrived(result: TubeResult): void {
    if (result.stats.status !== 'ok') this.debug.delete(result.tube);
    else if (result.debug) this.debug.set(result.tube, result.debug);
    else return;
    this.version++;
  }

  /** A groom completed: its tubes (failed ones drop their layers) and the buffers on screen. */
  groomDone(tubes: readonly TubeResult[], buffers: StrandBuffers | null): void {
    for (const t of tubes) this.tubeArrived(t);
    this.buffers = buffers;
    this.version++;
  }

  /** The tubes with debug layers, in tube order; only `selected` when it is ≥ 0. */
  tubes(selected = -1): TubeLayers[] {
    const out: TubeLayers[] = [];
    for (const [tube, debug] of this.debug) if (selected < 0 || tube === selected) out.push({ tube, debug });
    return out.sort((a, b) => a.tube - b.tube);
  }

  has(tube: number): boolean {
    return this.debug.has(tube);
  }

  /** The tube a one-tube plot shows: the selected one when it has layers, else the first groomed tube (or -1). */
  plotTube(selected: number, accept: (tube: number) => boolean = () => true): number {
    if (selected >= 0) return this.debug.has(selected) && accept(selected) ? selected : -1;
    for (const { tube } of this.tubes()) if (accept(tube)) return tube;
    return -1;
  }

  /** The field per clean vertex (NaN where none), or null without a mesh. */
  field(): Float32Array | null {
    return this.mergedArrays().field;
  }

  /** The geodesic distance per clean vertex normalized to [0, 1] per tube, or null when no tube has one. */
  geodesic(): Float32Array | null {
    return this.mergedArrays().geodesic;
  }

  /** Each clean vertex's segment of a branching tube (NaN elsewhere), or null without a mesh. */
  segment(): Float32Array | null {
    return this.mergedArrays().segment;
  }

  /**
   * Each tube's array holds every clean vertex (NaN outside the tube): copy only the tube's own vertices, so a
   * groom of T tubes costs O(V), not O(T·V) (mergeFields' general form).
   */
  private merge(parts: Array<{ tube: number; values: Float32Array; start?: number }>, count: number): Float32Array {
    const byTube = this.vertexLists();
    if (!byTube) return mergeFields(parts.map((p) => p.values), count, parts.map((p) => p.start ?? 0));
    const out = new Float32Array(count).fill(NaN);
    for (const { tube, values, start = 0 } of parts) {
      for (const v of byTube.get(tube) ?? []) {
        const i = v - start;
        if (i >= 0 && i < values.length && !Number.isNaN(values[i])) out[v] = values[i];
      }
    }
    return out;
  }

  /** Clean vertex ids per tube, from the mesh's vertexTube (once per mesh). */
  private vertexLists(): Map<number, Uint32Array> | null {
    if (!this.mesh) return null;
    if (this.lists?.mesh === this.mesh) return this.lists.byTube;
    const vt = this.mesh.vertexTube;
    const counts = new Map<number, number>();
    for (let v = 0; v < vt.length; v++) counts.set(vt[v], (counts.get(vt[v]) ?? 0) + 1);
    const byTube = new Map<number, Uint32Array>();
    const fill = new Map<number, number>();
    for (const [t, n] of counts) { byTube.set(t, new Uint32Array(n)); fill.set(t, 0); }
    for (let v = 0; v < vt.length; v++) {
      const t = vt[v], k = fill.get(t)!;
      byTube.get(t)![k] = v;
      fill.set(t, k + 1);
    }
    this.lists = { mesh: this.mesh, byTube };
    return byTube;
  }

  private mergedArrays(): { field: Float32Array | null; geodesic: Float32Array | null; segment: Float32Array | null } {
    if (this.merged?.version === this.version) return this.merged;
    let field: Float32Array | null = null, geodesic: Float32Array | null = null, segment: Float32Array | null = null;
    if (this.mesh) {
      const count = this.mesh.vertexTube.length;
      const tubes = this.tubes();
      field = this.merge(tubes.map((t) => ({ tube: t.tube, values: t.debug.field, start: t.debug.vertexStart })), count);
      segment = this.merge(tubes.map((t) => ({ tube: t.tube, values: t.debug.segment, start: t.debug.vertexStart })), count);
      const withGeodesic = tubes.filter((t) => t.debug.geodesic.length > 0);
      if (withGeodesic.length) {
        geodesic = normalizePerTube(this.merge(withGeodesic.map((t) => ({ tube: t.tube, values: t.debug.geodesic, start: t.debug.vertexStart })), count), this.mesh.vertexTube);
      }
    }
    this.merged = { version: this.version, field, geodesic, segment };
    return this.merged;
  }
}
