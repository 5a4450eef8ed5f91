// The education mode's 3D layers from synthetic per-tube debug layers and strand buffers: segment counts, kept /
// dropped colouring from isolineFlags, interpolated rings from ringFlags, the correspondence line through every
// ring's point 0, winding arrows, the outer-strand filter, what each step builds, and the per-tube data store.
import { describe, expect, it } from 'vitest';
import * as THREE from 'three';
import type { TubeResult } from '../../web/core/groomService';
import type { StrandBuffers, TubeStats } from '../../web/core/session';
import { EducationData, type MeshData, type TubeDebug, type TubeLayers } from '../../web/app/education/educationData';
import {
  arrowSpan, correspondenceLines, EDU_COLORS, EducationLayers, isolineLines, outerStrandLines, ringLines, stepShowsHair, windingArrows,
  type Fig3Source,
} from '../../web/viewer/educationLayers';

function debug(over: Partial<TubeDebug>): TubeDebug {
  return {
    field: new Float32Array(0), isolinePoints: new Float32Array(0), isolineOffsets: new Uint32Array([0]),
    isolineFlags: new Uint32Array(0), ringFlags: new Uint32Array(0), geodesic: new Float32Array(0),
    ringPoints: new Float32Array(0), ringOffsets: new Uint32Array([0]), medialPoints: new Float32Array(0), medialOffsets: new Uint32Array([0]),
    cellPoints: new Float32Array(0), cellOffsets: new Uint32Array([0]), cellTube: new Uint32Array(0),
    subTubeRingPoints: new Float32Array(0), subTubeRingOffsets: new Uint32Array([0]), subTubeInfo: new Uint32Array(0),
    segment: new Float32Array(0),
    ...over,
  };
}

/** A circle of n points at height y (x, z around cx), counter-clockwise seen from +y; `closed` repeats point 0. */
function circle(n: number, y: number, cx = 0, closed = false, radius = 1): number[] {
  const out: number[] = [];
  for (let i = 0; i < n + (closed ? 1 : 0); i++) {
    const a = (2 * Math.PI * (i % n)) / n;
    out.push(cx + radius * Math.cos(a), y, radius * Math.sin(a));
  }
  return out;
}

/** A straight tube: `rings` rings of n points at y = 0, 1, …; isolines as given (point count, closed, flags). */
function tubeLayers(tube: number, rings: number, n: number, ringFlags: number[], isolines: Array<{ points: number; closed: boolean; flags: number }>): TubeLayers {
  const ringPoints: number[] = [];
  const ringOffsets = [0];
  for (let k = 0; k < rings; k++) { ringPoints.push(...circle(n, k, tube * 5)); ringOffsets.push(ringOffsets[k] + n); }
  const isoPoints: number[] = [];
  const isoOffsets = [0];
  isolines.forEach((iso, i) => {
    const pts = iso.closed ? circle(iso.points - 1, i + 0.5, tube * 5, true) : circle(iso.points, i + 0.5, tube * 5).slice(0, 3 * iso.points);
    isoPoints.push(...pts);
    isoOffsets.push(isoOffsets[isoOffsets.length - 1] + iso.points);
  });
  return {
    tube,
    debug: debug({
      ringPoints: new Float32Array(ringPoints), ringOffsets: new Uint32Array(ringOffsets), ringFlags: new Uint32Array(ringFlags),
      isolinePoints: new Float32Array(isoPoints), isolineOffsets: new Uint32Array(isoOffsets),
      isolineFlags: new Uint32Array(isolines.map((i) => i.flags)),
    }),
  };
}

const colorOf = (colors: Float32Array, p: number): number[] => [...colors.subarray(3 * p, 3 * p + 3)];
const same = (a: number[], b: readonly number[]): boolean => a.every((v, i) => Math.abs(v - b[i]) < 1e-6);

describe('isolines (b, c)', () => {
  // Tube 0: a dropped open arc (5 points), two kept closed loops (8 + 1 closing points), a dropped open arc (4).
  const t0 = tubeLayers(0, 4, 6, [0, 0, 0, 0], [
    { points: 5, closed: false, flags: 0 }, { points: 9, closed: true, flags: 3 },
    { points: 9, closed: true, flags: 3 }, { points: 4, closed: false, flags: 0 },
  ]);
  const t1 = tubeLayers(1, 3, 6, [0, 0, 0], [{ points: 7, closed: true, flags: 1 }]); // closed but not kept

  it('segments: points − 1 per polyline (a closed isoline repeats its first point: no extra segment)', () => {
    const lines = isolineLines([t0, t1], false);
    expect(lines.positions.length / 3).toBe(5 + 9 + 9 + 4 + 7);
    expect(lines.index.length / 2).toBe(4 + 8 + 8 + 3 + 6);
    expect(lines.colors).toBeUndefined();
    for (const i of lines.index) expect(i).toBeLessThan(34);
    // Tube 1's polyline is rebased after tube 0's 27 points.
    expect([...lines.index.subarray(2 * 23, 2 * 23 + 2)]).toEqual([27, 28]);
  });

  it('kept (flags bit 1) green, everything else red — closed but not kept included', () => {
    const lines = isolineLines([t0, t1], true);
    const colors = lines.colors!;
    const expected = [
      ...new Array(5).fill(EDU_COLORS.dropped), ...new Array(18).fill(EDU_COLORS.kept),
      ...new Array(4).fill(EDU_COLORS.dropped), ...new Array(7).fill(EDU_COLORS.dropped),
    ];
    expected.forEach((c, p) => expect(same(colorOf(colors, p), c), `point ${p}`).toBe(true));
  });

  it('interpolated rings only (ringFlags bit 0), each closed: n segments', () => {
    const t = tubeLayers(0, 5, 6, [0, 1, 1, 0, 4], []);
    const lines = ringLines([t], true);
    expect(lines.positions.length / 3).toBe(12);
    expect(lines.index.length / 2).toBe(12);
    expect([...lines.index.subarray(10, 12)]).toEqual([5, 0]);
    expect(same(colorOf(lines.colors!, 0), EDU_COLORS.interpolated)).toBe(true);
    expect(ringLines([t], false).index.length / 2).toBe(30);
  });
});

describe('correspondence and winding (d)', () => {
  it('one dot per ring at its point 0, joined root to tip per tube (no segment between tubes)', () => {
    const a = tubeLayers(0, 4, 6, [0, 0, 0, 0], []), b = tubeLayers(1, 3, 8, [0, 0, 0], []);
    const { points, line } = correspondenceLines([a, b]);
    expect(points.length / 3).toBe(7);
    for (let k = 0; k < 4; k++) expect([...points.subarray(3 * k, 3 * k + 3)]).toEqual([1, k, 0]);
    for (let k = 0; k < 3; k++) expect([...points.subarray(3 * (4 + k), 3 * (4 + k) + 3)]).toEqual([6, k, 0]);
    expect([...line.index]).toEqual([0, 1, 1, 2, 2, 3, 4, 5, 5, 6]);
  });

  it('an arrow per ring from point 0 to point 1 (shaft + two barbs in the ring plane); none for a pole', () => {
    const poleRing = debug({ ringPoints: new Float32Array(new Array(6).fill([0, 9, 0]).flat()), ringOffsets: new Uint32Array([0, 6]), ringFlags: new Uint32Array([2]) });
    const t = tubeLayers(0, 3, 6, [0, 0, 0], []);
    const arrows = windingArrows([t, { tube: 1, debug: poleRing }]);
    expect(arrows.index.length / 2).toBe(3 * 3);
    const p = (i: number): THREE.Vector3 => new THREE.Vector3().fromArray(arrows.positions, 3 * i);
    const ring0 = circle(6, 0);
    expect(p(0).distanceTo(new THREE.Vector3().fromArray(ring0, 0))).toBeLessThan(1e-6);
    expect(p(1).distanceTo(new THREE.Vector3().fromArray(ring0, 3))).toBeLessThan(1e-6);
    // Barbs start at point 1, end back toward point 0 and stay in the ring's plane (y = 0).
    for (const barb of [1, 2]) {
      expect(p(2 * barb).distanceTo(p(1))).toBeLessThan(1e-6);
      expect(p(2 * barb + 1).distanceTo(p(0))).toBeLessThan(p(1).distanceTo(p(0)));
      expect(Math.abs(p(2 * barb + 1).y)).toBeLessThan(1e-6);
    }
    expect(p(3).distanceTo(p(5))).toBeGreaterThan(1e-3); // one barb out, one in
  });

  it('on a finer ring the shaft follows the ring over an eighth of it, from point 0', () => {
    expect([arrowSpan(6), arrowSpan(24), arrowSpan(64), arrowSpan(2)]).toEqual([1, 3, 8, 1]);
    const t = tubeLayers(0, 2, 24, [0, 0], []);
    const arrows = windingArrows([t]);
    expect(arrows.index.length / 2).toBe(2 * (3 + 2));
    const ring0 = circle(24, 0);
    const at = (i: number): number[] => [...arrows.positions.subarray(3 * i, 3 * i + 3)];
    // Shaft segments 0-1, 1-2, 2-3 of ring 0, then the barbs from point 3.
    for (let k = 0; k < 3; k++) {
      expect(same(at(2 * k), ring0.slice(3 * k, 3 * k + 3))).toBe(true);
      expect(same(at(2 * k + 1), ring0.slice(3 * k + 3, 3 * k + 6))).toBe(true);
    }
    expect(same(at(6), ring0.slice(9, 12)) && same(at(8), ring0.slice(9, 12))).toBe(true);
  });
});

/** Strands: per entry [tube, outer?, points]; positions x = strand index, y = point index. */
function strands(spec: Array<[number, boolean, number]>): StrandBuffers {
  const offsets = [0];
  const pos: number[] = [];
  spec.forEach(([, , n], s) => { for (let k = 0; k < n; k++) pos.push(s, k, 0); offsets.push(offsets[s] + n); });
  const S = spec.length;
  return {
    positions: new Float32Array(pos), offsets: new Uint32Array(offsets), tube: new Uint32Array(spec.map((s) => s[0])),
    r: new Float32Array(S), theta: new Float32Array(S), flags: new Uint32Array(spec.map((s) => (s[1] ? 1 : 0) | 4)),
    rootUV: new Float32Array(2 * S), color: new Float32Array(3 * S), clump: new Uint32Array(S),
    t: new Float32Array(offsets[S]), width: new Float32Array(offsets[S]),
  };
}

describe('outer strands (e)', () => {
  const buffers = strands([[0, true, 4], [0, true, 4], [0, false, 4], [0, false, 4], [2, true, 5], [2, false, 5], [2, true, 5]]);

  it('only strands with flags bit 0, compacted; the tube filter applies', () => {
    const all = outerStrandLines(buffers);
    expect(all.strands).toBe(4);
    expect(all.positions.length / 3).toBe(4 + 4 + 5 + 5);
    expect(all.index.length / 2).toBe(3 + 3 + 4 + 4);
    // The third outer strand is strand 4 of the buffers: its points come right after the first two outer ones.
    expect([...all.positions.subarray(3 * 8, 3 * 8 + 3)]).toEqual([4, 0, 0]);
    expect([...all.positions.subarray(3 * 13, 3 * 13 + 3)]).toEqual([6, 0, 0]);
    expect([...all.index.subarray(0, 6)]).toEqual([0, 1, 1, 2, 2, 3]);
    const one = outerStrandLines(buffers, (t) => t === 2);
    expect(one.strands).toBe(2);
    expect(one.index.length / 2).toBe(8);
  });
});

// --- what each step builds -------------------------------------------------------------------------------------------

function meshOf(vertexTube: number[]): MeshData {
  const V = vertexTube.length;
  const positions = new Float32Array(3 * V);
  for (let v = 0; v < V; v++) positions.set([v, v % 2, 0], 3 * v);
  const tris: number[] = [];
  for (let v = 0; v + 2 < V; v++) if (vertexTube[v] === vertexTube[v + 2]) tris.push(v, v + 1, v + 2);
  return { meshPositions: positions, meshTriangles: new Uint32Array(tris), meshEdges: new Uint32Array(0), vertexTube: new Uint32Array(vertexTube) };
}

function result(tube: number, d: TubeDebug | undefined, status = 'ok'): TubeResult {
  return { tube, stats: { id: tube, status } as TubeStats, debug: d };
}

describe('EducationLayers', () => {
  const mesh = meshOf([0, 0, 0, 0, 1, 1, 1, 1]);
  const field0 = new Float32Array(8).fill(NaN); field0.set([0, 0.3, 0.6, 1], 0);
  const field1 = new Float32Array(8).fill(NaN); field1.set([0, 0.5, 0.5, 1], 4);
  const geo0 = new Float32Array(8).fill(NaN); geo0.set([0, 2, 4, 8], 0);
  const t0 = tubeLayers(0, 4, 6, [0, 1, 0, 0], [{ points: 5, closed: false, flags: 0 }, { points: 9, closed: true, flags: 3 }]);
  const t1 = tubeLayers(1, 3, 6, [0, 0, 0], [{ points: 9, closed: true, flags: 3 }]);
  const data = new EducationData();
  data.setMesh(mesh);
  // Tube 0 branches: its vertices 0–1 lie in segment 0, vertex 2 in a junction, vertex 3 in segment 1.
  const segment0 = new Float32Array(8).fill(NaN); segment0.set([0, 0, NaN, 1], 0);
  data.groomDone([result(0, { ...t0.debug, field: field0, geodesic: geo0, segment: segment0, medialPoints: new Float32Array([0, 0, 0, 1, 0, 0]), medialOffsets: new Uint32Array([0, 2]) }), result(1, { ...t1.debug, field: field1 })],
    strands([[0, true, 4], [0, false, 4], [1, true, 3]]));

  const view: { selected: number; fig3Source: Fig3Source; plotTube: number } = { selected: -1, fig3Source: 'field', plotTube: -1 };
  const layers = new EducationLayers();
  const show = (step: Parameters<EducationLayers['show']>[0]['step'], over: Partial<typeof view> = {}): string[] =>
    layers.show({ step, ...view, ...over }, data);

  it('one set of objects per step; hair only in (f) and fig5', () => {
    expect(show('a')).toEqual(['edu-field-mesh']);
    expect(show('b')).toEqual(['edu-mesh', 'edu-isolines']);
    expect(show('c')).toEqual(['edu-mesh', 'edu-isolines-kept-dropped', 'edu-interpolated-rings']);
    expect(show('d')).toEqual(['edu-mesh', 'edu-rings', 'edu-correspondence', 'edu-point0', 'edu-winding']);
    expect(show('e')).toEqual(['edu-mesh', 'edu-outer-strands']);
    expect(show('f')).toEqual([]);
    expect(show('fig3')).toEqual(['edu-field-mesh']);
    expect(show('fig3', { fig3Source: 'geodesic' })).toEqual(['edu-geodesic-mesh']);
    expect(show('fig5', { plotTube: 1 })).toEqual(['edu-cross-section']);
    expect(show('seg')).toEqual(['edu-segment-mesh', 'edu-segment-axes']);
    expect(show('off')).toEqual([]);
    expect(layers.group.children).toHaveLength(0);
    expect(['a', 'b', 'c', 'd', 'e', 'fig3', 'seg'].some((s) => stepShowsHair(s as never))).toBe(false);
    expect(stepShowsHair('f') && stepShowsHair('fig5')).toBe(true);
  });

  it('a selected tube: its lines only', () => {
    show('b', { selected: 1 });
    const lines = layers.group.children.find((o) => o.name === 'edu-isolines') as THREE.LineSegments;
    expect(lines.geometry.getIndex()!.count / 2).toBe(8);
    show('e', { selected: 1 });
    const outer = layers.group.children.find((o) => o.name === 'edu-outer-strands') as THREE.LineSegments;
    expect(outer.geometry.getIndex()!.count / 2).toBe(2);
  });

  it('(a) colours every vertex by the field (NaN → −1 for "none"); fig3 B by the normalized geodesic', () => {
    show('a');
    const mesh3d = layers.group.children[0] as THREE.Mesh;
    const value = mesh3d.geometry.getAttribute('fieldValue') as THREE.BufferAttribute;
    expect([...value.array as Float32Array].map((v) => Math.round(v * 100) / 100)).toEqual([0, 0.3, 0.6, 1, 0, 0.5, 0.5, 1]);
    show('fig3', { fig3Source: 'geodesic' });
    const g = (layers.group.children[0] as THREE.Mesh).geometry.getAttribute('fieldValue') as THREE.BufferAttribute;
    expect([...g.array as Float32Array]).toEqual([0, 0.25, 0.5, 1, -1, -1, -1, -1]);
    // The cross-section ring of fig5 is the plotted tube's root ring: n segments.
    show('fig5', { plotTube: 0 });
    expect((layers.group.children[0] as THREE.LineSegments).geometry.getIndex()!.count / 2).toBe(6);
  });
});

describe('EducationLayers, segments step', () => {
  it('colours each segment of a branching tube by the palette, junctions and simple tubes grey', () => {
    const mesh = meshOf([0, 0, 0, 0, 1, 1, 1, 1]);
    const seg = new Float32Array(8).fill(NaN); seg.set([0, 0, NaN, 1], 0);
    const data = new EducationData();
    data.setMesh(mesh);
    const t0 = tubeLayers(0, 4, 6, [0, 1, 0, 0], []);
    data.groomDone([result(0, { ...t0.debug, segment: seg }), result(1, { ...t0.debug })], null);
    const layers = new EducationLayers();
    layers.show({ step: 'seg', selected: -1, fig3Source: 'field', plotTube: -1 }, data);
    const m = layers.group.children.find((o) => o.name === 'edu-segment-mesh') as THREE.Mesh;
    const rgb = [...(m.geometry.getAttribute('color') as THREE.BufferAttribute).array as Float32Array];
    const at = (v: number) => rgb.slice(3 * v, 3 * v + 3).map((x) => Math.round(x * 1000) / 1000);
    const grey = EDU_COLORS.unsegmented.map((x) => Math.round(x * 1000) / 1000);
    expect(at(0)).toEqual(at(1));
    expect(at(0)).not.toEqual(at(3));
    expect(at(2)).toEqual(grey);
    for (const v of [4, 5, 6, 7]) expect(at(v)).toEqual(grey);
  });
});

describe('EducationData', () => {
  it('keeps each tube\'s last layers across grooms that did not resend them; a failed tube drops its own', () => {
    const data = new EducationData();
    data.setMesh(meshOf([0, 0, 0, 1, 1, 1]));
    const a = debug({}), b = debug({});
    data.groomDone([result(0, a), result(1, b)], null);
    expect(data.tubes().map((t) => t.tube)).toEqual([0, 1]);
    data.groomDone([result(0, undefined), result(1, undefined)], null); // a restyle: strands only
    expect(data.tubes().map((t) => t.debug)).toEqual([a, b]);
    data.tubeArrived(result(1, undefined, 'no-valid-field'));
    expect(data.tubes().map((t) => t.tube)).toEqual([0]);
    expect(data.plotTube(-1)).toBe(0);
    expect(data.plotTube(1)).toBe(-1);
    data.setMesh(meshOf([0]));
    expect(data.tubes()).toEqual([]);
  });

  it('merges fields over the mesh and normalizes the geodesic per tube; null without any geodesic', () => {
    const data = new EducationData();
    data.setMesh(meshOf([0, 0, 1, 1]));
    const f0 = new Float32Array([0, 1, NaN, NaN]), f1 = new Float32Array([NaN, NaN, 1, 0]);
    data.groomDone([result(0, debug({ field: f0 })), result(1, debug({ field: f1 }))], null);
    expect([...data.field()!]).toEqual([0, 1, 1, 0]);
    expect(data.geodesic()).toBeNull();
    data.groomDone([result(1, debug({ field: f1, geodesic: new Float32Array([NaN, NaN, 3, 7]) }))], null);
    expect([...data.geodesic()!]).toEqual([NaN, NaN, 0, 1]);
  });
});
