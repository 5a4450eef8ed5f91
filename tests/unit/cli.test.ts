// The CLI as a user runs it (`node cli/bin.mjs …` in a child process) on the generated fixtures: outputs, the
// documented stats keys, exit codes, and native vs wasm identity of the strands (checksum of the positions).
// Also the exporters it shares with the app, as pure functions.
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { afterAll, describe, expect, it, vi } from 'vitest';
import { positionsChecksum } from '../../web/core/checksum';
import type { GroomStats, StrandBuffers } from '../../web/core/session';
import { exportJson, type StrandsDocument } from '../../web/io/exportJson';
import { exportObj, formatFloat32 } from '../../web/io/exportObj';
import { STRAND_PERIODIC } from '../../web/io/strandData';
import { readHair } from './support/hairReader';
import { allPrims, parseUsda } from './support/usdaReader';

const root = fileURLToPath(new URL('../../', import.meta.url));
const fixtures = join(root, 'build/fixtures');
const nativeBench = join(root, 'build/native/hairtubes_bench');
const fx = (name: string) => join(fixtures, name);
const tmp = mkdtempSync(join(tmpdir(), 'hairtubes-cli-'));
const out = (name: string) => join(tmp, name);

afterAll(() => rmSync(tmp, { recursive: true, force: true }));
// Each case starts Node + tsx + the wasm core in a child process, several times on a loaded 2-core machine.
vi.setConfig({ testTimeout: 180_000 });

function cli(...args: string[]) {
  const r = spawnSync(process.execPath, [join(root, 'cli/bin.mjs'), ...args], {
    cwd: root,
    encoding: 'utf8',
    maxBuffer: 256 * 1024 * 1024,
  });
  return { code: r.status, stdout: r.stdout, stderr: r.stderr };
}

/** No stack trace for user errors: no "    at foo (file:line)" frames. */
function expectNoStack(stderr: string): void {
  expect(stderr).not.toMatch(/^\s+at .+[:(]/m);
}

const TUBE_KEYS = ['id', 'status', 'class', 'vertices', 'faces', 'eigenvalues', 'field', 'chosenEigenvector', 'flipped',
  'rings', 'strands', 'points', 'strays', 'subTubes', 'warnings', 'ms', 'diagnostics'];
const TOTALS_KEYS = ['tubes', 'groomed', 'failed', 'strands', 'points', 'ms'];
const TOTALS_MS_KEYS = ['load', 'operators', 'field', 'rings', 'strands', 'style', 'segments', 'buffers', 'run'];
const COUNTER_KEYS = ['loads', 'operators', 'eigenSolves', 'fields', 'rings', 'strands', 'styles', 'buffers'];

describe('exporters', () => {
  const buffers: StrandBuffers = {
    positions: new Float32Array([0, 0, 0, 0.1, 0.2, 0.3, 1e-7, -2.5, 3, 4, 5, 6, 7, 8, 9]),
    offsets: new Uint32Array([0, 3, 5]),
    tube: new Uint32Array([0, 2]),
    r: new Float32Array([1, 0.5]),
    theta: new Float32Array([0, 3.14159]),
    flags: new Uint32Array([1, 0]),
    rootUV: new Float32Array([0.25, 0.5, 0.75, 1]),
    color: new Float32Array([1, 1, 1, 0.2, 0.4, 0.6]),
    clump: new Uint32Array(2),
    t: new Float32Array([0, 0.5, 1, 0, 1]),
    width: new Float32Array([0.01, 0.006, 0.002, 0.01, 0.002]),
  };

  it('formatFloat32 writes the shortest decimal that reads back as the same float32', () => {
    for (const v of [0.1, 1 / 3, 1e-7, -2.5, 123456.789, 3.4e38, 1.17549435e-38]) {
      const f = Math.fround(v);
      const text = formatFloat32(f);
      expect(Math.fround(Number(text))).toBe(f);
      expect(text.replace(/[-.]|e.*$/g, '').replace(/^0+/, '').length).toBeLessThanOrEqual(9);
    }
    expect(formatFloat32(Math.fround(0.1))).toBe('0.1');
    expect(formatFloat32(2)).toBe('2');
    expect(formatFloat32(0)).toBe('0');
  });

  it('OBJ: a header, one v per point, one 1-based l per strand', () => {
    const text = exportObj(buffers);
    const lines = text.trimEnd().split('\n');
    expect(lines[0]).toBe('# hairtubes strands: 2 tubes, 2 strands, 5 points');
    expect(lines.filter((l) => l.startsWith('v '))).toHaveLength(5);
    expect(lines.filter((l) => l.startsWith('l '))).toEqual(['l 1 2 3', 'l 4 5']);
    expect(lines).toContain('v 0.1 0.2 0.3');
    expect(lines).toContain('v 1e-7 -2.5 3');
  });

  it('OBJ: a closed strand (STRAND_PERIODIC) ends its l on its first vertex', () => {
    const closed: StrandBuffers = { ...buffers, flags: new Uint32Array([STRAND_PERIODIC | 1, 0]) };
    const lines = exportObj(closed).trimEnd().split('\n');
    expect(lines.filter((l) => l.startsWith('l '))).toEqual(['l 1 2 3 1', 'l 4 5']);
    expect(lines.filter((l) => l.startsWith('v '))).toHaveLength(5); // no vertex is duplicated
  });

  it('JSON: the hairtubes-strands v1 document round-trips the buffers bit for bit', () => {
    const doc = JSON.parse(exportJson(buffers)) as StrandsDocument;
    expect(doc.format).toBe('hairtubes-strands');
    expect(doc.version).toBe(1);
    expect(doc.strands).toBe(2);
    expect(doc.points).toBe(5);
    for (const key of ['positions', 'r', 'theta', 'rootUV', 'color', 't', 'width'] as const) {
      expect(Float32Array.from(doc[key]), key).toEqual(buffers[key]);
    }
    for (const key of ['offsets', 'tube', 'flags'] as const) expect(doc[key], key).toEqual([...buffers[key]]);
  });

  it('handles an empty groom', () => {
    const empty: StrandBuffers = {
      positions: new Float32Array(0), offsets: new Uint32Array([0]), tube: new Uint32Array(0), r: new Float32Array(0),
      theta: new Float32Array(0), flags: new Uint32Array(0), rootUV: new Float32Array(0), color: new Float32Array(0), clump: new Uint32Array(0),
      t: new Float32Array(0), width: new Float32Array(0),
    };
    expect(exportObj(empty)).toContain('0 tubes, 0 strands, 0 points');
    expect(JSON.parse(exportJson(empty))).toMatchObject({ strands: 0, points: 0, positions: [], offsets: [0] });
  });
});

describe('hairtubes CLI: usage', () => {
  it('runs its bundle (build/cli, scripts/build-cli.mjs), which answers as the TypeScript does through tsx', () => {
    const inputs = JSON.parse(readFileSync(join(root, 'build/cli/inputs.json'), 'utf8')) as string[];
    expect(inputs).toEqual(expect.arrayContaining(['cli/main.ts', 'cli/args.ts', 'web/core/session.ts']));
    const run = (args: string[]) => spawnSync(process.execPath, args, { cwd: root, encoding: 'utf8', maxBuffer: 64 * 1024 * 1024 });
    const bundled = run([join(root, 'build/cli/main.mjs'), 'groom', fx('tube_quads.obj'), '--hairs-per-tube', '20', '--stats']);
    const typescript = run(['--import', 'tsx', join(root, 'cli/main.ts'), 'groom', fx('tube_quads.obj'), '--hairs-per-tube', '20', '--stats']);
    expect(bundled.status).toBe(0);
    const strip = (text: string) => { const j = JSON.parse(text) as { totals: { ms?: unknown }; tubes: Array<{ ms?: unknown }> }; delete j.totals.ms; for (const t of j.tubes) delete t.ms; return j; };
    expect(strip(bundled.stdout)).toEqual(strip(typescript.stdout));
    expect(cli('--version').stdout).toBe(run(['--import', 'tsx', join(root, 'cli/main.ts'), '--version']).stdout);
  });

  it('--help documents every command', () => {
    const r = cli('--help');
    expect(r.code).toBe(0);
    for (const c of ['info', 'groom', 'field', 'laplacian']) expect(r.stdout).toContain(`hairtubes ${c} MESH`);
    const g = cli('groom', '--help');
    expect(g.code).toBe(0);
    for (const flag of ['--hairs-per-tube', '--isolines', '--spacing', '--points-per-ring', '--lambda', '--seed', '--style', '-o', '--stats']) {
      expect(g.stdout).toContain(flag);
    }
    expect(g.stdout).toMatch(/Exit: 0 .*; 2 .*; 3 /s);
  });

  it.each([
    [['frobnicate', 'x.obj'], /unknown command 'frobnicate'/],
    [[], /missing command/],
    [['groom'], /missing MESH/],
    [['groom', 'x.obj', '--bogus'], /unknown option '--bogus'/],
    [['groom', 'x.obj', '--isolines'], /'--isolines' needs a value/],
    [['groom', 'x.obj', '--hairs-per-tube', 'many'], /--hairs-per-tube expects an integer/],
    [['groom', 'x.obj', '-o', 'out.txt'], /'\.txt'/],
    [['laplacian', 'x.obj'], /missing -o/],
    [['info', 'a.obj', 'b.obj'], /unexpected argument 'b.obj'/],
  ])('%j: exit 2 with a usage line', (args, message) => {
    const r = cli(...(args as string[]));
    expect(r.code).toBe(2);
    expect(r.stderr).toMatch(message);
    expect(r.stderr).toMatch(/^Usage: hairtubes/m);
    expectNoStack(r.stderr);
  });

  it('glTF/GLB: says the CLI does not support it yet', () => {
    const r = cli('groom', 'head.glb');
    expect(r.code).toBe(2);
    expect(r.stderr).toContain('glTF/GLB is not supported by the CLI yet');
  });
});

describe('hairtubes CLI on fixtures', () => {
  it('info: the validation report as JSON', () => {
    const r = cli('info', fx('tube_quads.obj'));
    expect(r.code).toBe(0);
    const report = JSON.parse(r.stdout);
    expect(report.clean.inputVertices).toBe(2304);
    expect(report.tubes).toHaveLength(1);
    expect(report.tubes[0]).toMatchObject({ vertices: 2304, faces: 2280, boundaryLoops: [24, 24], class: 'open-both' });
  });

  it('info: exit 1 with the parse error when the file does not parse', () => {
    const r = cli('info', fx('garbage.obj'));
    expect(r.code).toBe(1);
    expect(r.stdout).toBe('');
    expect(r.stderr).toContain('garbage.obj');
    expectNoStack(r.stderr);
    expect(cli('info', out('does-not-exist.obj')).code).toBe(1);
  });

  it('groom --stats: one JSON object with the documented keys', () => {
    const r = cli('groom', fx('tube_bent_tapered.obj'), '--hairs-per-tube', '700', '--isolines', '16', '--stats');
    expect(r.code).toBe(0);
    const stats = JSON.parse(r.stdout) as GroomStats;
    expect(Object.keys(stats).sort()).toEqual(['checksum', 'counters', 'frame', 'totals', 'tubes', 'warnings']);
    expect(stats.warnings).toEqual([]);
    expect(r.stderr).not.toContain('warning:');
    expect(stats.frame).toEqual({ origin: [0, 0, 0], scale: 1 });  // an ordinary mesh: the identity
    expect(stats.tubes).toHaveLength(1);
    for (const k of TUBE_KEYS) expect(stats.tubes[0], k).toHaveProperty(k);
    expect(Object.keys(stats.tubes[0].ms).sort()).toEqual(['field', 'operators', 'rings', 'strands', 'style']);
    expect(Object.keys(stats.tubes[0].diagnostics!).sort())
      .toEqual(['droppedOpenIsolines', 'interpolatedRings', 'maxTwistDegrees', 'spacingCV']);
    for (const k of TOTALS_KEYS) expect(stats.totals, k).toHaveProperty(k);
    expect(Object.keys(stats.totals.ms).sort()).toEqual([...TOTALS_MS_KEYS].sort());
    expect(Object.keys(stats.counters).sort()).toEqual([...COUNTER_KEYS].sort());
    expect(stats.checksum).toMatch(/^fnv1a32:[0-9a-f]{8}$/);
    expect(stats.tubes[0]).toMatchObject({ status: 'ok', strands: 700, rings: 16, points: 700 * 16 });
    expect(stats.totals).toMatchObject({ tubes: 1, groomed: 1, failed: 0, strands: 700, points: 700 * 16 });
    expect(r.stderr).toContain('groomed 1/1 tubes');
  });

  it("info and groom: the reader's warnings in the report, the stats and on stderr", () => {
    const file = out('unknown_statements.obj');
    writeFileSync(file, `frobnicate 1 2 3\nxyz\n${readFileSync(fx('tube_quads.obj'), 'utf8')}`);
    const warning = "ignored 2 lines with unknown statements (first: line 1 'frobnicate')";
    const info = cli('info', file);
    expect(info.code).toBe(0);
    expect(JSON.parse(info.stdout).warnings).toEqual([warning]);
    const r = cli('groom', file, '--hairs-per-tube', '50', '--isolines', '8', '--stats');
    expect(r.code).toBe(0);
    expect((JSON.parse(r.stdout) as GroomStats).warnings).toEqual([warning]);
    expect(r.stderr).toContain(`hairtubes: ${file}: warning: ${warning}\n`);
  });

  it('groom -o .obj: one l line per strand, one v per point', () => {
    const file = out('strands.obj');
    const r = cli('groom', fx('tube_quads.obj'), '--hairs-per-tube', '321', '--isolines', '12', '-o', file);
    expect(r.code).toBe(0);
    const lines = readFileSync(file, 'utf8').trimEnd().split('\n');
    expect(lines[0]).toBe('# hairtubes strands: 1 tubes, 321 strands, 3852 points');
    expect(lines.filter((l) => l.startsWith('l '))).toHaveLength(321);
    expect(lines.filter((l) => l.startsWith('v '))).toHaveLength(321 * 12);
    expect(lines.find((l) => l.startsWith('l '))!.split(' ')).toHaveLength(13);
  });

  it('groom -o .json: parses, and its positions carry the stats checksum bit for bit', () => {
    const file = out('strands.json');
    const r = cli('groom', fx('tube_twisted.obj'), '--hairs-per-tube', '250', '--spacing', 'isovalue', '-o', file, '--stats');
    expect(r.code).toBe(0);
    const stats = JSON.parse(r.stdout) as GroomStats;
    const doc = JSON.parse(readFileSync(file, 'utf8')) as StrandsDocument;
    expect(doc).toMatchObject({ format: 'hairtubes-strands', version: 1, strands: 250 });
    expect(doc.offsets).toHaveLength(251);
    expect(doc.positions).toHaveLength(3 * doc.points);
    expect(doc.points).toBe(stats.totals.points);
    expect(positionsChecksum(Float32Array.from(doc.positions))).toBe(stats.checksum);
  });

  it('groom --style: the style file applies first, flags win', () => {
    const style = out('style.json');
    writeFileSync(style, JSON.stringify({ hairsPerTube: 300, isolines: 10 }));
    const r = cli('groom', fx('tube_quads.obj'), '--style', style, '--hairs-per-tube', '200', '--stats');
    expect(r.code).toBe(0);
    const stats = JSON.parse(r.stdout) as GroomStats;
    expect(stats.tubes[0]).toMatchObject({ strands: 200, rings: 10 });

    writeFileSync(style, JSON.stringify({ hairsPerTub: 300 }));
    const bad = cli('groom', fx('tube_quads.obj'), '--style', style);
    expect(bad.code).toBe(2);
    expect(bad.stderr).toContain('hairsPerTub');
    writeFileSync(style, '{ not json');
    expect(cli('groom', fx('tube_quads.obj'), '--style', style).code).toBe(2);
  });

  it('groom --style: the app\'s style document, with style and fracture keys', () => {
    const style = out('style-doc.json');
    writeFileSync(style, JSON.stringify({
      format: 'hairtubes-style', version: 1, app: 'test',
      params: { hairsPerTube: 400, strays: { percent: 5 }, fracture: { enabled: true, cells: 4 } },
    }));
    const r = cli('groom', fx('tube_quads.obj'), '--style', style, '--stats');
    expect(r.code, r.stderr).toBe(0);
    const stats = JSON.parse(r.stdout) as GroomStats;
    expect(stats.tubes[0]).toMatchObject({ strands: 400, strays: 20, subTubes: 4 });
    writeFileSync(style, JSON.stringify({ format: 'hairtubes-style', version: 1 }));
    const bad = cli('groom', fx('tube_quads.obj'), '--style', style);
    expect(bad.code).toBe(2);
    expect(bad.stderr).toContain('"params" object');
  });

  it('groom -o .usda / .hair, --guides, --subtubes: files that read back with the stats\' counts', () => {
    const style = out('fracture.json');
    writeFileSync(style, JSON.stringify({ hairsPerTube: 120, fracture: { enabled: true, cells: 3 } }));
    const usda = out('many.usda'), hair = out('many.hair'), guides = out('guides.obj'), sub = out('sub.obj');
    const r = cli('groom', fx('many_tubes.obj'), '--style', style, '-o', usda, '--guides', guides, '--subtubes', sub, '--stats');
    expect(r.code, r.stderr).toBe(0);
    const stats = JSON.parse(r.stdout) as GroomStats;
    const layer = parseUsda(readFileSync(usda, 'utf8'));
    const prims = allPrims(layer).filter((p) => p.typeName === 'BasisCurves' && p.name.startsWith('tube_'));
    expect(prims).toHaveLength(stats.totals.groomed);
    const counts = prims.flatMap((p) => p.attributes.get('curveVertexCounts')!.value as number[]);
    expect(counts).toHaveLength(stats.totals.strands);
    expect(counts.reduce((a, b) => a + b, 0)).toBe(stats.totals.points);

    expect(cli('groom', fx('many_tubes.obj'), '--style', style, '-o', hair).code).toBe(0);
    const h = readHair(new Uint8Array(readFileSync(hair)));
    expect(h.hairCount).toBe(stats.totals.strands);
    expect(h.pointCount).toBe(stats.totals.points);

    expect((readFileSync(guides, 'utf8').match(/^l /gm) ?? []).length).toBe(stats.totals.groomed);
    const objects = readFileSync(sub, 'utf8').match(/^o tube_\d+_cell_\d+$/gm) ?? [];
    expect(objects).toHaveLength(stats.tubes.reduce((a, t) => a + t.subTubes, 0));
    expect(objects.length).toBe(3 * stats.totals.groomed);

    const wrong = cli('groom', fx('many_tubes.obj'), '-o', out('x.abc'));
    expect(wrong.code).toBe(2);
    expect(wrong.stderr).toContain('.usda');
    expect(cli('groom', fx('many_tubes.obj'), '--guides', out('g.txt')).code).toBe(2);
  });

  it('groom: exit 2 for garbage, unreadable files and out-of-range params, naming the problem', () => {
    const garbage = cli('groom', fx('garbage.obj'));
    expect(garbage.code).toBe(2);
    expect(garbage.stderr).toContain('garbage.obj');
    expectNoStack(garbage.stderr);
    expect(cli('groom', out('missing.obj')).code).toBe(2);
    const range = cli('groom', fx('tube_quads.obj'), '--hairs-per-tube', '-5');
    expect(range.code).toBe(2);
    expect(range.stderr).toContain('hairsPerTube');
    expectNoStack(range.stderr);
  });

  it('groom: exit 3 for the NaN file, naming the failed tube; the good tube is still written and counted', () => {
    const file = out('nan.obj');
    const r = cli('groom', fx('nan.obj'), '--hairs-per-tube', '150', '-o', file, '--stats');
    expect(r.code).toBe(3);
    expect(r.stderr).toMatch(/tube 1: non-finite/);
    expectNoStack(r.stderr);
    const stats = JSON.parse(r.stdout) as GroomStats;
    expect(stats.totals).toMatchObject({ tubes: 2, groomed: 1, failed: 1, strands: 150 });
    const lines = readFileSync(file, 'utf8').split('\n');
    expect(lines.filter((l) => l.startsWith('l '))).toHaveLength(150);
  });

  it('field -o: per tube file vertex indices, values in [0,1], source', () => {
    const file = out('field.json');
    const r = cli('field', fx('tube_quads.obj'), '-o', file);
    expect(r.code).toBe(0);
    const field = JSON.parse(readFileSync(file, 'utf8'));
    expect(field.tubes).toHaveLength(1);
    const t = field.tubes[0];
    expect(t.id).toBe(0);
    expect(t.vertices).toHaveLength(2304);
    expect(new Set(t.vertices).size).toBe(2304);
    expect(t.values).toHaveLength(2304);
    expect(Math.min(...t.values)).toBeCloseTo(0, 9);
    expect(Math.max(...t.values)).toBeCloseTo(1, 9);
    expect(t.source).toBe('harmonic');
    expect(Array.isArray(t.eigenvalues)).toBe(true);
  });

  it('laplacian: Matrix Market L and M with the file-vertex map; L rows sum to 0, M sums to the area', () => {
    const lPath = out('L.mtx');
    const mPath = out('M.mtx');
    const r = cli('laplacian', fx('tube_quads.obj'), '--lambda', '1', '-o', lPath, '--mass', mPath);
    expect(r.code).toBe(0);
    const parse = (path: string) => {
      const lines = readFileSync(path, 'utf8').trimEnd().split('\n');
      expect(lines[0]).toBe('%%MatrixMarket matrix coordinate real symmetric');
      const body = lines.filter((l) => !l.startsWith('%'));
      const [rows, cols, nnz] = body[0].split(/\s+/).map(Number);
      const entries = body.slice(1).map((l) => l.split(/\s+/).map(Number));
      return { rows, cols, nnz, entries };
    };
    const L = parse(lPath);
    expect(L.rows).toBe(2304);
    expect(L.cols).toBe(2304);
    expect(L.entries).toHaveLength(L.nnz);
    // Quads, λ ≠ 0: each vertex couples to its 8 ring neighbours; the lower triangle holds V + (Σdeg)/2 entries.
    expect(L.nnz).toBeGreaterThan(2304 * 3);
    const sums = new Float64Array(L.rows);
    let maxDiag = 0;
    for (const [i, j, v] of L.entries) {
      expect(i).toBeGreaterThanOrEqual(j); // symmetric storage: lower triangle only
      sums[i - 1] += v;
      if (i !== j) sums[j - 1] += v;
      else maxDiag = Math.max(maxDiag, v);
    }
    expect(maxDiag).toBeGreaterThan(0);
    for (const s of sums) expect(Math.abs(s)).toBeLessThan(1e-9 * maxDiag);

    const M = parse(mPath);
    expect(M.rows).toBe(2304);
    expect(M.nnz).toBe(2304);
    const area = M.entries.reduce((a, [, , v]) => a + v, 0);
    // 24-gon of radius 0.3 swept 4 units: 24 · 2 · 0.3 · sin(π/24) · 4.
    expect(area).toBeCloseTo(24 * 2 * 0.3 * Math.sin(Math.PI / 24) * 4, 6);

    const map = JSON.parse(readFileSync(`${lPath}.map.json`, 'utf8'));
    expect(map.fileToRow).toHaveLength(2304);
    expect(Math.min(...map.fileToRow)).toBe(0);
    expect(Math.max(...map.fileToRow)).toBe(2303);
  });

  it.each(['tube_bent_tapered.obj', 'many_tubes.obj', 'fork_open.obj', 'torus_irregular.obj', 'card_wide_irregular.obj'])(
    'native vs wasm: %s styled and fractured grooms to byte-identical positions, t and width (checksums)',
    (file) => {
      // Every style control and the fracture on: their geometry uses det::sin/cos/log, never libm (glibc ≠ musl).
      const style = out(`styled-${file}.json`);
      writeFileSync(style, JSON.stringify({
        hairsPerTube: 700, upsample: 2,
        clump: { count: 5, strength: 0.6 }, frizz: { amplitude: 0.2, frequency: 7 },
        strays: { percent: 4, length: 0.5, noise: 0.6 },
        fracture: { enabled: true, cells: 6, section: 0.5, separation: 0.3, taper: 0.4 },
      }));
      const native = spawnSync(nativeBench, ['--checksum', fx(file), '--style', style, '--attributes'], { encoding: 'utf8' });
      expect(native.status, native.stderr).toBe(0);
      const [positions, t, width] = native.stdout.trim().split('\n');
      const doc = out(`styled-${file}.strands.json`);
      const r = cli('groom', fx(file), '--style', style, '--stats', '-o', doc);
      expect(r.code, r.stderr).toBe(0);
      expect((JSON.parse(r.stdout) as GroomStats).checksum).toBe(positions);
      // t and width too (the core makes a set's widths from its t when read, in either runtime).
      const strands = JSON.parse(readFileSync(doc, 'utf8')) as { t: number[]; width: number[] };
      expect(strands.t.length).toBeGreaterThan(0);
      expect(`t ${positionsChecksum(Float32Array.from(strands.t))}`).toBe(t);
      expect(`width ${positionsChecksum(Float32Array.from(strands.width))}`).toBe(width);
    },
  );

  it.each(['tube_quads.obj', 'tube_bent_tapered.obj', 'many_tubes.obj', 'tube_binary.ply', 'torus.obj', 'trefoil.obj',
    'torus_irregular.obj', 'fork_irregular.obj', 'star5.obj', 'tree.obj', 'vessel.obj', 'cards_crossed_irregular.obj',
    'edge_fan_irregular.obj', 'pinched_tubes_irregular.obj', 'card_forked.obj', 'card_wide_irregular.obj',
    'cards_sideways_uv.obj'])(
    'native vs wasm: %s grooms to byte-identical positions (checksum)',
    (file) => {
      const native = spawnSync(nativeBench, ['--checksum', fx(file)], { encoding: 'utf8' });
      expect(native.status, native.stderr).toBe(0);
      const nativeChecksum = native.stdout.trim();
      expect(nativeChecksum).toMatch(/^fnv1a32:[0-9a-f]{8}$/);
      const r = cli('groom', fx(file), '--stats');
      expect(r.code).toBe(0);
      expect((JSON.parse(r.stdout) as GroomStats).checksum).toBe(nativeChecksum);
    },
  );
});
