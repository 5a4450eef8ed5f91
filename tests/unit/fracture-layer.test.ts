// The fracture overlay from synthetic per-tube debug layers: closed cell outlines (segments = Σ polyline lengths),
// sub-tube rings coloured by their cell through subTubeInfo, merging across tubes, and visibility.
import { describe, expect, it } from 'vitest';
import * as THREE from 'three';
import type { TubeResult } from '../../web/core/groomService';
import type { TubeStats } from '../../web/core/session';
import { cellOutlineLines, closedSegments, FractureLayer, subTubeRingLines } from '../../web/viewer/fractureLayer';
import { paletteLinear } from '../../web/viewer/palette';

type Debug = NonNullable<TubeResult['debug']>;

/** A regular polygon of n points around (cx, 0, cz) at height y. */
function polygon(n: number, cx: number, y: number, radius = 0.1): number[] {
  return Array.from({ length: n }, (_, i) => {
    const a = (2 * Math.PI * i) / n;
    return [cx + radius * Math.cos(a), y, radius * Math.sin(a)];
  }).flat();
}

function polylines(sizes: number[], make: (n: number, i: number) => number[]): { points: Float32Array; offsets: Uint32Array } {
  const offsets = [0];
  const points: number[] = [];
  sizes.forEach((n, i) => { points.push(...make(n, i)); offsets.push(offsets[offsets.length - 1] + n); });
  return { points: new Float32Array(points), offsets: new Uint32Array(offsets) };
}

function debug(over: Partial<Debug>): Debug {
  return {
    field: new Float32Array(0), isolinePoints: new Float32Array(0), isolineOffsets: new Uint32Array(0),
    isolineFlags: new Uint32Array(0), ringFlags: new Uint32Array(0), geodesic: new Float32Array(0),
    ringPoints: new Float32Array(0), ringOffsets: new Uint32Array(0), medialPoints: new Float32Array(0), medialOffsets: new Uint32Array(0),
    cellPoints: new Float32Array(0), cellOffsets: new Uint32Array(0), cellTube: new Uint32Array(0),
    segment: new Float32Array(0),
    subTubeRingPoints: new Float32Array(0), subTubeRingOffsets: new Uint32Array(0), subTubeInfo: new Uint32Array(0),
    ...over,
  };
}

/** Tube `tube`: cells of the given point counts on one section. */
function cellsOf(tube: number, sizes: number[]): Debug {
  const { points, offsets } = polylines(sizes, (n, i) => polygon(n, tube + i * 0.3, 0));
  return debug({ cellPoints: points, cellOffsets: offsets, cellTube: new Uint32Array(sizes.length).fill(tube) });
}

/** Tube `tube`: `cells` sub-tubes of `rings` rings of n points each, sub-tube k's rings contiguous. */
function subTubesOf(tube: number, cells: number, rings: number, n: number): Debug {
  const sizes = new Array(cells * rings).fill(n);
  const { points, offsets } = polylines(sizes, (m, i) => polygon(m, tube + Math.floor(i / rings) * 0.3, (i % rings) * 0.1));
  const info: number[] = [];
  for (let k = 0; k < cells; k++) info.push(tube, k, k * rings, rings);
  return debug({ subTubeRingPoints: points, subTubeRingOffsets: offsets, subTubeInfo: new Uint32Array(info) });
}

function result(tube: number, d: Debug | undefined): TubeResult {
  return { tube, stats: { id: tube, status: 'ok' } as TubeStats, debug: d };
}

/** The colour of point p. */
const colorAt = (colors: Float32Array, p: number): number[] => [...colors.subarray(3 * p, 3 * p + 3)];
const close = (a: number[], b: number[]): boolean => a.every((v, i) => Math.abs(v - b[i]) < 1e-6);

describe('cell outlines', () => {
  it('segment count is Σ polyline lengths (each outline closed), across merged tubes', () => {
    const lines = cellOutlineLines([cellsOf(0, [4, 5]), cellsOf(3, [3, 6, 7])]);
    expect(lines.index.length / 2).toBe(4 + 5 + 3 + 6 + 7);
    expect(lines.positions.length / 3).toBe(25);
    expect(lines.colors.length).toBe(lines.positions.length);
    // The first outline closes on itself: 0-1 1-2 2-3 3-0.
    expect([...lines.index.subarray(0, 8)]).toEqual([0, 1, 1, 2, 2, 3, 3, 0]);
    // The second tube's outlines are rebased after the first tube's 9 points.
    expect([...lines.index.subarray(18, 20)]).toEqual([9, 10]);
    for (let k = 0; k < lines.index.length; k++) expect(lines.index[k]).toBeLessThan(25);
  });

  it('one palette colour per (tube, cell), cells numbered in each tube\'s order', () => {
    const lines = cellOutlineLines([cellsOf(0, [4, 5]), cellsOf(3, [3, 6, 7])]);
    const starts = [0, 4, 9, 12, 18];
    const expected = [paletteLinear(0, 0), paletteLinear(0, 1), paletteLinear(3, 0), paletteLinear(3, 1), paletteLinear(3, 2)];
    const ends = [...starts.slice(1), 25];
    starts.forEach((start, i) => {
      for (let p = start; p < ends[i]; p++) expect(close(colorAt(lines.colors, p), expected[i]), `point ${p}`).toBe(true);
    });
    expect(close(expected[0], expected[1])).toBe(false);
  });

  it('an outline that repeats its first point is not closed twice', () => {
    const pts = new Float32Array([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0]);
    expect(closedSegments(pts, new Uint32Array([0, 4])).length / 2).toBe(3);
    // Degenerate outlines (< 2 points) add nothing; 2 points are one segment.
    expect(closedSegments(new Float32Array(9), new Uint32Array([0, 1, 3])).length / 2).toBe(1);
  });

  it('no fracture: nothing to draw', () => {
    const lines = cellOutlineLines([debug({}), debug({ cellOffsets: new Uint32Array([0]) })]);
    expect([lines.positions.length, lines.index.length]).toEqual([0, 0]);
  });
});

describe('sub-tube rings', () => {
  it('every ring closed, coloured by the cell subTubeInfo gives it', () => {
    const lines = subTubeRingLines([subTubesOf(2, 2, 3, 4), subTubesOf(5, 3, 2, 6)]);
    expect(lines.index.length / 2).toBe(2 * 3 * 4 + 3 * 2 * 6);
    // Tube 2: rings 0–2 are cell 0, rings 3–5 cell 1 (4 points each).
    expect(close(colorAt(lines.colors, 0), paletteLinear(2, 0))).toBe(true);
    expect(close(colorAt(lines.colors, 11), paletteLinear(2, 0))).toBe(true);
    expect(close(colorAt(lines.colors, 12), paletteLinear(2, 1))).toBe(true);
    expect(close(colorAt(lines.colors, 23), paletteLinear(2, 1))).toBe(true);
    // Tube 5 starts at point 24; its ring numbers are local to its own layer: cell 2 = rings 4–5 = points 24 + 24…35.
    expect(close(colorAt(lines.colors, 24), paletteLinear(5, 0))).toBe(true);
    expect(close(colorAt(lines.colors, 24 + 24), paletteLinear(5, 2))).toBe(true);
    expect(close(colorAt(lines.colors, 24 + 35), paletteLinear(5, 2))).toBe(true);
  });

  it('rings the table does not cover stay grey; a table running past the rings is cut', () => {
    const d = subTubesOf(0, 2, 2, 3);
    d.subTubeInfo = new Uint32Array([0, 1, 2, 9]); // only the second sub-tube, with a bogus count
    const lines = subTubeRingLines([d]);
    expect(colorAt(lines.colors, 0)).toEqual([0.35, 0.35, 0.35].map(Math.fround));
    expect(close(colorAt(lines.colors, 6), paletteLinear(0, 1))).toBe(true);
    expect(lines.index.length / 2).toBe(12);
  });
});

describe('FractureLayer', () => {
  it('builds one object per layer kind, shows them per display settings, clears', () => {
    const layer = new FractureLayer();
    const withBoth = debug({ ...cellsOf(1, [4, 4]), ...pick(subTubesOf(1, 2, 3, 4)) });
    layer.setTubes([result(0, undefined), result(1, withBoth)]);
    expect(layer.group.children.length).toBe(2);
    const [pattern, rings] = layer.group.children as THREE.LineSegments[];
    expect(pattern.geometry.getIndex()!.count).toBe(2 * 8);
    expect(rings.geometry.getIndex()!.count).toBe(2 * 24);
    expect(pattern.geometry.getAttribute('color').itemSize).toBe(3);
    expect((pattern.material as THREE.LineBasicMaterial).vertexColors).toBe(true);
    layer.setVisibility({ fracturePattern: true, subTubes: false });
    expect([pattern.visible, rings.visible]).toEqual([true, false]);
    layer.setVisibility({ fracturePattern: false, subTubes: true });
    expect([pattern.visible, rings.visible]).toEqual([false, true]);
    expect(layer.hasPattern).toBe(true);
    layer.setTubes([result(1, debug({}))]); // fracture turned off: the core sends empty layers
    expect(layer.group.children.length).toBe(0);
    expect(layer.hasPattern).toBe(false);
  });
});

function pick(d: Debug): Partial<Debug> {
  return { subTubeRingPoints: d.subTubeRingPoints, subTubeRingOffsets: d.subTubeRingOffsets, subTubeInfo: d.subTubeInfo };
}
