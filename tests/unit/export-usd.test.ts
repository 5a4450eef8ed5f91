// The .usda exporter, read back with an independent parser (support/usdaReader.ts): stage metadata, one linear
// BasisCurves per tube, topology, bit-exact float32 values, interpolation vs array lengths, extent, Blender's root
// UV, the Unreal groom primvars, guides, options, errors, and the chunked / async / progress plumbing.
import { describe, expect, it } from 'vitest';
import { CHUNK_CHARS, MAX_PART_CHARS } from '../../web/io/chunks';
import { exportUsd, exportUsdChunks, exportUsdChunksAsync, generateUsdChunks } from '../../web/io/exportUsd';
import { STRAND_PERIODIC } from '../../web/io/strandData';
import { makeStrands, sampleSpecs, type Strands } from './support/syntheticStrands';
import { allPrims, findPrim, parseUsda, type UsdAttribute, type UsdPrim, type UsdValue } from './support/usdaReader';

/** Strands of each tube as the test expects them: id → strand indices with ≥ 2 points, in buffer order. */
function expectedTubes(buffers: Strands): Map<number, number[]> {
  const out = new Map<number, number[]>();
  for (let s = 0; s < buffers.tube.length; s++) {
    if (buffers.offsets[s + 1] - buffers.offsets[s] < 2) continue;
    const list = out.get(buffers.tube[s]) ?? [];
    list.push(s);
    out.set(buffers.tube[s], list);
  }
  return new Map([...out].sort((a, b) => a[0] - b[0]));
}

function attr(prim: UsdPrim, name: string): UsdAttribute {
  const a = prim.attributes.get(name);
  if (!a) throw new Error(`${prim.path} has no ${name}`);
  return a;
}

/** An array attribute's values flattened to numbers (tuples expanded). */
function numbers(value: UsdValue | undefined): number[] {
  if (!Array.isArray(value)) throw new Error('not an array');
  return value.flat(2).map((v) => {
    if (typeof v !== 'number') throw new Error(`not a number: ${String(v)}`);
    return v;
  });
}

/** Exact float32 equality of parsed decimals and buffer values (Object.is: -0 and NaN stay honest). */
function expectFloat32(actual: number[], expected: ArrayLike<number>): void {
  expect(actual.length).toBe(expected.length);
  const mismatch = actual.findIndex((v, i) => !Object.is(Math.fround(v), expected[i]) && !(v === 0 && expected[i] === 0));
  expect(mismatch, `first mismatch at ${mismatch}: ${actual[mismatch]} vs ${expected[mismatch]}`).toBe(-1);
}

function gather(values: ArrayLike<number>, strands: number[], size: number): number[] {
  return strands.flatMap((s) => Array.from({ length: size }, (_, k) => values[size * s + k]));
}

function gatherPoints(values: ArrayLike<number>, buffers: Strands, strands: number[], size: number): number[] {
  const out: number[] = [];
  for (const s of strands) for (let p = buffers.offsets[s]; p < buffers.offsets[s + 1]; p++) for (let k = 0; k < size; k++) out.push(values[size * p + k]);
  return out;
}

describe('USD export', () => {
  const buffers = makeStrands(sampleSpecs(), { clump: true });
  const layer = parseUsda(exportUsd(buffers));
  const tubes = expectedTubes(buffers);
  const root = findPrim(layer, '/hairtubes')!;

  it('writes a usda 1.0 layer: Y up, centimetres, defaultPrim, a GroomAPI Xform root', () => {
    expect(layer.version).toBe('1.0');
    expect(layer.metadata.defaultPrim.value).toBe('hairtubes');
    expect(layer.metadata.upAxis.value).toBe('Y');
    expect(layer.metadata.metersPerUnit.value).toBe(0.01);
    expect(layer.prims.map((p) => p.path)).toEqual(['/hairtubes']);
    expect(root.typeName).toBe('Xform');
    expect(root.metadata.apiSchemas).toEqual({ listOp: 'prepend', value: ['GroomAPI'] });
  });

  it('one linear, nonperiodic BasisCurves prim per tube, ids ascending', () => {
    expect(root.children.map((p) => p.name)).toEqual([...tubes.keys()].map((id) => `tube_${id}`));
    for (const prim of root.children) {
      expect(prim.specifier).toBe('def');
      expect(prim.typeName).toBe('BasisCurves');
      expect(attr(prim, 'type')).toMatchObject({ typeName: 'token', variability: 'uniform', isArray: false, value: 'linear' });
      expect(attr(prim, 'wrap')).toMatchObject({ typeName: 'token', variability: 'uniform', value: 'nonperiodic' });
    }
  });

  it('a ring tube (closed strands, STRAND_PERIODIC) is a periodic prim; the points are not repeated', () => {
    const ring = makeStrands([{ tube: 0, points: 4 }, { tube: 0, points: 4 }, { tube: 3, points: 3 }]);
    ring.flags = Uint32Array.from([STRAND_PERIODIC | 1, STRAND_PERIODIC, 1]);
    const prims = findPrim(parseUsda(exportUsd(ring)), '/hairtubes')!.children;
    expect(prims.map((p) => [p.name, attr(p, 'wrap').value])).toEqual([['tube_0', 'periodic'], ['tube_3', 'nonperiodic']]);
    expect(numbers(attr(prims[0], 'curveVertexCounts').value)).toEqual([4, 4]);
    expect((attr(prims[0], 'points').value as UsdValue[]).length).toBe(8);
  });

  it('topology: curveVertexCounts sum to the points, points equal the float32 buffers exactly', () => {
    for (const [id, strands] of tubes) {
      const prim = findPrim(layer, `/hairtubes/tube_${id}`)!;
      const counts = attr(prim, 'curveVertexCounts');
      expect(counts).toMatchObject({ typeName: 'int', isArray: true });
      expect(numbers(counts.value)).toEqual(strands.map((s) => buffers.offsets[s + 1] - buffers.offsets[s]));
      const points = attr(prim, 'points');
      expect(points).toMatchObject({ typeName: 'point3f', isArray: true });
      expect((points.value as UsdValue[]).every((p) => Array.isArray(p) && p.length === 3)).toBe(true);
      const sum = numbers(counts.value).reduce((a, b) => a + b, 0);
      expect((points.value as UsdValue[]).length).toBe(sum);
      expectFloat32(numbers(points.value), gatherPoints(buffers.positions, buffers, strands, 3));
    }
  });

  it('every array with an interpolation has the length it implies (vertex = points, uniform = curves, constant = 1)', () => {
    let checked = 0;
    for (const prim of root.children) {
      const curves = (attr(prim, 'curveVertexCounts').value as UsdValue[]).length;
      const points = (attr(prim, 'points').value as UsdValue[]).length;
      for (const a of prim.attributes.values()) {
        if (a.name.startsWith('primvars:')) expect(a.metadata.interpolation, a.name).toBeDefined();
        const interpolation = a.metadata.interpolation?.value;
        if (interpolation === undefined) continue;
        const wanted = { vertex: points, varying: points, uniform: curves, constant: 1 }[interpolation as string];
        expect(wanted, `${prim.path}.${a.name}: interpolation ${String(interpolation)}`).toBeDefined();
        expect((a.value as UsdValue[]).length, `${prim.path}.${a.name}`).toBe(wanted);
        checked++;
      }
    }
    expect(checked).toBe(root.children.length * 10);
  });

  it('widths (vertex diameters), displayColor, st, surface_uv_coordinate and the groom primvars carry the buffer values', () => {
    for (const [id, strands] of tubes) {
      const prim = findPrim(layer, `/hairtubes/tube_${id}`)!;
      const widths = attr(prim, 'widths');
      expect(widths).toMatchObject({ typeName: 'float', isArray: true, metadata: { interpolation: { value: 'vertex' } } });
      expectFloat32(numbers(widths.value), gatherPoints(buffers.width, buffers, strands, 1));
      expect(attr(prim, 'primvars:displayColor')).toMatchObject({ typeName: 'color3f', metadata: { interpolation: { value: 'uniform' } } });
      expectFloat32(numbers(attr(prim, 'primvars:displayColor').value), gather(buffers.color, strands, 3));
      expect(attr(prim, 'primvars:st')).toMatchObject({ typeName: 'texCoord2f', metadata: { interpolation: { value: 'uniform' } } });
      expectFloat32(numbers(attr(prim, 'primvars:st').value), gather(buffers.rootUV, strands, 2));
      // Blender's importer turns a uniform float2 primvar into a curve-domain attribute of its name; it attaches
      // hair to a surface by `surface_uv_coordinate`.
      expect(attr(prim, 'primvars:surface_uv_coordinate')).toMatchObject({
        typeName: 'texCoord2f', isArray: true, metadata: { interpolation: { value: 'uniform' } },
      });
      expectFloat32(numbers(attr(prim, 'primvars:surface_uv_coordinate').value), gather(buffers.rootUV, strands, 2));

      expect(attr(prim, 'primvars:groom_root_uv').typeName).toBe('float2');
      expectFloat32(numbers(attr(prim, 'primvars:groom_root_uv').value), gather(buffers.rootUV, strands, 2));
      expect(attr(prim, 'primvars:groom_width')).toMatchObject({ typeName: 'float', metadata: { interpolation: { value: 'vertex' } } });
      expectFloat32(numbers(attr(prim, 'primvars:groom_width').value), gatherPoints(buffers.width, buffers, strands, 1));
      expect(attr(prim, 'primvars:groom_color').typeName).toBe('float3'); // Unreal skips color3f primvars
      expectFloat32(numbers(attr(prim, 'primvars:groom_color').value), gather(buffers.color, strands, 3));
      expect(attr(prim, 'primvars:groom_clumpid')).toMatchObject({ typeName: 'int', metadata: { interpolation: { value: 'uniform' } } });
      expect(numbers(attr(prim, 'primvars:groom_clumpid').value)).toEqual(strands.map((s) => buffers.clump![s]));
      expect(attr(prim, 'primvars:groom_group_id')).toMatchObject({ typeName: 'int', isArray: true, value: [id], metadata: { interpolation: { value: 'constant' } } });
      expect(attr(prim, 'primvars:groom_guide')).toMatchObject({ typeName: 'int', isArray: true, value: [0], metadata: { interpolation: { value: 'constant' } } });
    }
  });

  it('extent contains every point, grown by half the widest width like UsdGeomCurves::ComputeExtent', () => {
    for (const [id, strands] of tubes) {
      const prim = findPrim(layer, `/hairtubes/tube_${id}`)!;
      const extent = attr(prim, 'extent');
      expect(extent).toMatchObject({ typeName: 'float3', isArray: true });
      const [lo, hi] = extent.value as number[][];
      const pts = gatherPoints(buffers.positions, buffers, strands, 3);
      const half = Math.max(...gatherPoints(buffers.width, buffers, strands, 1)) / 2;
      for (let k = 0; k < 3; k++) {
        const axis = pts.filter((_, i) => i % 3 === k);
        const min = Math.min(...axis), max = Math.max(...axis);
        expect(lo[k]).toBeLessThanOrEqual(min - half);
        expect(hi[k]).toBeGreaterThanOrEqual(max + half);
        // …and no looser than float32 rounding.
        expect(min - half - lo[k]).toBeLessThanOrEqual(Math.abs(min - half) * 2 ** -23 + 1e-45);
        expect(hi[k] - (max + half)).toBeLessThanOrEqual(Math.abs(max + half) * 2 ** -23 + 1e-45);
      }
    }
  });

  it('no clump buffer, no groom_clumpid; unrealGroom: false drops GroomAPI and every groom_ primvar', () => {
    const { clump: _, ...plain } = buffers;
    const noClump = parseUsda(exportUsd(plain));
    expect(allPrims(noClump).some((p) => p.attributes.has('primvars:groom_clumpid'))).toBe(false);
    const bare = parseUsda(exportUsd(buffers, { unrealGroom: false }));
    expect(findPrim(bare, '/hairtubes')!.metadata.apiSchemas).toBeUndefined();
    const names = allPrims(bare).flatMap((p) => [...p.attributes.keys()]);
    expect(names.some((n) => n.includes('groom_'))).toBe(false);
    expect(names).toContain('primvars:displayColor');
    expect(names).toContain('primvars:surface_uv_coordinate'); // Blender's, not Unreal's: written either way
  });

  it('options: upAxis Z, metersPerUnit (groom_width in centimetres), colors override', () => {
    const colors = new Float32Array(3 * buffers.tube.length).map((_, i) => Math.fround(i / 100));
    const l = parseUsda(exportUsd(buffers, { upAxis: 'Z', metersPerUnit: 1, colors }));
    expect(l.metadata.upAxis.value).toBe('Z');
    expect(l.metadata.metersPerUnit.value).toBe(1);
    const [id, strands] = [...tubes][1];
    const prim = findPrim(l, `/hairtubes/tube_${id}`)!;
    expectFloat32(numbers(attr(prim, 'widths').value), gatherPoints(buffers.width, buffers, strands, 1));
    expectFloat32(numbers(attr(prim, 'primvars:groom_width').value), gatherPoints(buffers.width, buffers, strands, 1).map((w) => Math.fround(w * 100)));
    expectFloat32(numbers(attr(prim, 'primvars:displayColor').value), gather(colors, strands, 3));
    expectFloat32(numbers(attr(prim, 'primvars:groom_color').value), gather(colors, strands, 3));
    // Points are written as they are: the metadata declares the convention, nothing is rotated or scaled.
    expectFloat32(numbers(attr(prim, 'points').value), gatherPoints(buffers.positions, buffers, strands, 3));
  });

  it('guides: one guide-purpose prim per id, groom_guide = 1, constant width; polylines under 2 points dropped', () => {
    const points = new Float32Array([0, 0, 0, 0, 1, 0, 0, 2, 0.5, /* one-point */ 9, 9, 9, /* id 3 */ 1, 1, 1, 2, 2, 2]);
    const offsets = new Uint32Array([0, 3, 3, 4, 6]); // polyline 1 empty, polyline 2 a single point
    const tube = new Uint32Array([0, 5, 7, 3]);
    const l = parseUsda(exportUsd(buffers, { guides: { points, offsets, tube, width: 0.25 } }));
    const guides = findPrim(l, '/hairtubes')!.children.filter((p) => p.name.startsWith('guides_'));
    expect(guides.map((p) => p.name)).toEqual(['guides_0', 'guides_3']);
    const g0 = guides[0];
    expect(attr(g0, 'purpose')).toMatchObject({ variability: 'uniform', value: 'guide' });
    expect(attr(g0, 'type').value).toBe('linear');
    expect(numbers(attr(g0, 'curveVertexCounts').value)).toEqual([3]);
    expectFloat32(numbers(attr(g0, 'points').value), points.subarray(0, 9));
    expect(attr(g0, 'widths')).toMatchObject({ value: [0.25], metadata: { interpolation: { value: 'constant' } } });
    expect(attr(g0, 'primvars:groom_guide').value).toEqual([1]);
    expect(attr(guides[1], 'primvars:groom_group_id').value).toEqual([3]);
    const [lo, hi] = attr(guides[1], 'extent').value as number[][];
    expect(lo).toEqual([0.875, 0.875, 0.875]);
    expect(hi).toEqual([2.125, 2.125, 2.125]);
    // Without tube ids a polyline's id is its index; without a width, the widest strand width.
    const m = parseUsda(exportUsd(buffers, { guides: { points, offsets } }));
    const names = findPrim(m, '/hairtubes')!.children.map((p) => p.name).filter((n) => n.startsWith('guides_'));
    expect(names).toEqual(['guides_0', 'guides_3']);
    expectFloat32(numbers(attr(findPrim(m, '/hairtubes/guides_0')!, 'widths').value), [Math.max(...buffers.width)]);
  });

  it('strands under two points are not curves: left out, and a tube left with none has no prim', () => {
    const b = makeStrands([{ tube: 1, points: 1 }, { tube: 2, points: 3 }, { tube: 2, points: 0 }, { tube: 2, points: 4 }]);
    const l = parseUsda(exportUsd(b));
    expect(findPrim(l, '/hairtubes')!.children.map((p) => p.name)).toEqual(['tube_2']);
    const prim = findPrim(l, '/hairtubes/tube_2')!;
    expect(numbers(attr(prim, 'curveVertexCounts').value)).toEqual([3, 4]);
    expectFloat32(numbers(attr(prim, 'primvars:displayColor').value), gather(b.color, [1, 3], 3));
  });

  it('empty buffers give a valid layer with an empty root', () => {
    const l = parseUsda(exportUsd(makeStrands([])));
    expect(findPrim(l, '/hairtubes')!.children).toEqual([]);
  });

  it('non-finite values are spelled nan / inf and the extent ignores them', () => {
    const b = makeStrands([{ tube: 0, points: 3 }]);
    b.positions.set([NaN, Infinity, -Infinity], 3);
    const text = exportUsd(b);
    expect(text).toContain('(nan, inf, -inf)');
    const prim = findPrim(parseUsda(text), '/hairtubes/tube_0')!;
    const [lo, hi] = attr(prim, 'extent').value as number[][];
    expect([...lo, ...hi].every(Number.isFinite)).toBe(true);
  });

  it('rejects buffers of the wrong size and bad options, at the call', () => {
    expect(() => generateUsdChunks({ ...buffers, color: new Float32Array(3) })).toThrow(/color has 3 values/);
    expect(() => exportUsd(buffers, { colors: new Float32Array(5) })).toThrow(/colors has 5 values/);
    expect(() => exportUsd({ ...buffers, offsets: new Uint32Array([0, 2]) })).toThrow(/offsets/);
    expect(() => exportUsd(buffers, { metersPerUnit: 0 })).toThrow(/metersPerUnit/);
    expect(() => exportUsd(buffers, { upAxis: 'X' as 'Y' })).toThrow(/upAxis/);
    expect(() => exportUsd(buffers, { guides: { points: new Float32Array(6), offsets: new Uint32Array([0, 3]) } })).toThrow(/guides/);
  });
});

describe('USD chunked output', () => {
  // 3 tubes × 200 strands × 40 points: about 2 MB of text.
  const big = makeStrands(
    Array.from({ length: 600 }, (_, i) => ({ tube: i % 3, points: 40 })),
    { seed: 3, clump: true },
  );

  it('chunks join to the one-shot text, each at most CHUNK_CHARS plus one part', () => {
    const chunks = exportUsdChunks(big);
    expect(chunks.length).toBeGreaterThan(10);
    expect(chunks.join('')).toBe(exportUsd(big));
    for (const chunk of chunks) expect(chunk.length).toBeLessThanOrEqual(CHUNK_CHARS + MAX_PART_CHARS);
    expect(parseUsda(chunks.join('')).prims[0].children).toHaveLength(3);
  });

  it('progress is monotone in (0, 1] and ends at exactly 1', () => {
    const seen: number[] = [];
    exportUsdChunks(big, { onProgress: (f) => seen.push(f) });
    expect(seen.length).toBeGreaterThan(10);
    expect(seen.at(-1)).toBe(1);
    for (let i = 1; i < seen.length; i++) expect(seen[i]).toBeGreaterThan(seen[i - 1]);
    expect(seen[0]).toBeGreaterThan(0);
  });

  it('the async variant gives the same chunks and lets timers run in between', async () => {
    let ticks = 0;
    const timer = setInterval(() => ticks++, 0);
    try {
      const chunks = await exportUsdChunksAsync(big, { yieldEvery: 2 });
      expect(chunks).toEqual(exportUsdChunks(big));
      expect(ticks).toBeGreaterThan(0);
    } finally {
      clearInterval(timer);
    }
  });

  it('the async variant stops on abort and rejects (not throws) on bad input', async () => {
    const controller = new AbortController();
    const pending = exportUsdChunksAsync(big, { yieldEvery: 1, signal: controller.signal, onProgress: (f) => f > 0.2 && controller.abort(new Error('stop')) });
    await expect(pending).rejects.toThrow('stop');
    await expect(exportUsdChunksAsync({ ...big, width: new Float32Array(1) })).rejects.toThrow(/width/);
  });
});
