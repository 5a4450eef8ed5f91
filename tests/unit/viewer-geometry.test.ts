// Strand buffers → three.js geometry without copying the typed arrays, with the right segment counts, and the
// display subset's stability.
import { describe, expect, it } from 'vitest';
import * as THREE from 'three';
import type { StrandBuffers } from '../../web/core/session';
import { buildRankedSegmentIndex, createFastStrands } from '../../web/viewer/strandsFast';
import { STRAND_PERIODIC } from '../../web/io/strandData';
import { closingSegments, createShadedStrands, segmentHashes } from '../../web/viewer/strandsShaded';
import { prefixCount, rankByHash, strandHash, strandHashes } from '../../web/viewer/displaySubset';
import { DebugLayerSet, mergeFields, mergePolylines, mergeTubeFields, polylineSegments } from '../../web/viewer/debugLayers';
import { concatBuffers } from '../../web/core/strandBuffers';

/** Two strands: 3 points (tube 0) and 4 points (tube 1). */
function twoStrands(): StrandBuffers {
  const points = 7;
  const positions = new Float32Array(points * 3);
  for (let p = 0; p < points; p++) positions.set([p < 3 ? 0 : 1, p, 0], p * 3);
  return {
    positions,
    offsets: new Uint32Array([0, 3, 7]),
    tube: new Uint32Array([0, 1]),
    r: new Float32Array([0.5, 1]),
    theta: new Float32Array([0, 1]),
    flags: new Uint32Array([1, 0]),
    rootUV: new Float32Array(4),
    color: new Float32Array(6),
    clump: new Uint32Array(2),
    t: new Float32Array([0, 0.5, 1, 0, 1 / 3, 2 / 3, 1]),
    width: new Float32Array(points).fill(0.01),
  };
}

describe('fast strands (LineSegments)', () => {
  it('uses the buffers as attribute arrays without copying', () => {
    const buffers = twoStrands();
    const fast = createFastStrands(buffers);
    expect(fast.object).toBeInstanceOf(THREE.LineSegments);
    expect(fast.geometry.getAttribute('position').array).toBe(buffers.positions);
    expect(fast.geometry.getAttribute('t').array).toBe(buffers.t);
  });

  it('has (points − strands) segments, none across strands', () => {
    const buffers = twoStrands();
    const fast = createFastStrands(buffers);
    const index = fast.geometry.getIndex()!;
    expect(index.count).toBe(2 * (7 - 2));
    const pairs = new Set<string>();
    for (let i = 0; i < index.count; i += 2) pairs.add(`${index.getX(i)}-${index.getX(i + 1)}`);
    expect(pairs).toEqual(new Set(['0-1', '1-2', '3-4', '4-5', '5-6']));
    expect(pairs.has('2-3')).toBe(false);
  });

  it('display % is a draw range over the ranked index', () => {
    const buffers = twoStrands();
    const fast = createFastStrands(buffers);
    fast.setPercent(100);
    expect(fast.geometry.drawRange.count).toBe(10);
    fast.setPercent(0);
    expect(fast.geometry.drawRange.count).toBe(0);
    const [h0, h1] = fast.hashes;
    const between = (Math.min(h0, h1) + Math.max(h0, h1)) / 2 * 100;
    fast.setPercent(between);
    const first = h0 < h1 ? 2 : 3; // segments of the lower-hash strand
    expect(fast.geometry.drawRange.count).toBe(first * 2);
  });

  it('ranked index: a closed strand (STRAND_PERIODIC) gets its closing segment, last point to first', () => {
    const flags = new Uint32Array([STRAND_PERIODIC, 1]);
    const { index, ends } = buildRankedSegmentIndex(new Uint32Array([0, 3, 7]), new Uint32Array([0, 1]), flags);
    expect([...ends]).toEqual([0, 6, 12]);
    expect([...index.subarray(0, 6)]).toEqual([0, 1, 1, 2, 2, 0]);
    expect([...index.subarray(6)]).toEqual([3, 4, 4, 5, 5, 6]);
    const fast = createFastStrands({ ...twoStrands(), flags });
    fast.setPercent(100);
    expect(fast.geometry.drawRange.count).toBe(12);
  });

  it('ranked index: ends are cumulative per rank', () => {
    const { index, ends } = buildRankedSegmentIndex(new Uint32Array([0, 3, 7]), new Uint32Array([1, 0]));
    expect([...ends]).toEqual([0, 6, 10]);
    expect([...index.subarray(0, 6)]).toEqual([3, 4, 4, 5, 5, 6]);
  });
});

/** `strands` strands of 2 to 6 points over 5 tubes, every point distinct; strand 7 is a closed loop. */
function manyStrands(strands: number): StrandBuffers {
  const offsets = new Uint32Array(strands + 1);
  for (let s = 0; s < strands; s++) offsets[s + 1] = offsets[s] + 2 + (s % 5);
  const points = offsets[strands];
  const positions = new Float32Array(points * 3);
  for (let p = 0; p < points; p++) positions.set([p, p * 0.5, -p], p * 3);
  const flags = new Uint32Array(strands).fill(1);
  flags[7] = STRAND_PERIODIC;
  return {
    positions, offsets, flags,
    tube: Uint32Array.from({ length: strands }, (_, s) => Math.floor((s * 5) / strands)),
    r: new Float32Array(strands), theta: new Float32Array(strands), rootUV: new Float32Array(strands * 2),
    color: new Float32Array(strands * 3), clump: new Uint32Array(strands),
    t: Float32Array.from({ length: points }, (_, p) => p / points), width: new Float32Array(points).fill(0.01),
  };
}

/** The drawn segments as world-coordinate pairs, in draw order. */
function drawnSegments(g: THREE.BufferGeometry): string[] {
  const pos = g.getAttribute('position'), index = g.getIndex()!;
  const out: string[] = [];
  for (let i = g.drawRange.start; i < Math.min(index.count, g.drawRange.start + g.drawRange.count); i += 2) {
    const a = index.getX(i), b = index.getX(i + 1);
    out.push(`${pos.getX(a)},${pos.getY(a)},${pos.getZ(a)}-${pos.getX(b)},${pos.getY(b)},${pos.getZ(b)}`);
  }
  return out;
}

describe('fast strands at a low display %: only the shown strands are uploaded', () => {
  const buffers = manyStrands(400);
  const full = createFastStrands(buffers);

  it('draws the same segments, in the same order, as the whole buffers would', () => {
    for (const percent of [0, 3, 10, 20, 45, 80]) {
      const low = createFastStrands(buffers, full.hashes, undefined, percent);
      low.setPercent(percent);
      full.setPercent(percent);
      expect(drawnSegments(low.geometry), `${percent} %`).toEqual(drawnSegments(full.geometry));
      // Up to a third of the strands shown (half with the room to grow), the shown ones are gathered; beyond,
      // the buffers themselves are drawn.
      const gathered = low.geometry.getAttribute('position').array !== buffers.positions;
      expect(gathered, `${percent} %`).toBe(percent <= 20);
      if (gathered) expect(low.geometry.getAttribute('position').count).toBeLessThan((buffers.positions.length / 3) * 0.6);
    }
  });

  it('keeps the gathered strands while they cover what is shown, regathers when outgrown or four times too many', () => {
    const fast = createFastStrands(buffers, full.hashes, undefined, 10);
    const gathered = fast.geometry;
    fast.setPercent(12);
    expect(fast.geometry).toBe(gathered);
    fast.setPercent(4);
    expect(fast.geometry).toBe(gathered);
    fast.setPercent(40);
    expect(fast.geometry).not.toBe(gathered);
    full.setPercent(40);
    expect(drawnSegments(fast.geometry)).toEqual(drawnSegments(full.geometry));
    fast.setPercent(100);
    expect(fast.geometry.getAttribute('position').array).toBe(buffers.positions);
    full.setPercent(100);
    expect(drawnSegments(fast.geometry)).toEqual(drawnSegments(full.geometry));
  });

  it('a closed strand keeps its closing segment, and per-point colours follow their points', () => {
    const colors = new Uint8Array((buffers.positions.length / 3) * 4);
    for (let p = 0; p < colors.length / 4; p++) colors.set([p & 255, (p >> 8) & 255, 7, 255], 4 * p);
    const fast = createFastStrands(buffers, full.hashes, undefined, 20);
    fast.setStrandColors(colors);
    fast.setPercent(20);
    const pos = fast.geometry.getAttribute('position'), col = fast.geometry.getAttribute('strandColor') as THREE.BufferAttribute;
    for (let v = 0; v < pos.count; v++) {
      const p = pos.getX(v);  // the buffers' point index (x = p)
      expect([...(col.array as Uint8Array).subarray(4 * v, 4 * v + 4)]).toEqual([p & 255, (p >> 8) & 255, 7, 255]);
    }
    // Strand 7 (points offsets[7] … offsets[8] − 1) is a loop: last point to first, when shown.
    const shown = drawnSegments(fast.geometry);
    const first = buffers.offsets[7], last = buffers.offsets[8] - 1;
    const closing = `${last},${last * 0.5},${-last}-${first},${first * 0.5},${-first}`;
    full.setPercent(20);
    expect(shown.includes(closing)).toBe(drawnSegments(full.geometry).includes(closing));
  });
});

describe('shaded strands (instanced ribbons)', () => {
  it('a closed strand (STRAND_PERIODIC) gets a closing ribbon, last point to first, in a child mesh', () => {
    const buffers = { ...twoStrands(), flags: new Uint32Array([1, STRAND_PERIODIC]) };
    expect(closingSegments(buffers.offsets, buffers.flags)).toEqual({
      strand: new Uint32Array([1]), last: new Uint32Array([6]), first: new Uint32Array([3]),
    });
    const shaded = createShadedStrands(buffers);
    expect(shaded.geometry.instanceCount).toBe(6); // the buffer views are unchanged
    expect(shaded.object.children).toHaveLength(1);
    const child = shaded.object.children[0] as THREE.Mesh<THREE.InstancedBufferGeometry>;
    expect(child.material).toBe(shaded.material);
    expect(child.geometry.instanceCount).toBe(1);
    expect([...(child.geometry.getAttribute('aStart').array as Float32Array)]).toEqual([1, 6, 0]);
    expect([...(child.geometry.getAttribute('aEnd').array as Float32Array)]).toEqual([1, 3, 0]);
    shaded.setStrandColors(new Uint8Array(7 * 4).map((_, i) => i));
    expect([...(child.geometry.getAttribute('strandColor').array as Uint8Array)]).toEqual([24, 25, 26, 27]);
    expect(createShadedStrands(twoStrands()).object.children).toHaveLength(0); // open strands: no child
  });

  it('one instance per point pair, attributes viewing the buffers themselves', () => {
    const buffers = twoStrands();
    const shaded = createShadedStrands(buffers);
    expect(shaded.geometry.instanceCount).toBe(6);
    const start = shaded.geometry.getAttribute('aStart') as THREE.InterleavedBufferAttribute;
    const end = shaded.geometry.getAttribute('aEnd') as THREE.InterleavedBufferAttribute;
    expect(start.data.array).toBe(buffers.positions);
    expect(end.data).toBe(start.data);
    expect(end.offset).toBe(3);
    expect((shaded.geometry.getAttribute('tStart') as THREE.InterleavedBufferAttribute).data.array).toBe(buffers.t);
    expect((shaded.geometry.getAttribute('wEnd') as THREE.InterleavedBufferAttribute).data.array).toBe(buffers.width);
    expect(shaded.geometry.getIndex()!.count).toBe(6);
  });

  it('hides the segment between strands', () => {
    const buffers = twoStrands();
    const hashes = strandHashes(buffers.tube);
    const seg = segmentHashes(buffers.offsets, hashes);
    expect(seg.length).toBe(6);
    expect(seg[2]).toBe(2); // point 2 (last of strand 0) → point 3 (root of strand 1)
    expect([seg[0], seg[1]]).toEqual([hashes[0], hashes[0]]);
    expect([seg[3], seg[4], seg[5]]).toEqual([hashes[1], hashes[1], hashes[1]]);
  });
});

describe('display subset', () => {
  const tubes = new Uint32Array(20000);
  for (let s = 0; s < tubes.length; s++) tubes[s] = Math.floor(s / 4000);
  const hashes = strandHashes(tubes);

  it('the subset at 30 % contains the subset at 20 %', () => {
    const at20 = new Set<number>(), at30 = new Set<number>();
    for (let s = 0; s < hashes.length; s++) {
      if (hashes[s] < 0.2) at20.add(s);
      if (hashes[s] < 0.3) at30.add(s);
    }
    for (const s of at20) expect(at30.has(s)).toBe(true);
    expect(at20.size / hashes.length).toBeGreaterThan(0.18);
    expect(at20.size / hashes.length).toBeLessThan(0.22);
    // the draw-range form: prefixes of one order
    const order = rankByHash(hashes);
    const first20 = new Set(order.subarray(0, at20.size));
    expect(first20).toEqual(at20);
  });

  it('ranks by ascending hash, ties by strand index, as a comparator sort does (0 and values just below 1 too)', () => {
    const h = new Float32Array(5000);
    for (let s = 0; s < h.length; s++) h[s] = s % 7 === 0 ? 0.5 : s % 11 === 0 ? 0 : s % 13 === 0 ? 0.99999994 : Math.fround(strandHash(9, s));
    const expected = Array.from(h.keys()).sort((a, b) => h[a] - h[b] || a - b);
    expect([...rankByHash(h)]).toEqual(expected);
    expect([...rankByHash(h.subarray(1000, 1010))]).toEqual(Array.from({ length: 10 }, (_, i) => i).sort((a, b) => h[1000 + a] - h[1000 + b] || a - b));
  });

  it('ranks as a comparator sort does for a groom\'s worth of strands, and for hashes whose bits cannot be radix-sorted', () => {
    // 300,000 strands of 75 tubes (the radix passes cover every digit), with ties; then a negative and a NaN.
    const tubes = new Uint32Array(300_000);
    for (let s = 0; s < tubes.length; s++) tubes[s] = Math.floor(s / 4000);
    const h = strandHashes(tubes);
    for (let s = 0; s < h.length; s += 97) h[s] = h[s + 1];
    const byComparator = (x: Float32Array) => Uint32Array.from(Array.from(x.keys()).sort((a, b) => x[a] - x[b] || a - b));
    expect(rankByHash(h)).toEqual(byComparator(h));
    const odd = Float32Array.of(0.5, -0.25, 0.125, 0.5, 0, 1, 0.125);
    expect([...rankByHash(odd)]).toEqual([1, 4, 2, 6, 0, 3, 5]);
    expect(rankByHash(new Float32Array(0))).toHaveLength(0);
  });

  it('depends on (tube, index in tube), not on other tubes', () => {
    const alone = strandHashes(new Uint32Array(4000).fill(3));
    expect([...alone.subarray(0, 50)]).toEqual([...hashes.subarray(3 * 4000, 3 * 4000 + 50)]);
  });

  it('is evenly spread per tube', () => {
    for (let t = 0; t < 5; t++) {
      let shown = 0;
      for (let s = t * 4000; s < (t + 1) * 4000; s++) if (hashes[s] < 0.5) shown++;
      expect(shown / 4000).toBeGreaterThan(0.45);
      expect(shown / 4000).toBeLessThan(0.55);
    }
  });
});

describe('debug layers and buffer helpers', () => {
  it('polyline segments, open and closed', () => {
    expect([...polylineSegments(new Uint32Array([0, 3, 5]), false)]).toEqual([0, 1, 1, 2, 3, 4]);
    expect([...polylineSegments(new Uint32Array([0, 3, 5]), true)]).toEqual([0, 1, 1, 2, 2, 0, 3, 4]);
  });

  it('merges per-tube polylines and fields', () => {
    const a = { points: new Float32Array(6), offsets: new Uint32Array([0, 2]) };
    const b = { points: new Float32Array(9), offsets: new Uint32Array([0, 1, 3]) };
    const m = mergePolylines([a, b]);
    expect(m.points.length).toBe(15);
    expect([...m.offsets]).toEqual([0, 2, 3, 5]);
    const f = mergeFields([new Float32Array([0, NaN, NaN]), new Float32Array([NaN, 0.5, NaN])], 3);
    expect(f[0]).toBe(0);
    expect(f[1]).toBe(0.5);
    expect(Number.isNaN(f[2])).toBe(true);
    // Through vertexTube: vertex v reads its own tube's field (tube 9 has none: NaN), whatever the others hold.
    const byTube = mergeTubeFields([
      { tube: 4, values: new Float32Array([0.25, 7, NaN, 0.75]) },
      { tube: 2, values: new Float32Array([7, 0.5, 7, 7]) },
    ], new Uint32Array([4, 2, 9, 4]));
    expect([...byTube]).toEqual([0.25, 0.5, NaN, 0.75]);
  });

  it('root/tip markers share the strand positions, built when first shown', () => {
    const buffers = twoStrands();
    const layers = new DebugLayerSet();
    layers.setStrands(buffers);
    expect(layers.group.children).toHaveLength(0); // off by default: nothing built
    layers.setVisibility({ isolines: false, rings: false, medialAxes: false, rootTipMarkers: true });
    const points = layers.group.children.filter((c): c is THREE.Points => c instanceof THREE.Points);
    expect(points).toHaveLength(2);
    expect(points[0].geometry.getAttribute('position').array).toBe(buffers.positions);
    expect([...points[0].geometry.getIndex()!.array]).toEqual([0, 3]);
    expect([...points[1].geometry.getIndex()!.array]).toEqual([2, 6]);
  });

  it('isolines and rings of every tube merge into one layer each, built only when shown, dropped by a new groom', () => {
    const layers = new DebugLayerSet();
    const tube = (id: number, x: number) => ({
      tube: id,
      debug: {
        isolinePoints: new Float32Array([x, 0, 0, x, 1, 0, x, 2, 0]), isolineOffsets: new Uint32Array([0, 3]),
        ringPoints: new Float32Array([x, 0, 0, x + 1, 0, 0, x, 0, 1]), ringOffsets: new Uint32Array([0, 3]),
        medialPoints: new Float32Array(0), medialOffsets: new Uint32Array([0]),
      },
    }) as unknown as Parameters<DebugLayerSet['setTubes']>[0][number];
    layers.setTubes([tube(0, 0), tube(3, 10)]);
    expect(layers.group.children).toHaveLength(0);
    layers.setVisibility({ isolines: true, rings: true, medialAxes: true, rootTipMarkers: false });
    const lines = layers.group.children as THREE.LineSegments[];
    expect(lines).toHaveLength(2); // no medial axes: no layer
    const [iso, rings] = lines;
    expect([...(iso.geometry.getAttribute('position').array as Float32Array)].filter((_, i) => i % 3 === 0)).toEqual([0, 0, 0, 10, 10, 10]);
    expect([...iso.geometry.getIndex()!.array]).toEqual([0, 1, 1, 2, 3, 4, 4, 5]); // open polylines
    expect(rings.geometry.getIndex()!.count).toBe(12); // closed: 3 segments per ring
    layers.setTubes([tube(0, 5)]);
    expect((layers.group.children[0] as THREE.LineSegments).geometry.getAttribute('position').array[0]).toBe(5);
  });

  it('concatenates strand buffers with rebased offsets', () => {
    const a = twoStrands(), b = twoStrands();
    const c = concatBuffers([a, b]);
    expect([...c.offsets]).toEqual([0, 3, 7, 10, 14]);
    expect(c.positions.length).toBe(42);
    expect([...c.tube]).toEqual([0, 1, 0, 1]);
    expect(c.t[7]).toBe(0);
  });
});

describe('bounds (web/viewer/bounds.ts)', () => {
  it('geometrySphere is computeBoundingSphere, boxSphere the box\'s sphere, from typed-array passes', async () => {
    const THREE = await import('three');
    const { boxSphere, geometrySphere, setBoundingSphere } = await import('../../web/viewer/bounds');
    const p = new Float32Array(3000).map((_, i) => Math.sin(i * 12.9898) * 43.7 + (i % 3) * 5);
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(p, 3));
    g.computeBoundingSphere();
    const ours = geometrySphere(p)!;
    expect(ours.center.toArray()).toEqual(g.boundingSphere!.center.toArray());
    expect(ours.radius).toBeCloseTo(g.boundingSphere!.radius, 12);
    const box = new THREE.Box3().setFromBufferAttribute(g.getAttribute('position') as InstanceType<typeof THREE.BufferAttribute>);
    expect(boxSphere(p)!.radius).toBe(box.getBoundingSphere(new THREE.Sphere()).radius);
    const h = new THREE.BufferGeometry();
    setBoundingSphere(h, p);
    expect(h.boundingSphere!.radius).toBe(ours.radius);
    expect(geometrySphere(new Float32Array(0))).toBeNull();
  });

  it('sphereSteps computes the same spheres in several steps, then both answer from its cache', async () => {
    const { boxSphere, geometrySphere, sphereSteps } = await import('../../web/viewer/bounds');
    const make = () => new Float32Array(3000).map((_, i) => Math.cos(i * 7.31) * 11 + (i % 3));
    const once = geometrySphere(make())!;
    const p = make();
    const steps = sphereSteps(p, 64);
    let yields = 0;
    while (!steps.next().done) yields++;
    expect(yields).toBe(2 * (Math.ceil(1000 / 64) - 1)); // box pass, then farthest-point pass
    p.fill(0); // from the cache now, not the values
    expect(geometrySphere(p)!.center.toArray()).toEqual(once.center.toArray());
    expect(geometrySphere(p)!.radius).toBe(once.radius);
    expect(boxSphere(p)!.radius).toBeGreaterThan(0);
  });
});

describe('shownStrandBuffers (web/viewer/previewRibbons.ts: the shaded preview\'s strands)', () => {
  it('gathers the ranked strands in rank order around the expanded points: offsets, per-strand arrays, widths, hashes', async () => {
    const { shownStrandBuffers } = await import('../../web/viewer/previewRibbons');
    // Three strands of 2, 3 and 4 points; per-strand values tag the strand, widths tag the point.
    const counts = [2, 3, 4];
    const offsets = Uint32Array.from([0, 2, 5, 9]);
    const b = {
      positions: new Float32Array(27), offsets, t: new Float32Array(9), width: Float32Array.from({ length: 9 }, (_, i) => 100 + i),
      tube: Uint32Array.from([7, 8, 9]), r: Float32Array.from([0.1, 0.2, 0.3]), theta: Float32Array.from([1, 2, 3]),
      flags: Uint32Array.from([0, 8, 1]), rootUV: Float32Array.from([0, 1, 2, 3, 4, 5]), color: Float32Array.from([0, 1, 2, 3, 4, 5, 6, 7, 8]),
      clump: Uint32Array.from([4, 5, 6]),
    };
    const hashes = Float32Array.from([0.5, 0.25, 0.75]);
    const order = Uint32Array.from([2, 0, 1]);  // rank → strand
    const positions = Float32Array.from({ length: (4 + 2) * 3 }, (_, i) => i);
    const t = Float32Array.from({ length: 6 }, (_, i) => i / 10);
    const shown = shownStrandBuffers(b, hashes, order, 2, positions, t);
    expect([...shown.buffers.offsets]).toEqual([0, counts[2], counts[2] + counts[0]]);
    expect(shown.buffers.positions).toBe(positions);
    expect(shown.buffers.t).toBe(t);
    expect([...shown.buffers.width]).toEqual([105, 106, 107, 108, 100, 101]);
    expect([...shown.buffers.tube]).toEqual([9, 7]);
    expect([...shown.buffers.flags]).toEqual([1, 0]);
    expect([...shown.buffers.clump]).toEqual([6, 4]);
    expect([...shown.buffers.rootUV]).toEqual([4, 5, 0, 1]);
    expect([...shown.buffers.color]).toEqual([6, 7, 8, 0, 1, 2]);
    expect([...shown.buffers.r]).toEqual([Math.fround(0.3), Math.fround(0.1)]);
    expect([...shown.hashes]).toEqual([0.75, 0.5]);
    // The points must be the shown strands': 6 here.
    expect(() => shownStrandBuffers(b, hashes, order, 2, new Float32Array(15), new Float32Array(5))).toThrow(/6 points/);
    expect(() => shownStrandBuffers(b, hashes, order, 4, positions, t)).toThrow(RangeError);
    expect(shownStrandBuffers(b, hashes, order, 0, new Float32Array(0), new Float32Array(0)).buffers.offsets.length).toBe(1);
  });
});

describe('bounds from the workers\' boxes (web/viewer/bounds.ts, web/core/positionsBox.ts)', () => {
  it('a remembered box stands in for the pass: boxSteps takes no step, and boxSphere and setBoxSphere are the box\'s sphere', async () => {
    const THREE = await import('three');
    const { boxSphere, boxSteps, setBoxSphere } = await import('../../web/viewer/bounds');
    const { boxOf, rememberBox } = await import('../../web/core/positionsBox');
    const p = new Float32Array(3000).map((_, i) => Math.sin(i * 3.1) * 9 + (i % 3) * 2);
    const expected = boxSphere(new Float32Array(p))!;  // a copy: its own pass
    rememberBox(p, boxOf(p));
    p.fill(0);  // the answers below come from the remembered box, not from the values
    const steps = boxSteps(p, 64);
    let yields = 0;
    while (!steps.next().done) yields++;
    expect(yields).toBe(0);
    expect(boxSphere(p)!.center.toArray()).toEqual(expected.center.toArray());
    expect(boxSphere(p)!.radius).toBe(expected.radius);
    const g = new THREE.BufferGeometry();
    setBoxSphere(g, p);
    expect(g.boundingSphere!.radius).toBe(expected.radius);
    // Every point lies in it (the hair's culling sphere is a bound, if looser than three's).
    const q = new Float32Array(3000).map((_, i) => Math.cos(i * 1.7) * 5 - (i % 3));
    const sphere = boxSphere(q)!;
    for (let i = 0; i < q.length; i += 3) {
      expect(Math.hypot(q[i] - sphere.center.x, q[i + 1] - sphere.center.y, q[i + 2] - sphere.center.z)).toBeLessThanOrEqual(sphere.radius * (1 + 1e-12));
    }
    // The worker's sphere of the mesh (sphereOf) is three's and the viewer's own, to the bit, NaN points included.
    const { sphereOf, isSphere } = await import('../../web/core/positionsBox');
    const { geometrySphere } = await import('../../web/viewer/bounds');
    const m = new Float32Array(3003).map((_, i) => (i === 50 ? NaN : Math.sin(i * 0.77) * 31 + (i % 3) * 7));
    const worker = sphereOf(m)!;
    const viewer = geometrySphere(new Float32Array(m))!;
    expect(worker.slice(0, 3)).toEqual(viewer.center.toArray());
    expect(worker[3]).toBe(viewer.radius);
    const clean = m.filter((_, i) => i < 48 || i > 50);  // three's own pass, without the point with a NaN
    const tg = new THREE.BufferGeometry();
    tg.setAttribute('position', new THREE.BufferAttribute(new Float32Array(clean), 3));
    tg.computeBoundingSphere();
    expect(worker[3]).toBeCloseTo(tg.boundingSphere!.radius, 9);
    expect(isSphere(worker)).toBe(true);
    expect(sphereOf(new Float32Array(0))).toBeNull();
    for (const bad of [undefined, [0, 0, 0], [0, 0, 0, -1], [0, 0, NaN, 1], [0, 0, 0, Infinity]]) expect(isSphere(bad)).toBe(false);
    // No points: no sphere (an empty box remembered, too).
    const none = new Float32Array(0);
    rememberBox(none, boxOf(none));
    expect(boxSphere(none)).toBeNull();
  });
});

describe('vertexNormals (web/core/normals.ts, made in the worker)', () => {
  it('are byte for byte three.js computeVertexNormals, a repeated corner and an unused vertex included', async () => {
    const { vertexNormals } = await import('../../web/core/normals');
    const positions = new Float32Array(60).map((_, i) => Math.cos(i * 1.7) * 3 + (i % 3));
    const triangles = new Uint32Array([0, 1, 2, 2, 1, 3, 4, 5, 6, 6, 6, 7, 8, 9, 10, 10, 11, 8, 12, 13, 14, 3, 15, 16, 16, 17, 18]);
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    g.setIndex(new THREE.BufferAttribute(triangles, 1));
    g.computeVertexNormals();
    const theirs = g.getAttribute('normal').array as Float32Array;
    const ours = vertexNormals(positions, triangles);
    expect(Buffer.from(ours.buffer).equals(Buffer.from(theirs.buffer))).toBe(true);
    expect([...ours.subarray(57, 60)]).toEqual([0, 0, 0]); // vertex 19 is in no triangle
  });
});

describe('big hair built between frames (HairView.setBuffersInSlices)', () => {
  it('gives the same lines as the one-task build, in several slices, and a newer setBuffers wins', async () => {
    const { HairView } = await import('../../web/viewer/hairView');
    const { defaultDisplay } = await import('../../web/app/state/state');
    const { makeStrands } = await import('./support/syntheticStrands');
    const specs = Array.from({ length: 40000 }, (_, s) => ({ tube: s % 37, points: 3 + (s % 5) }));
    const buffers = { clump: new Uint32Array(specs.length), ...makeStrands(specs) } as StrandBuffers;
    const display = { ...defaultDisplay(), mode: 'fast' as const, percent: 100 };

    const whole = new HairView(display);
    whole.setBuffers(buffers);
    const wholeIndex = (whole.group.children[0] as THREE.LineSegments).geometry.getIndex()!.array;

    const sliced = new HairView(display);
    await sliced.setBuffersInSlices(buffers, 0, 0);
    const slicedIndex = (sliced.group.children[0] as THREE.LineSegments).geometry.getIndex()!.array;
    expect(Buffer.from(slicedIndex.buffer).equals(Buffer.from(wholeIndex.buffer))).toBe(true);
    expect(sliced.current).toBe(buffers);
    // The steps: one after the rank order, one per 16,384 strands of the index (40,000 strands: 2).
    const { fastStrandsIndexSteps } = await import('../../web/viewer/strandsFast');
    const steps = fastStrandsIndexSteps(buffers, strandHashes(buffers.tube));
    let yields = 0;
    while (!steps.next().done) yields++;
    expect(yields).toBe(3);

    // With sliceMs 0 each step is a turn of the event loop, in which a newer setBuffers supersedes the build.
    const { macrotask } = await import('../../web/core/macrotask');
    const later = new HairView(display);
    const first = later.setBuffersInSlices(buffers, 0, 0);
    await macrotask();
    later.setBuffers(null);
    await first;
    expect(later.current).toBeNull();
    expect(later.group.children.length).toBe(0);
  });

  it('a restyle that keeps the tube array keeps the rank order: the same lines as a fresh build of the new buffers', async () => {
    const { HairView } = await import('../../web/viewer/hairView');
    const { defaultDisplay } = await import('../../web/app/state/state');
    const { makeStrands } = await import('./support/syntheticStrands');
    const specs = Array.from({ length: 20000 }, (_, s) => ({ tube: s % 23, points: 3 + (s % 4) }));
    const before = { clump: new Uint32Array(specs.length), ...makeStrands(specs) } as StrandBuffers;
    // The pool's restyle: new positions, the same offsets and tube arrays (the same objects).
    const after = { ...before, positions: before.positions.map((v) => v * 1.5) } as StrandBuffers;
    for (const percent of [100, 10]) {
      const display = { ...defaultDisplay(), mode: 'fast' as const, percent };
      const kept = new HairView(display);
      await kept.setBuffersInSlices(before, 0, 0);
      await kept.setBuffersInSlices(after, 0, 0);
      const fresh = new HairView(display);
      await fresh.setBuffersInSlices(after, 0, 0);
      const a = (kept.group.children[0] as THREE.LineSegments).geometry;
      const b = (fresh.group.children[0] as THREE.LineSegments).geometry;
      expect(Buffer.from(a.getIndex()!.array.buffer).equals(Buffer.from(b.getIndex()!.array.buffer))).toBe(true);
      const pa = a.getAttribute('position').array as Float32Array;
      const pb = b.getAttribute('position').array as Float32Array;
      expect(Buffer.from(pa.buffer, pa.byteOffset, pa.byteLength).equals(Buffer.from(pb.buffer, pb.byteOffset, pb.byteLength))).toBe(true);
      // and not the old points
      const old = new HairView(display);
      await old.setBuffersInSlices(before, 0, 0);
      const po = (old.group.children[0] as THREE.LineSegments).geometry.getAttribute('position').array as Float32Array;
      expect(Buffer.from(pa.buffer, pa.byteOffset, pa.byteLength).equals(Buffer.from(po.buffer, po.byteOffset, po.byteLength))).toBe(false);
    }
  });

  it('at a low display % gathers the shown strands between frames too: the same vertices and index as in one task', async () => {
    const { HairView } = await import('../../web/viewer/hairView');
    const { defaultDisplay } = await import('../../web/app/state/state');
    const { makeStrands } = await import('./support/syntheticStrands');
    const { fastStrandsIndexSteps, gatherRankedPrefix } = await import('../../web/viewer/strandsFast');
    const specs = Array.from({ length: 30000 }, (_, s) => ({ tube: Math.floor(s / 3000), points: 2 + (s % 4) }));
    const buffers = { clump: new Uint32Array(specs.length), ...makeStrands(specs) } as StrandBuffers;
    const display = { ...defaultDisplay(), mode: 'fast' as const, percent: 20 };
    const whole = new HairView(display);
    whole.setBuffers(buffers);
    const sliced = new HairView(display);
    await sliced.setBuffersInSlices(buffers, 0, 0);
    const geometry = (v: InstanceType<typeof HairView>) => (v.group.children[0] as THREE.LineSegments).geometry;
    for (const name of ['position', 't']) {
      expect([...(geometry(sliced).getAttribute(name).array as Float32Array)]).toEqual([...(geometry(whole).getAttribute(name).array as Float32Array)]);
    }
    expect([...geometry(sliced).getIndex()!.array]).toEqual([...geometry(whole).getIndex()!.array]);
    expect(geometry(sliced).drawRange.count).toBe(geometry(whole).drawRange.count);
    // The steps: after the rank order, then one per 4,096 strands gathered (1.5 × the ~6,000 shown: 2 more).
    const hashes = strandHashes(buffers.tube);
    const shown = prefixCount(hashes, rankByHash(hashes), 20);
    expect(shown).toBeGreaterThan(5500);
    expect(shown).toBeLessThan(6500);
    const steps = fastStrandsIndexSteps(buffers, hashes, 20);
    let yields = 0;
    let step = steps.next();
    for (; !step.done; step = steps.next()) yields++;
    const built = step.value;
    expect(built.index).toBeUndefined();
    expect(built.prefix!.strands).toBe(Math.ceil(shown * 1.5));
    expect(yields).toBe(1 + Math.floor((built.prefix!.strands - 1) / 4096));
    expect([...built.prefix!.positions]).toEqual([...gatherRankedPrefix(buffers, built.order, built.prefix!.strands, null).positions]);
  });
});

describe('the strand cap (a software renderer)', () => {
  it('holds display % to the cap, says so, and lets go below it', async () => {
    const { HairView } = await import('../../web/viewer/hairView');
    const { defaultDisplay } = await import('../../web/app/state/state');
    const display = { ...defaultDisplay(), mode: 'fast' as const, percent: 50 };
    const view = new HairView(display);
    const notes: Array<string | null> = [];
    view.strandCap = 40;
    view.onCapNote = (n) => notes.push(n);
    const buffers = manyStrands(400);
    view.setBuffers(buffers);
    const drawnStrands = () => {
      const lines = view.group.children[0] as THREE.LineSegments;
      return new Set(drawnSegments(lines.geometry).map((s) => {
        const p = Number(s.split(',')[0]);  // x = the buffers' point index
        let k = 0;
        while (buffers.offsets[k + 1] <= p) k++;
        return k;
      })).size;
    };
    // The cap sets the display % (10 % here): the hash picks about that share, 38 of 400 for these strands.
    expect(drawnStrands()).toBe(shownUncapped(buffers, 10));
    expect(drawnStrands()).toBeGreaterThan(30);
    expect(drawnStrands()).toBeLessThanOrEqual(50);
    expect(notes.at(-1)).toBe('Software rendering: drawing about 40 of 400 strands (10 % instead of 50 %); more would take seconds a frame. ' +
      'Exports and the checksum hold every strand.');
    display.percent = 5;
    view.apply();
    expect(notes.at(-1)).toBeNull();
    expect(drawnStrands()).toBe(shownUncapped(buffers, 5));
  });
});

/** Strands shown at `percent` by the uncapped renderer. */
function shownUncapped(buffers: StrandBuffers, percent: number): number {
  const fast = createFastStrands(buffers);
  fast.setPercent(percent);
  const ends = new Set<number>();
  for (const s of drawnSegments(fast.geometry)) ends.add(Number(s.split(',')[0]));
  let strands = 0;
  for (let k = 0; k + 1 < buffers.offsets.length; k++) {
    for (let p = buffers.offsets[k]; p < buffers.offsets[k + 1]; p++) if (ends.has(p)) { strands++; break; }
  }
  return strands;
}
