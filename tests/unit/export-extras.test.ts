// Guides and fracture sub-tubes as OBJ, read back with a small OBJ reader written here (objects, vertices, faces,
// lines): counts, names, bit-exact vertices, indices in range and inside their object, no degenerate faces, caps,
// closed consistently oriented surfaces; chunking; and the style JSON document.
import { describe, expect, it } from 'vitest';
import { CHUNK_CHARS, MAX_PART_CHARS } from '../../web/io/chunks';
import {
  exportGuidesObj,
  exportGuidesObjChunks,
  exportSubTubesObj,
  exportSubTubesObjChunks,
  type SubTubeRings,
} from '../../web/io/exportObjExtras';
import { exportStyleJson, readStyleJson, STYLE_FORMAT, STYLE_VERSION } from '../../web/io/exportStyle';

interface ObjObject {
  name: string;
  firstVertex: number; // 1-based index of its first vertex
  vertexCount: number;
  faces: number[][];
  lines: number[][];
}
interface Obj {
  vertices: number[][];
  objects: ObjObject[];
}

function readObj(text: string): Obj {
  const obj: Obj = { vertices: [], objects: [] };
  let current: ObjObject | undefined;
  for (const raw of text.split('\n')) {
    const line = raw.trim();
    if (line === '' || line.startsWith('#')) continue;
    const [kind, ...rest] = line.split(/\s+/);
    if (kind === 'o') {
      current = { name: rest.join(' '), firstVertex: obj.vertices.length + 1, vertexCount: 0, faces: [], lines: [] };
      obj.objects.push(current);
    } else if (kind === 'v') {
      if (rest.length !== 3) throw new Error(`a vertex needs 3 coordinates: '${line}'`);
      obj.vertices.push(rest.map(Number));
      if (current) current.vertexCount++;
    } else if (kind === 'f' || kind === 'l') {
      const indices = rest.map((r) => Number(r.split('/')[0]));
      if (!indices.every(Number.isInteger)) throw new Error(`bad indices: '${line}'`);
      (kind === 'f' ? current!.faces : current!.lines).push(indices);
    } else {
      throw new Error(`unexpected OBJ line '${line}'`);
    }
  }
  return obj;
}

/** Twice the face's vector area (Newell), from the parsed vertices. */
function areaOf(obj: Obj, face: number[]): number {
  let nx = 0, ny = 0, nz = 0;
  for (let i = 0; i < face.length; i++) {
    const a = obj.vertices[face[i] - 1], b = obj.vertices[face[(i + 1) % face.length] - 1];
    nx += (a[1] - b[1]) * (a[2] + b[2]);
    ny += (a[2] - b[2]) * (a[0] + b[0]);
    nz += (a[0] - b[0]) * (a[1] + b[1]);
  }
  return Math.hypot(nx, ny, nz) / 2;
}

/** Every edge of the object's faces used exactly once in each direction: closed and consistently oriented. */
function isClosedOriented(object: ObjObject): boolean {
  const directed = new Map<string, number>();
  for (const f of object.faces) {
    for (let i = 0; i < f.length; i++) {
      const key = `${f[i]}>${f[(i + 1) % f.length]}`;
      directed.set(key, (directed.get(key) ?? 0) + 1);
    }
  }
  for (const [key, count] of directed) {
    const [a, b] = key.split('>');
    if (count !== 1 || directed.get(`${b}>${a}`) !== 1) return false;
  }
  return directed.size > 0;
}

// --- sub-tube fixtures ---------------------------------------------------------------------------------------------------

interface SubTubeSpec {
  tube: number;
  cell: number;
  n: number;
  radii: number[];
  /** Make point 2 of every ring equal to point 1 (a partially degenerate cell image). */
  duplicate?: boolean;
}

function ringPointsOf(spec: SubTubeSpec, r: number, cx: number): number[] {
  const out: number[] = [];
  for (let i = 0; i < spec.n; i++) {
    const j = spec.duplicate && i === 2 ? 1 : i;
    const a = (2 * Math.PI * j) / spec.n;
    out.push(cx + spec.radii[r] * Math.cos(a), spec.radii[r] * Math.sin(a), r * 0.5);
  }
  return out;
}

function makeSubTubes(specs: SubTubeSpec[]): SubTubeRings {
  const points: number[] = [];
  const offsets = [0];
  const info: number[] = [];
  const addRing = (values: number[]) => {
    points.push(...values);
    offsets.push(points.length / 3);
  };
  addRing([9, 9, 9, 8, 8, 8, 7, 7, 7]); // a ring no sub-tube uses: firstRing must be honoured
  specs.forEach((spec, k) => {
    info.push(spec.tube, spec.cell, offsets.length - 1, spec.radii.length);
    spec.radii.forEach((_, r) => addRing(ringPointsOf(spec, r, 3 * k)));
  });
  return { ringPoints: Float32Array.from(points), ringOffsets: Uint32Array.from(offsets), info: Uint32Array.from(info) };
}

const specs: SubTubeSpec[] = [
  { tube: 2, cell: 0, n: 6, radii: [1, 0.8, 0.5, 0] }, // tapered to a point
  { tube: 2, cell: 1, n: 5, radii: [1, 1, 1] }, // capped both ends
  { tube: 7, cell: 3, n: 4, radii: [0, 1, 0] }, // collapsed at both ends
  { tube: 7, cell: 4, n: 5, radii: [1] }, // a single ring
  { tube: 8, cell: 0, n: 5, radii: [] }, // no rings: no object
  { tube: 9, cell: 2, n: 5, radii: [1, 0.7], duplicate: true },
  { tube: 9, cell: 5, n: 3, radii: [0, 0] }, // a segment: vertices, no face
];

describe('sub-tubes OBJ', () => {
  const rings = makeSubTubes(specs);
  const obj = readObj(exportSubTubesObj(rings));

  it('one object per sub-tube with rings, named tube_<id>_cell_<c>', () => {
    expect(obj.objects.map((o) => o.name)).toEqual([
      'tube_2_cell_0', 'tube_2_cell_1', 'tube_7_cell_3', 'tube_7_cell_4', 'tube_9_cell_2', 'tube_9_cell_5',
    ]);
  });

  it('vertices: equal points of a ring welded (one for a collapsed ring), values bit-exact', () => {
    expect(obj.objects.map((o) => o.vertexCount)).toEqual([6 * 3 + 1, 15, 1 + 4 + 1, 5, 2 * 4, 2]);
    expect(obj.vertices).toHaveLength(19 + 15 + 6 + 5 + 8 + 2);
    // Object 1 (capped cylinder): its 15 vertices are its three rings as written to ringPoints.
    const o = obj.objects[1];
    const first = 3 * rings.ringOffsets[rings.info[4 + 2]];
    const written = obj.vertices.slice(o.firstVertex - 1, o.firstVertex - 1 + o.vertexCount).flat();
    expect(written.map(Math.fround)).toEqual(Array.from(rings.ringPoints.subarray(first, first + 45)));
  });

  it('faces: quads between rings, fans to collapsed rings, n-gon caps on open ends', () => {
    const sizes = (o: ObjObject) => o.faces.map((f) => f.length).sort((a, b) => a - b);
    expect(sizes(obj.objects[0])).toEqual([...Array(6).fill(3), ...Array(12).fill(4), 6]);
    expect(sizes(obj.objects[1])).toEqual([...Array(10).fill(4), 5, 5]);
    expect(sizes(obj.objects[2])).toEqual(Array(8).fill(3));
    expect(sizes(obj.objects[3])).toEqual([5]);
    // The duplicated point leaves 4 distinct points per ring: 4 quads, two 4-gon caps, still closed.
    expect(sizes(obj.objects[4])).toEqual(Array(6).fill(4));
    expect(obj.objects[5].faces).toEqual([]);
  });

  it('indices are in range and inside their own object; no degenerate face', () => {
    for (const o of obj.objects) {
      for (const f of o.faces) {
        expect(f.length).toBeGreaterThanOrEqual(3);
        for (const i of f) {
          expect(i).toBeGreaterThanOrEqual(o.firstVertex);
          expect(i).toBeLessThan(o.firstVertex + o.vertexCount);
        }
        for (let k = 0; k < f.length; k++) {
          expect(obj.vertices[f[k] - 1]).not.toEqual(obj.vertices[f[(k + 1) % f.length] - 1]);
        }
        expect(areaOf(obj, f)).toBeGreaterThan(1e-6);
      }
    }
  });

  it('capped and tapered sub-tubes are closed, consistently oriented surfaces', () => {
    for (const k of [0, 1, 2, 4]) expect(isClosedOriented(obj.objects[k]), obj.objects[k].name).toBe(true);
  });

  it('rejects inconsistent rings and info', () => {
    expect(() => exportSubTubesObj({ ...rings, info: new Uint32Array(3) })).toThrow(/4 values/);
    expect(() => exportSubTubesObj({ ...rings, info: Uint32Array.from([0, 0, 1, 999]) })).toThrow(/uses rings/);
    const mixed = makeSubTubes([{ tube: 0, cell: 0, n: 4, radii: [1] }, { tube: 0, cell: 1, n: 5, radii: [1] }]);
    expect(() => exportSubTubesObj({ ...mixed, info: Uint32Array.from([0, 0, 1, 2]) })).toThrow(/differ in point count/);
    expect(() => exportSubTubesObj({ ...rings, ringOffsets: Uint32Array.from([0, 2]) })).toThrow(/offsets/);
  });

  it('chunks join to the one-shot text and stay bounded', () => {
    const many = makeSubTubes(
      Array.from({ length: 120 }, (_, k) => ({ tube: k >> 3, cell: k & 7, n: 32, radii: Array.from({ length: 30 }, (_, r) => 1 - r / 29) })),
    );
    const chunks = exportSubTubesObjChunks(many);
    expect(chunks.length).toBeGreaterThan(5);
    expect(chunks.join('')).toBe(exportSubTubesObj(many));
    for (const c of chunks) expect(c.length).toBeLessThanOrEqual(CHUNK_CHARS + MAX_PART_CHARS);
  });
});

describe('guides OBJ', () => {
  const points = Float32Array.from([0, 0, 0, 0.1, 0.2, 0.3, 1e-7, -2.5, 3, /* single */ 5, 5, 5, /* id 1 */ 4, 5, 6, 7, 8, 9]);
  const offsets = Uint32Array.from([0, 3, 4, 4, 6]);

  it('one object per id, its vertices, one 1-based `l` per polyline of two points or more', () => {
    const obj = readObj(exportGuidesObj(points, offsets, [4, 4, 9, 1]));
    expect(obj.objects.map((o) => o.name)).toEqual(['guides_1', 'guides_4']);
    expect(obj.objects.map((o) => o.lines)).toEqual([[[1, 2]], [[3, 4, 5]]]);
    expect(obj.vertices.flat().map(Math.fround)).toEqual([...points.subarray(12, 18), ...points.subarray(0, 9)]);
  });

  it('without ids, a polyline is named by its index', () => {
    const obj = readObj(exportGuidesObj(points, offsets));
    expect(obj.objects.map((o) => o.name)).toEqual(['guides_0', 'guides_3']);
    expect(obj.objects.flatMap((o) => o.lines)).toEqual([[1, 2, 3], [4, 5]]);
    for (const o of obj.objects) for (const l of o.lines) for (const i of l) expect(i).toBeLessThan(o.firstVertex + o.vertexCount);
  });

  it('a long polyline streams in bounded chunks; bad offsets are rejected', () => {
    const n = 50_000;
    const long = Float32Array.from({ length: 3 * n }, (_, i) => i / 7);
    const chunks = exportGuidesObjChunks(long, Uint32Array.from([0, n]));
    expect(chunks.join('')).toBe(exportGuidesObj(long, Uint32Array.from([0, n])));
    for (const c of chunks) expect(c.length).toBeLessThanOrEqual(CHUNK_CHARS + MAX_PART_CHARS);
    expect(readObj(chunks.join('')).objects[0].lines[0]).toHaveLength(n);
    expect(() => exportGuidesObj(points, Uint32Array.from([0, 3]))).toThrow(/offsets/);
    expect(() => exportGuidesObj(points, offsets, [1])).toThrow(/ids/);
  });
});

describe('style JSON', () => {
  const params = {
    lambda: 0.5,
    hairsPerTube: 3000,
    isolines: 'auto',
    smoothing: { strength: 0.5, iterations: 2 },
    density: { keys: [[0, 1], [1, 0.25]], interp: 'smooth' },
    flip: [3, 1],
    project: true,
  };

  it('a hairtubes-style v1 document whose params round-trip exactly', () => {
    const text = exportStyleJson(params, { app: 'hairtubes', mesh: 'braid.obj' });
    const doc = JSON.parse(text);
    expect(Object.keys(doc)).toEqual(['format', 'version', 'params', 'app', 'mesh']);
    expect(doc).toMatchObject({ format: STYLE_FORMAT, version: STYLE_VERSION, app: 'hairtubes', mesh: 'braid.obj' });
    expect(Object.keys(doc.params).sort()).toEqual(Object.keys(params).sort());
    expect(doc.params).toEqual(params);
    expect(readStyleJson(text)).toEqual(params);
    expect(text.endsWith('}\n')).toBe(true);
    expect(text).toContain('\n  "params": {\n    "density": {');
  });

  it('stable: the same params in any key order give the same bytes (keys sorted, arrays in order)', () => {
    const shuffled = {
      project: true,
      flip: [3, 1],
      density: { interp: 'smooth', keys: [[0, 1], [1, 0.25]] },
      smoothing: { iterations: 2, strength: 0.5 },
      isolines: 'auto',
      hairsPerTube: 3000,
      lambda: 0.5,
    };
    expect(exportStyleJson(shuffled)).toBe(exportStyleJson(params));
    expect(JSON.parse(exportStyleJson(params)).params.flip).toEqual([3, 1]);
  });

  it('a bare params object reads as itself (what the CLI accepted before)', () => {
    expect(readStyleJson(JSON.stringify(params))).toEqual(params);
  });

  it('refuses what the CLI could not read back faithfully', () => {
    expect(() => exportStyleJson({ lambda: NaN })).toThrow(/params\.lambda is NaN/);
    expect(() => exportStyleJson({ taper: { keys: [[0, Infinity]] } })).toThrow(/params\.taper\.keys\[0\]\[1\]/);
    expect(() => exportStyleJson({ when: new Date(0) })).toThrow(/params\.when/);
    expect(() => exportStyleJson([] as unknown as object)).toThrow(/plain object/);
    expect(() => exportStyleJson(params, { format: 'x' })).toThrow(/meta may not set 'format'/);
    expect(JSON.parse(exportStyleJson({ a: 1, b: undefined })).params).toEqual({ a: 1 });
    expect(() => readStyleJson('{"format":"other","params":{}}')).toThrow(/unknown format/);
    expect(() => readStyleJson('{"format":"hairtubes-style","version":2,"params":{}}')).toThrow(/version 2/);
    expect(() => readStyleJson('{"format":"hairtubes-style","version":1}')).toThrow(/no params/);
    expect(() => readStyleJson('[1]')).toThrow(TypeError);
    expect(() => readStyleJson('{')).toThrow(SyntaxError);
  });
});
