// The wasm bench's harness (wasm/bench/bench-wasm.mjs): it bundles benchWasm.ts, runs it in a child Node and writes
// the JSON the README documents. Benchmarks measure and tests judge, so nothing here reads a time against a target:
// the run must finish, agree with the native build, count what it groomed, and measure what it says it measures.
import { spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { afterAll, describe, expect, it } from 'vitest';

const root = fileURLToPath(new URL('../../', import.meta.url));
const tmp = mkdtempSync(join(tmpdir(), 'hairtubes-bench-'));
afterAll(() => rmSync(tmp, { recursive: true, force: true }));

interface Scenario { ms: number; runs: number[]; strands: number; points: number; noEigenResolve: boolean; counterDelta: Record<string, number> }

describe('npm run bench (the wasm half)', () => {
  it('grooms the first tubes of the benchmark groom, the same as the native bench, and writes its JSON where told', () => {
    const out = join(tmp, 'bench.json');
    const run = spawnSync(process.execPath, [join(root, 'wasm/bench/bench-wasm.mjs'), '--tubes', '2', '--json'], {
      cwd: root,
      encoding: 'utf8',
      env: { ...process.env, HAIRTUBES_BENCH_OUT: out },
      maxBuffer: 64 * 1024 * 1024,
    });
    expect(run.status, run.stderr).toBe(0);
    expect(existsSync(out)).toBe(true);
    const lines = run.stdout.trim().split('\n');
    const printed = JSON.parse(lines[lines.length - 1]);
    expect(JSON.parse(readFileSync(out, 'utf8'))).toEqual(printed);

    const { wasm, native } = printed;
    expect(native, printed.nativeNote ?? '').not.toBeNull();  // npm test builds the native bench first
    expect(printed.checksumsMatch).toBe(true);
    expect(wasm.checksum).toMatch(/^fnv1a32:[0-9a-f]{8}$/);
    // Two tubes of 4000 hairs and 32 isolines: 8000 strands of 32 points.
    expect(wasm.totals).toEqual({ tubes: 2, groomed: 2, failed: 0, strands: 8000, points: 256_000 });
    expect(wasm.groom).toMatchObject({ tubes: 2, hairsPerTube: 4000, isolines: 32, file: 'build/fixtures/benchmark_groom.obj' });
    expect(wasm.groom.bytes).toBeGreaterThan(1_000_000);  // the file's size, though the bench no longer holds it
    // One memory pass writes the groom's positions once.
    expect(wasm.memoryPass.bytes).toBe(256_000 * 3 * 4);
    expect(wasm.memoryPass.ms).toBeGreaterThan(0);
    expect(wasm.peakRssMB).toBeGreaterThan(wasm.wasmHeapResidentMB);  // the process holds the heap and more
    // The heap's resident part, from the process's mappings: some of it, never more than its size.
    expect(wasm.wasmHeapResidentMB).toBeGreaterThan(1);
    expect(wasm.wasmHeapResidentMB).toBeLessThanOrEqual(wasm.wasmHeapMB);
    const scenarios: Array<[string, Scenario, number]> = [
      ['restyleA', wasm.restyleA, 6000],
      ['restyleB', wasm.restyleB, 8000],
      ...Object.entries(wasm.styleRestyles as Record<string, Scenario>).map(([name, s]): [string, Scenario, number] => [name, s, 8000]),
    ];
    expect(scenarios.map(([name]) => name)).toEqual(['restyleA', 'restyleB', 'clump', 'frizz', 'strays', 'fracture']);
    for (const [name, s, strands] of scenarios) {
      expect(s.strands, name).toBe(strands);
      expect(s.points, name).toBe(strands * 32);
      expect(s.runs.length, name).toBe(1);
      expect(s.ms, name).toBeGreaterThan(0);
      expect(s.noEigenResolve, name).toBe(true);
      expect(s.counterDelta.loads, name).toBe(0);
    }
    expect(wasm.noEigenResolveOnRestyle).toBe(true);
  }, 180_000);
});
