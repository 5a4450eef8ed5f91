// The hair-tube mesh as the core cleaned it (LoadResult.mesh): hidden, wireframe (the polygon edges, not the
// display fan), or translucent; optionally coloured by the field (debug.field, root = 0 → tip = 1); the selected
// tube highlighted. The triangle mesh also serves picking (picking.ts), visible or not.
import * as THREE from 'three';
import { setBoundingSphere } from './bounds';
import { isSphere } from '../core/positionsBox';
import type { LoadResult } from '../core/groomService';
import type { MeshDisplay } from './displayTypes';

type MeshData = LoadResult['mesh'];

/** A perceptual-ish ramp (viridis-like) for field values in [0, 1]; NaN → neutral grey. */
export function fieldColor(value: number, out: THREE.Color): THREE.Color {
  if (!Number.isFinite(value)) return out.setRGB(0.35, 0.35, 0.37);
  const stops = [
    [0.267, 0.005, 0.329], [0.229, 0.322, 0.546], [0.128, 0.567, 0.551], [0.369, 0.789, 0.383], [0.993, 0.906, 0.144],
  ];
  const x = Math.min(1, Math.max(0, value)) * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(x));
  const f = x - i;
  const a = stops[i], b = stops[i + 1];
  return out.setRGB(a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f, THREE.SRGBColorSpace);
}

export class MeshLayer {
  readonly group = new THREE.Group();
  /** The picking target (always present once a mesh is loaded; hidden meshes still raycast). */
  mesh: THREE.Mesh | null = null;
  private edges: THREE.LineSegments | null = null;
  private highlight: THREE.Mesh | null = null;
  private highlightEdges: THREE.LineSegments | null = null;
  private data: MeshData | null = null;
  private field: Float32Array | null = null;
  private mode: MeshDisplay = 'hidden';
  private showField = false;
  private readonly surface = new THREE.MeshStandardMaterial({
    color: 0x8a8f99, roughness: 0.7, metalness: 0, transparent: true, opacity: 0.22, depthWrite: false,
    side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
  });
  private readonly edgeMaterial = new THREE.LineBasicMaterial({ color: 0x6f7886, transparent: true, opacity: 0.55 });
  private readonly highlightMaterial = new THREE.MeshBasicMaterial({
    color: 0x4fb3ff, transparent: true, opacity: 0.18, depthWrite: false, side: THREE.DoubleSide,
  });
  private readonly highlightEdgeMaterial = new THREE.LineBasicMaterial({ color: 0x4fb3ff, transparent: true, opacity: 0.9 });

  constructor() {
    this.group.name = 'mesh-layer';
  }

  setMesh(data: MeshData): void {
    this.clear();
    this.data = data;
    this.field = null;
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(data.meshPositions, 3));
    geometry.setIndex(new THREE.BufferAttribute(data.meshTriangles, 1));
    if (data.meshNormals && data.meshNormals.length === data.meshPositions.length) {
      geometry.setAttribute('normal', new THREE.BufferAttribute(data.meshNormals, 3));
    } else {
      geometry.computeVertexNormals();
    }
    // The worker's sphere (three's, computed alike: positionsBox.ts) when it came with the mesh; else the passes here.
    if (isSphere(data.meshSphere)) {
      const [x, y, z, r] = data.meshSphere;
      geometry.boundingSphere = new THREE.Sphere(new THREE.Vector3(x, y, z), r);
    } else {
      setBoundingSphere(geometry, data.meshPositions);
    }
    this.mesh = new THREE.Mesh(geometry, this.surface);
    this.mesh.name = 'tube-mesh';
    this.mesh.renderOrder = 2;

    const edgeGeometry = new THREE.BufferGeometry();
    edgeGeometry.setAttribute('position', geometry.getAttribute('position'));
    edgeGeometry.setIndex(new THREE.BufferAttribute(data.meshEdges, 1));
    this.edges = new THREE.LineSegments(edgeGeometry, this.edgeMaterial);
    this.edges.name = 'tube-edges';
    this.group.add(this.mesh, this.edges);
    this.apply();
  }

  boundingSphere(): THREE.Sphere | null {
    return this.mesh?.geometry.boundingSphere ?? null;
  }

  /** Oriented field per clean vertex (NaN where none). */
  setField(field: Float32Array | null): void {
    this.field = field;
    this.apply();
  }

  setDisplay(mode: MeshDisplay, showField: boolean): void {
    this.mode = mode;
    this.showField = showField;
    this.apply();
  }

  /** Highlight one tube (-1: none). */
  setSelected(tube: number): void {
    if (this.highlight) { this.group.remove(this.highlight); this.highlight.geometry.dispose(); this.highlight = null; }
    if (this.highlightEdges) { this.group.remove(this.highlightEdges); this.highlightEdges.geometry.dispose(); this.highlightEdges = null; }
    if (!this.data || !this.mesh || tube < 0) return;
    const { meshTriangles, meshEdges, vertexTube } = this.data;
    const tris: number[] = [];
    for (let i = 0; i + 2 < meshTriangles.length; i += 3) {
      if (vertexTube[meshTriangles[i]] === tube) tris.push(meshTriangles[i], meshTriangles[i + 1], meshTriangles[i + 2]);
    }
    const edges: number[] = [];
    for (let i = 0; i + 1 < meshEdges.length; i += 2) {
      if (vertexTube[meshEdges[i]] === tube) edges.push(meshEdges[i], meshEdges[i + 1]);
    }
    const position = this.mesh.geometry.getAttribute('position');
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', position);
    g.setIndex(new THREE.BufferAttribute(new Uint32Array(tris), 1));
    this.highlight = new THREE.Mesh(g, this.highlightMaterial);
    this.highlight.renderOrder = 3;
    this.highlight.raycast = () => {}; // never a picking target itself
    const ge = new THREE.BufferGeometry();
    ge.setAttribute('position', position);
    ge.setIndex(new THREE.BufferAttribute(new Uint32Array(edges), 1));
    this.highlightEdges = new THREE.LineSegments(ge, this.highlightEdgeMaterial);
    this.highlightEdges.renderOrder = 4;
    this.highlightEdges.raycast = () => {};
    this.group.add(this.highlight, this.highlightEdges);
  }

  clear(): void {
    for (const object of [this.mesh, this.edges]) {
      if (object) { this.group.remove(object); object.geometry.dispose(); }
    }
    this.setSelected(-1);
    this.mesh = null;
    this.edges = null;
    this.data = null;
  }

  private apply(): void {
    if (!this.mesh || !this.edges) return;
    const geometry = this.mesh.geometry;
    const field = this.showField ? this.field : null;
    if (field && field.length * 3 === this.data!.meshPositions.length) {
      const colors = new Float32Array(field.length * 3);
      const c = new THREE.Color();
      for (let v = 0; v < field.length; v++) {
        fieldColor(field[v], c);
        colors[3 * v] = c.r; colors[3 * v + 1] = c.g; colors[3 * v + 2] = c.b;
      }
      geometry.setAttribute('color', new THREE.BufferAttribute(colors, 3));
      this.surface.vertexColors = true;
      this.surface.color.set(0xffffff);
    } else {
      if (geometry.getAttribute('color')) geometry.deleteAttribute('color');
      this.surface.vertexColors = false;
      this.surface.color.set(0x8a8f99);
    }
    this.surface.needsUpdate = true;
    // With the field map on, the surface shows even when the mesh display is "hidden".
    const surfaceVisible = this.mode === 'translucent' || !!field;
    this.mesh.visible = surfaceVisible;
    this.surface.opacity = field ? (this.mode === 'translucent' ? 0.55 : 0.92) : 0.22;
    this.surface.depthWrite = !!field && this.mode !== 'translucent';
    this.edges.visible = this.mode === 'wireframe';
  }
}
