// Debug layers: the traced isolines, the final rings, the medial axes (polylines as line segments) and root/tip
// markers (Points over the strand positions themselves, indexed by the strand offsets: no copy).
// Each layer is built when it is first shown, not per groom: merging a 1,000-tube groom's isolines, rings and axes
// took 280 ms of main thread after every groom, for layers that are off by default.
import * as THREE from 'three';
import { setBoxSphere } from './bounds';
import type { StrandBuffers, DebugLayers as CoreDebugLayers } from '../core/session';
import type { TubeResult } from '../core/groomService';

type Polylines = { points: Float32Array; offsets: Uint32Array };
type TubeDebug = NonNullable<TubeResult['debug']>;

/** Segment index pairs for polylines; `closed` adds the closing segment of each polyline. */
export function polylineSegments(offsets: Uint32Array, closed: boolean): Uint32Array {
  let count = 0;
  for (let i = 0; i + 1 < offsets.length; i++) {
    const n = offsets[i + 1] - offsets[i];
    if (n >= 2) count += closed && n >= 3 ? n : n - 1;
  }
  const out = new Uint32Array(count * 2);
  let k = 0;
  for (let i = 0; i + 1 < offsets.length; i++) {
    const a = offsets[i], b = offsets[i + 1];
    if (b - a < 2) continue;
    for (let p = a; p + 1 < b; p++) { out[k++] = p; out[k++] = p + 1; }
    if (closed && b - a >= 3) { out[k++] = b - 1; out[k++] = a; }
  }
  return out;
}

/** Concatenate per-tube polylines (points and offsets) in tube order. */
export function mergePolylines(parts: Polylines[]): Polylines {
  let points = 0, lines = 0;
  for (const p of parts) { points += p.points.length; lines += Math.max(0, p.offsets.length - 1); }
  const outPoints = new Float32Array(points);
  const outOffsets = new Uint32Array(lines + 1);
  let pBase = 0, lBase = 0;
  for (const p of parts) {
    outPoints.set(p.points, pBase);
    const base = pBase / 3;
    for (let i = 1; i < p.offsets.length; i++) outOffsets[lBase + i] = base + p.offsets[i] - p.offsets[0];
    lBase += Math.max(0, p.offsets.length - 1);
    pBase += p.points.length;
  }
  return { points: outPoints, offsets: outOffsets };
}

/** Merge per-tube field arrays (each: the tube's clean vertices, NaN elsewhere) into one per-vertex field. */
/**
 * Per-tube fields (each over the whole clean mesh, NaN off its tube) merged through vertexTube: each vertex reads
 * its own tube's field only, so T tubes cost O(V), where mergeFields' general form costs O(T·V) (104 M steps
 * for a 1,000-tube groom of 104 k vertices).
 */
export function mergeTubeFields(tubes: ReadonlyArray<TubeValues>, vertexTube: Uint32Array): Float32Array {
  const byTube = new Map<number, TubeValues>();
  for (const t of tubes) byTube.set(t.tube, t);
  const out = new Float32Array(vertexTube.length).fill(NaN);
  for (let v = 0; v < vertexTube.length; v++) {
    const f = byTube.get(vertexTube[v]);
    if (!f) continue;
    const i = v - (f.start ?? 0);
    if (i >= 0 && i < f.values.length) out[v] = f.values[i];
  }
  return out;
}

/** One tube's per-vertex values; value i is clean vertex start + i (TubeResult.debug.vertexStart). */
export interface TubeValues {
  tube: number;
  values: Float32Array;
  start?: number;
}

/** Fields merged value by value (every non-NaN wins), each placed at its start (default 0). */
export function mergeFields(fields: Float32Array[], vertexCount: number, starts: readonly number[] = []): Float32Array {
  const out = new Float32Array(vertexCount).fill(NaN);
  fields.forEach((f, k) => {
    const start = starts[k] ?? 0;
    const n = Math.min(f.length, vertexCount - start);
    for (let i = 0; i < n; i++) if (!Number.isNaN(f[i])) out[start + i] = f[i];
  });
  return out;
}

export interface DebugVisibility { isolines: boolean; rings: boolean; medialAxes: boolean; rootTipMarkers: boolean }

export class DebugLayerSet {
  readonly group = new THREE.Group();
  private isolines: THREE.LineSegments | null = null;
  private rings: THREE.LineSegments | null = null;
  private medial: THREE.LineSegments | null = null;
  private roots: THREE.Points | null = null;
  private tips: THREE.Points | null = null;
  private visibility: DebugVisibility = { isolines: false, rings: false, medialAxes: false, rootTipMarkers: false };
  /** What the layers are built from; a layer not built yet (null above) is built from these when shown. */
  private tubes: TubeDebug[] = [];
  private strands: StrandBuffers | null = null;
  private built = { isolines: false, rings: false, medial: false, markers: false };
  private readonly materials = {
    isolines: new THREE.LineBasicMaterial({ color: 0x9ad0ff, transparent: true, opacity: 0.7, depthTest: true }),
    rings: new THREE.LineBasicMaterial({ color: 0xffc86b, transparent: true, opacity: 0.85 }),
    medial: new THREE.LineBasicMaterial({ color: 0xff5f7a, depthTest: false, transparent: true }),
    roots: new THREE.PointsMaterial({ color: 0x5dff9a, size: 4, sizeAttenuation: false, depthTest: false, transparent: true }),
    tips: new THREE.PointsMaterial({ color: 0xff6b5d, size: 4, sizeAttenuation: false, depthTest: false, transparent: true }),
  };

  constructor() {
    this.group.name = 'debug-layers';
  }

  /** Layers from the tubes of one groom (tubes without debug are skipped). */
  setTubes(tubes: TubeResult[]): void {
    this.tubes = tubes.map((t) => t.debug).filter((d): d is TubeDebug => !!d);
    for (const key of ['isolines', 'rings', 'medial'] as const) { this.replace(key, null); this.built[key] = false; }
    this.apply();
  }

  /** Root and tip markers over the merged strand buffers. */
  setStrands(buffers: StrandBuffers | null): void {
    for (const key of ['roots', 'tips'] as const) {
      const object = this[key];
      if (object) { this.group.remove(object); object.geometry.dispose(); this[key] = null; }
    }
    this.strands = buffers;
    this.built.markers = false;
    this.apply();
  }

  private buildMarkers(): void {
    this.built.markers = true;
    const buffers = this.strands;
    if (!buffers || buffers.offsets.length < 2) return;
    const strands = buffers.offsets.length - 1;
    const position = new THREE.BufferAttribute(buffers.positions, 3);
    const rootIndex = new Uint32Array(strands);
    const tipIndex = new Uint32Array(strands);
    for (let s = 0; s < strands; s++) {
      rootIndex[s] = buffers.offsets[s];
      tipIndex[s] = Math.max(buffers.offsets[s], buffers.offsets[s + 1] - 1);
    }
    const make = (index: Uint32Array, material: THREE.PointsMaterial): THREE.Points => {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', position);
      g.setIndex(new THREE.BufferAttribute(index, 1));
      setBoxSphere(g, buffers.positions);
      const p = new THREE.Points(g, material);
      p.renderOrder = 10;
      return p;
    };
    this.roots = make(rootIndex, this.materials.roots);
    this.tips = make(tipIndex, this.materials.tips);
    this.group.add(this.roots, this.tips);
  }

  private buildLines(key: 'isolines' | 'rings' | 'medial'): void {
    this.built[key] = true;
    const d = this.tubes;
    if (key === 'isolines') this.replace(key, this.lines(d.map((t) => ({ points: t.isolinePoints, offsets: t.isolineOffsets })), false, this.materials.isolines));
    if (key === 'rings') this.replace(key, this.lines(d.map((t) => ({ points: t.ringPoints, offsets: t.ringOffsets })), true, this.materials.rings));
    if (key === 'medial') this.replace(key, this.lines(d.map((t) => ({ points: t.medialPoints, offsets: t.medialOffsets })), false, this.materials.medial));
  }

  setVisibility(visibility: DebugVisibility): void {
    this.visibility = { ...visibility };
    this.apply();
  }

  clear(): void {
    this.setTubes([]);
    this.setStrands(null);
  }

  private lines(parts: Polylines[], closed: boolean, material: THREE.LineBasicMaterial): THREE.LineSegments | null {
    const merged = mergePolylines(parts);
    if (merged.points.length === 0) return null;
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(merged.points, 3));
    g.setIndex(new THREE.BufferAttribute(polylineSegments(merged.offsets, closed), 1));
    g.computeBoundingSphere();
    const object = new THREE.LineSegments(g, material);
    object.renderOrder = 8;
    return object;
  }

  private replace(key: 'isolines' | 'rings' | 'medial', object: THREE.LineSegments | null): void {
    const old = this[key];
    if (old) { this.group.remove(old); old.geometry.dispose(); }
    this[key] = object;
    if (object) this.group.add(object);
  }

  private apply(): void {
    const v = this.visibility;
    if (v.isolines && !this.built.isolines) this.buildLines('isolines');
    if (v.rings && !this.built.rings) this.buildLines('rings');
    if (v.medialAxes && !this.built.medial) this.buildLines('medial');
    if (v.rootTipMarkers && !this.built.markers) this.buildMarkers();
    if (this.isolines) this.isolines.visible = this.visibility.isolines;
    if (this.rings) this.rings.visible = this.visibility.rings;
    if (this.medial) this.medial.visible = this.visibility.medialAxes;
    if (this.roots) this.roots.visible = this.visibility.rootTipMarkers;
    if (this.tips) this.tips.visible = this.visibility.rootTipMarkers;
  }
}

export type { CoreDebugLayers };
