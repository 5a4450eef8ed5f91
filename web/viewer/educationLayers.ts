// What each education step shows in the 3D view (one Group the viewer adds; the viewer hides its own hair, mesh
// and overlays while a step is on, see Viewer.setEducationView). Built from the per-tube debug layers and the strand
// buffers (app/educationData.ts); the line overlays show the selected tube, or every tube when none is selected.
//   (a)    the mesh coloured by the field (meshLayer's colour map) in iso-bands; no hair
//   (b)    the traced isolines, as traced, on a translucent mesh
//   (c)    isolines kept (green) or dropped at an open end (red) by isolineFlags; interpolated rings (amber)
//   (d)    the final rings, each ring's point 0 (dots) joined across rings, and a winding arrow point 0 → point 1
//   (e)    the outer strands only (flags bit 0), copied out of the buffers (≤ points per ring per tube)
//   (f)    the viewer's own hair
//   fig3   the mesh coloured by the field or the per-tube normalized geodesic distance (A/B)
//   fig5   the viewer's hair, with the plotted tube's root ring marked
//   seg    the mesh coloured by segment (branching tubes, docs/method.md §3b; junctions and hubs grey), with each
//          segment's medial axis
import * as THREE from 'three';
import type { EducationSource as EducationData, EducationStep, MeshData, TubeLayers } from './displayTypes';
import type { StrandBuffers } from '../core/session';
import { polylineSegments } from './debugLayers';
import { fieldColor } from './meshLayer';
import { PALETTE_SRGB, paletteIndex } from './palette';

export type Fig3Source = 'field' | 'geodesic';
export interface EducationView {
  step: EducationStep;
  /** The selected tube, or -1 for every tube. */
  selected: number;
  fig3Source: Fig3Source;
  /** The tube the panel's plot shows (fig5: its root ring is marked), or -1. */
  plotTube: number;
}

type RGB = readonly [number, number, number];
/** Linear RGB. */
export const EDU_COLORS = {
  isoline: [0.33, 0.64, 1.0] as RGB,
  kept: [0.12, 0.75, 0.22] as RGB,
  dropped: [0.95, 0.12, 0.1] as RGB,
  interpolated: [1.0, 0.55, 0.05] as RGB,
  ring: [1.0, 0.6, 0.17] as RGB,
  point0: [1, 1, 1] as RGB,
  correspondence: [0.95, 0.95, 0.95] as RGB,
  arrow: [0.3, 0.9, 1.0] as RGB,
  outer: [1.0, 0.45, 0.16] as RGB,
  unsegmented: [0.35, 0.35, 0.38] as RGB,
};

/** Whether the viewer's hair stays on screen at this step. */
export function stepShowsHair(step: EducationStep): boolean {
  return step === 'f' || step === 'fig5';
}

const FLAG_KEPT = 2;
const RING_INTERPOLATED = 1;
const RING_POLE = 2;

export interface LineData {
  positions: Float32Array;
  /** Segment pairs into positions. */
  index: Uint32Array;
  /** Per point linear RGB (absent: one colour). */
  colors?: Float32Array;
}

/** Concatenate polylines of several tubes; `keep(i)` chooses polylines, `color(i)` colours polyline i of a tube. */
function polylineSet(
  parts: ReadonlyArray<{ points: Float32Array; offsets: Uint32Array; keep?: (i: number) => boolean; color?: (i: number) => RGB }>,
  closed: boolean,
): LineData {
  const positions: number[] = [];
  const colors: number[] = [];
  const offsets: number[] = [0];
  let colored = false;
  for (const part of parts) {
    for (let i = 0; i + 1 < part.offsets.length; i++) {
      if (part.keep && !part.keep(i)) continue;
      const a = part.offsets[i], b = part.offsets[i + 1];
      for (let p = a; p < b; p++) positions.push(part.points[3 * p], part.points[3 * p + 1], part.points[3 * p + 2]);
      const c = part.color?.(i);
      if (c) colored = true;
      for (let p = a; p < b; p++) colors.push(...(c ?? EDU_COLORS.isoline));
      offsets.push(positions.length / 3);
    }
  }
  return {
    positions: new Float32Array(positions),
    index: polylineSegments(new Uint32Array(offsets), closed),
    ...(colored ? { colors: new Float32Array(colors) } : {}),
  };
}

/**
 * The traced isolines (as traced: a closed one repeats its first point, so no closing segment is added).
 * byFlags: kept (isolineFlags bit 1) green, dropped red.
 */
export function isolineLines(tubes: readonly TubeLayers[], byFlags: boolean): LineData {
  return polylineSet(tubes.map(({ debug }) => ({
    points: debug.isolinePoints,
    offsets: debug.isolineOffsets,
    color: byFlags ? (i: number) => ((debug.isolineFlags[i] ?? 0) & FLAG_KEPT ? EDU_COLORS.kept : EDU_COLORS.dropped) : undefined,
  })), false);
}

/** The final rings, closed; onlyInterpolated: just the rings filled in next to an open end (ringFlags bit 0). */
export function ringLines(tubes: readonly TubeLayers[], onlyInterpolated: boolean): LineData {
  return polylineSet(tubes.map(({ debug }) => ({
    points: debug.ringPoints,
    offsets: debug.ringOffsets,
    keep: onlyInterpolated ? (i: number) => ((debug.ringFlags[i] ?? 0) & RING_INTERPOLATED) !== 0 : undefined,
    color: () => (onlyInterpolated ? EDU_COLORS.interpolated : EDU_COLORS.ring),
  })), true);
}

/** Every medial axis (one per tube; one per segment of a branching tube). */
export function medialLines(tubes: readonly TubeLayers[]): LineData {
  return polylineSet(tubes.map(({ debug }) => ({ points: debug.medialPoints, offsets: debug.medialOffsets, color: () => EDU_COLORS.point0 })), false);
}

/** Point 0 of every ring (the dots) and, per tube, the polyline through them root to tip (the correspondence line). */
export function correspondenceLines(tubes: readonly TubeLayers[]): { points: Float32Array; line: LineData } {
  const points: number[] = [];
  const offsets: number[] = [0];
  for (const { debug } of tubes) {
    for (let i = 0; i + 1 < debug.ringOffsets.length; i++) {
      const a = debug.ringOffsets[i];
      if (debug.ringOffsets[i + 1] <= a) continue;
      points.push(debug.ringPoints[3 * a], debug.ringPoints[3 * a + 1], debug.ringPoints[3 * a + 2]);
    }
    offsets.push(points.length / 3);
  }
  const positions = new Float32Array(points);
  return { points: positions, line: { positions, index: polylineSegments(new Uint32Array(offsets), false) } };
}

/** Ring samples an arrow's shaft spans: one sample alone is a few pixels at n = 24, an eighth of the ring reads. */
export function arrowSpan(n: number): number {
  return Math.max(1, Math.min(n - 1, Math.floor(n / 8)));
}

/**
 * A small arrow per ring from point 0 toward point 1 (the ring's winding): the shaft runs along the ring over
 * arrowSpan(n) samples, two barbs at its end lie in the ring's plane (back along the last step, out and in along
 * the radius). Poles and degenerate rings get none.
 */
export function windingArrows(tubes: readonly TubeLayers[]): LineData {
  const out: number[] = [];
  const tip = new THREE.Vector3(), prev = new THREE.Vector3(), c = new THREE.Vector3();
  const d = new THREE.Vector3(), radial = new THREE.Vector3(), w = new THREE.Vector3();
  for (const { debug } of tubes) {
    const pts = debug.ringPoints;
    for (let i = 0; i + 1 < debug.ringOffsets.length; i++) {
      const a = debug.ringOffsets[i], b = debug.ringOffsets[i + 1];
      if (b - a < 2 || ((debug.ringFlags[i] ?? 0) & RING_POLE)) continue;
      const span = arrowSpan(b - a);
      tip.fromArray(pts, 3 * (a + span));
      prev.fromArray(pts, 3 * (a + span - 1));
      d.subVectors(tip, prev);
      const len = d.length();
      if (!(len > 0)) continue;
      c.set(0, 0, 0);
      for (let p = a; p < b; p++) c.x += pts[3 * p], c.y += pts[3 * p + 1], c.z += pts[3 * p + 2];
      c.divideScalar(b - a);
      radial.subVectors(tip, c);
      radial.addScaledVector(d, -radial.dot(d) / (len * len)); // the radius with the shaft direction taken out
      if (!(radial.lengthSq() > 0)) continue;
      radial.setLength(0.35 * len);
      for (let k = 0; k < span; k++) {
        for (const q of [a + k, a + k + 1]) out.push(pts[3 * q], pts[3 * q + 1], pts[3 * q + 2]);
      }
      for (const sign of [1, -1]) {
        w.copy(tip).addScaledVector(d, -0.5).addScaledVector(radial, sign);
        out.push(...tip.toArray(), ...w.toArray());
      }
    }
  }
  const positions = new Float32Array(out);
  const index = new Uint32Array(positions.length / 3);
  for (let k = 0; k < index.length; k++) index[k] = k;
  return { positions, index };
}

/** The outer strands (flags bit 0) of the tubes `keep` accepts, copied into a compact line set. */
export function outerStrandLines(buffers: Pick<StrandBuffers, 'positions' | 'offsets' | 'tube' | 'flags'>, keep: (tube: number) => boolean = () => true): LineData & { strands: number } {
  const strandCount = buffers.offsets.length - 1;
  let points = 0, strands = 0, segments = 0;
  for (let s = 0; s < strandCount; s++) {
    if (!(buffers.flags[s] & 1) || !keep(buffers.tube[s])) continue;
    const n = buffers.offsets[s + 1] - buffers.offsets[s];
    points += n; strands++; segments += Math.max(0, n - 1);
  }
  const positions = new Float32Array(3 * points);
  const index = new Uint32Array(2 * segments);
  let p = 0, k = 0;
  for (let s = 0; s < strandCount; s++) {
    if (!(buffers.flags[s] & 1) || !keep(buffers.tube[s])) continue;
    const a = buffers.offsets[s], b = buffers.offsets[s + 1];
    positions.set(buffers.positions.subarray(3 * a, 3 * b), 3 * p);
    for (let q = 0; q + 1 < b - a; q++) { index[k++] = p + q; index[k++] = p + q + 1; }
    p += b - a;
  }
  return { positions, index, strands };
}

/** Per-vertex linear RGB through meshLayer's field colour map (NaN: its neutral grey). */
export function fieldVertexColors(values: Float32Array): Float32Array {
  const out = new Float32Array(values.length * 3);
  const c = new THREE.Color();
  for (let v = 0; v < values.length; v++) {
    fieldColor(values[v], c);
    out[3 * v] = c.r; out[3 * v + 1] = c.g; out[3 * v + 2] = c.b;
  }
  return out;
}

/** Bands of the field colour map: even bands full, odd ones darker, cut per fragment so their edges are isolines. */
export const BANDS = 10;

function bandedMaterial(): THREE.ShaderMaterial {
  return new THREE.ShaderMaterial({
    uniforms: { bands: { value: BANDS } },
    side: THREE.DoubleSide,
    polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
    vertexShader: /* glsl */ `
      attribute vec3 fieldRgb;
      attribute float fieldValue;
      varying vec3 vRgb;
      varying float vValue;
      varying vec3 vNormal;
      void main() {
        vRgb = fieldRgb;
        vValue = fieldValue;
        vNormal = normalize(normalMatrix * normal);
        gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
      }`,
    fragmentShader: /* glsl */ `
      uniform float bands;
      varying vec3 vRgb;
      varying float vValue;
      varying vec3 vNormal;
      void main() {
        vec3 rgb = vRgb;
        if (vValue >= 0.0 && mod(floor(vValue * bands), 2.0) > 0.5) rgb *= 0.72;
        float shade = 0.5 + 0.5 * abs(normalize(vNormal).z);
        gl_FragColor = vec4(rgb * shade, 1.0);
        #include <colorspace_fragment>
      }`,
  });
}

function lineObject(data: LineData, color: RGB, name: string, opacity = 1, onTop = false): THREE.LineSegments | null {
  if (data.index.length === 0) return null;
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(data.positions, 3));
  g.setIndex(new THREE.BufferAttribute(data.index, 1));
  if (data.colors) g.setAttribute('color', new THREE.BufferAttribute(data.colors, 3));
  g.computeBoundingSphere();
  const material = new THREE.LineBasicMaterial({
    color: data.colors ? 0xffffff : new THREE.Color(...color), vertexColors: !!data.colors, transparent: opacity < 1 || onTop, opacity,
    depthTest: !onTop,
  });
  const object = new THREE.LineSegments(g, material);
  object.name = name;
  object.renderOrder = onTop ? 11 : 8;
  return object;
}

export class EducationLayers {
  readonly group = new THREE.Group();
  private mesh: MeshData | null = null;
  private geometry: THREE.BufferGeometry | null = null;
  private readonly banded = bandedMaterial();
  private readonly translucent = new THREE.MeshStandardMaterial({
    color: 0x8a8f99, roughness: 0.7, metalness: 0, transparent: true, opacity: 0.2, depthWrite: false,
    side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
  });
  private colors: { version: number; source: Fig3Source; rgb: Float32Array; value: Float32Array } | null = null;
  private readonly segmentMaterial = new THREE.MeshStandardMaterial({ vertexColors: true, roughness: 0.8, metalness: 0, side: THREE.DoubleSide });
  private segmentColors: { version: number; rgb: Float32Array } | null = null;
  private built: THREE.Object3D[] = [];

  constructor() {
    this.group.name = 'education-layers';
    this.group.visible = false;
  }

  /** The cleaned mesh (the layers share its arrays). */
  setMesh(mesh: MeshData | null): void {
    this.clearBuilt();
    this.geometry?.dispose();
    this.geometry = null;
    this.colors = null;
    this.segmentColors = null;
    this.mesh = mesh;
    if (!mesh || mesh.meshTriangles.length === 0) return;
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(mesh.meshPositions, 3));
    g.setIndex(new THREE.BufferAttribute(mesh.meshTriangles, 1));
    g.computeVertexNormals();
    g.computeBoundingSphere();
    this.geometry = g;
  }

  /** Rebuild what `view` shows from `data` (nothing for 'off'). Returns the names of the objects shown. */
  show(view: EducationView, data: EducationData): string[] {
    this.clearBuilt();
    if (view.step === 'off') return [];
    if (data.mesh !== this.mesh) this.setMesh(data.mesh);
    const tubes = data.tubes(view.selected);
    const add = (object: THREE.Object3D | null): void => { if (object) { this.built.push(object); this.group.add(object); } };
    switch (view.step) {
      case 'a':
        add(this.fieldMesh(data, 'field'));
        break;
      case 'fig3':
        add(this.fieldMesh(data, view.fig3Source));
        break;
      case 'b':
        add(this.translucentMesh());
        add(lineObject(isolineLines(tubes, false), EDU_COLORS.isoline, 'edu-isolines'));
        break;
      case 'c':
        add(this.translucentMesh());
        add(lineObject(isolineLines(tubes, true), EDU_COLORS.kept, 'edu-isolines-kept-dropped'));
        add(lineObject(ringLines(tubes, true), EDU_COLORS.interpolated, 'edu-interpolated-rings'));
        break;
      case 'd': {
        add(this.translucentMesh());
        add(lineObject(ringLines(tubes, false), EDU_COLORS.ring, 'edu-rings', 0.8));
        const corr = correspondenceLines(tubes);
        add(lineObject(corr.line, EDU_COLORS.correspondence, 'edu-correspondence'));
        add(pointsObject(corr.points, EDU_COLORS.point0, 'edu-point0'));
        add(lineObject(windingArrows(tubes), EDU_COLORS.arrow, 'edu-winding'));
        break;
      }
      case 'e':
        add(this.translucentMesh());
        if (data.buffers) {
          const keep = view.selected < 0 ? undefined : (t: number) => t === view.selected;
          add(lineObject(outerStrandLines(data.buffers, keep), EDU_COLORS.outer, 'edu-outer-strands'));
        }
        break;
      case 'f':
        break;
      case 'seg':
        add(this.segmentMesh(data));
        add(lineObject(medialLines(tubes), EDU_COLORS.point0, 'edu-segment-axes', 1, true));
        break;
      case 'fig5': {
        const plotted = view.plotTube >= 0 ? data.tubes(view.plotTube) : [];
        const root = plotted.map(({ tube, debug }) => ({ tube, debug: { ...debug, ringOffsets: debug.ringOffsets.subarray(0, 2) } }));
        add(lineObject(ringLines(root, false), EDU_COLORS.arrow, 'edu-cross-section', 1, true)); // over the hair
        break;
      }
    }
    return this.built.map((o) => o.name);
  }

  dispose(): void {
    this.setMesh(null);
    this.banded.dispose();
    this.translucent.dispose();
    this.segmentMaterial.dispose();
  }

  private translucentMesh(): THREE.Mesh | null {
    if (!this.geometry) return null;
    const mesh = new THREE.Mesh(this.geometry, this.translucent);
    mesh.name = 'edu-mesh';
    mesh.renderOrder = 2;
    mesh.raycast = () => {}; // picking stays on the viewer's own mesh
    return mesh;
  }

  /** The mesh in the banded colour map of the field or the normalized geodesic (geometry shared, attributes set). */
  /** The mesh with each segment of a branching tube in its palette colour; junctions, hubs and simple tubes grey. */
  private segmentMesh(data: EducationData): THREE.Mesh | null {
    if (!this.geometry) return null;
    const segment = data.segment();
    if (!segment) return this.translucentMesh();
    if (!this.segmentColors || this.segmentColors.version !== data.version) {
      const rgb = new Float32Array(segment.length * 3);
      const tubeOf = this.mesh?.vertexTube;
      for (let v = 0; v < segment.length; v++) {
        const s = segment[v];
        const c: readonly number[] = Number.isFinite(s) ? PALETTE_SRGB[paletteIndex(tubeOf ? tubeOf[v] : 0, s)] : EDU_COLORS.unsegmented;
        for (let k = 0; k < 3; k++) rgb[v * 3 + k] = c[k];
      }
      this.segmentColors = { version: data.version, rgb };
      this.geometry.setAttribute('color', new THREE.BufferAttribute(rgb, 3));  // only vertex-colour materials read it
    }
    const mesh = new THREE.Mesh(this.geometry, this.segmentMaterial);
    mesh.name = 'edu-segment-mesh';
    mesh.raycast = () => {};
    return mesh;
  }

  private fieldMesh(data: EducationData, source: Fig3Source): THREE.Mesh | null {
    if (!this.geometry) return null;
    const values = source === 'geodesic' ? data.geodesic() : data.field();
    if (!values) return this.translucentMesh();
    if (!this.colors || this.colors.version !== data.version || this.colors.source !== source) {
      const value = new Float32Array(values.length);
      for (let v = 0; v < values.length; v++) value[v] = Number.isFinite(values[v]) ? values[v] : -1;
      this.colors = { version: data.version, source, rgb: fieldVertexColors(values), value };
      this.geometry.setAttribute('fieldRgb', new THREE.BufferAttribute(this.colors.rgb, 3));
      this.geometry.setAttribute('fieldValue', new THREE.BufferAttribute(this.colors.value, 1));
    }
    const mesh = new THREE.Mesh(this.geometry, this.banded);
    mesh.name = source === 'geodesic' ? 'edu-geodesic-mesh' : 'edu-field-mesh';
    mesh.raycast = () => {};
    return mesh;
  }

  private clearBuilt(): void {
    for (const object of this.built) {
      this.group.remove(object);
      // The mesh geometry is shared across steps; lines and points own theirs.
      if ((object instanceof THREE.LineSegments || object instanceof THREE.Points)) {
        object.geometry.dispose();
        (object.material as THREE.Material).dispose();
      }
    }
    this.built = [];
  }
}

function pointsObject(positions: Float32Array, color: RGB, name: string): THREE.Points | null {
  if (positions.length === 0) return null;
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  g.computeBoundingSphere();
  const object = new THREE.Points(g, new THREE.PointsMaterial({
    color: new THREE.Color(...color), size: 6, sizeAttenuation: false, depthTest: false, transparent: true,
  }));
  object.name = name;
  object.renderOrder = 10;
  return object;
}
