// The adversarial corpus (issue 12) through the real CLI and the wasm core: every case of
// build/fixtures/adversarial/manifest.json (tests/fixtures/make_adversarial.cpp) runs as
// `node cli/bin.mjs groom FILE --stats [--style DOC]` in a child process, and answers as its record expects —
// the exit status, the message on stderr, the strand counts and tube statuses of the stats JSON — within its
// stated seconds and peak resident memory. The same cases run natively in tests/cpp/adversarial_test.cpp.
import { spawn } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { afterAll, describe, expect, it } from 'vitest';
import { loadCoreNode } from '../../web/core/loadCoreNode';

interface FailedTube {
  tube: number;
  code: string;
  message: string;
}
interface HairExpect {
  minStrands: number;
  tubes: number;
  groomed: number;
  failedTubes?: FailedTube[];
  warning?: string;
  /** Text in the mesh's own warnings (the reader's: the stats' top-level warnings). */
  meshWarning?: string;
  rootSpread?: { diameter: number; minFraction: number; maxFraction: number; minDistinctFraction: number };
}
interface ErrorExpect {
  error: string;
  stage: 'load' | 'params' | 'groom' | 'tube';
  message: string;
  tube?: number;
}
interface CorpusCase {
  name: string;
  file: string;
  style?: string;
  why: string;
  expect: { hair: HairExpect } | ErrorExpect;
  seconds: number;
  memoryMB: number;
  pendingFix?: string;
}
interface TubeStats {
  id: number;
  status: string;
  message?: string;
  warnings: string[];
}
interface Stats {
  tubes: TubeStats[];
  warnings: string[];
  totals: { tubes: number; groomed: number; failed: number; strands: number };
}

const root = fileURLToPath(new URL('../../', import.meta.url));
const dir = join(root, 'build/fixtures/adversarial');
const manifestPath = join(dir, 'manifest.json');
const cases: CorpusCase[] = existsSync(manifestPath)
  ? (JSON.parse(readFileSync(manifestPath, 'utf8')) as { cases: CorpusCase[] }).cases
  : [];
const tmp = mkdtempSync(join(tmpdir(), 'hairtubes-adversarial-'));
afterAll(() => rmSync(tmp, { recursive: true, force: true }));

// The stated seconds bound the child's CPU time (user + system: what the case takes on an idle core, the CLI's
// start of about 0.7 s included), with as much again to spare: CPU time too grows on a busy machine (shared caches
// and cores: the 3,000 pieces at 20 hairs measured 4.6 s at a load of 3, 5.8 s at a load of 5, and 7.7 s in a
// clean-clone npm test, over the 1.5 × first allowed). Its wall time depends on what else the shared machine
// (2 cores; a lead and two helpers building and running e2e beside this file's two children) runs: measured up to
// 4.3 × the CPU time at a load of 7, so it may reach six times the stated seconds (a case that blocks without
// computing fails there; one that never ends is killed after KILL_AFTER_MS).
// Memory does not depend on the load; the bound holds with a quarter to spare for V8's and the allocator's slack.
const CPU_MARGIN = 2;
const WALL_MARGIN = 6;
const MEMORY_MARGIN = 1.25;
// Two children at a time: one per core (more only queue for the CPU and inflate every case's wall time).
const CONCURRENCY = 2;
// A case that runs this long has hung: killed, and failed by name.
const KILL_AFTER_MS = 120_000;

let running = 0;
const waiting: Array<() => void> = [];
async function slot<T>(work: () => Promise<T>): Promise<T> {
  if (running >= CONCURRENCY) await new Promise<void>((resolve) => waiting.push(resolve));
  running++;
  try {
    return await work();
  } finally {
    running--;
    waiting.shift()?.();
  }
}

interface CliRun {
  code: number | null;
  signal: string | null;
  stdout: string;
  stderr: string;
  seconds: number;
  cpuSeconds: number;
  peakMB: number;
}

function cli(c: CorpusCase, extra: string[]): Promise<CliRun> {
  const usageFile = join(tmp, `${c.name}.rusage.json`);
  const preload = join(root, 'tests/unit/support/rusage.cjs');
  const argv = ['--require', preload, join(root, 'cli/bin.mjs'), 'groom', join(dir, c.file), '--stats', ...extra];
  if (c.style) argv.push('--style', join(dir, c.style));
  return new Promise((resolve, reject) => {
    const started = performance.now();
    const child = spawn(process.execPath, argv, { cwd: root, env: { ...process.env, HT_RUSAGE_FILE: usageFile } });
    const out: Buffer[] = [];
    const err: Buffer[] = [];
    child.stdout.on('data', (b: Buffer) => out.push(b));
    child.stderr.on('data', (b: Buffer) => err.push(b));
    const timer = setTimeout(() => child.kill('SIGKILL'), KILL_AFTER_MS);
    child.on('error', reject);
    child.on('close', (code, signal) => {
      clearTimeout(timer);
      const seconds = (performance.now() - started) / 1000;
      const usage = existsSync(usageFile)
        ? (JSON.parse(readFileSync(usageFile, 'utf8')) as { maxRSS: number; cpuSeconds: number })
        : { maxRSS: NaN, cpuSeconds: NaN };
      const stdout = Buffer.concat(out).toString('utf8');
      const stderr = Buffer.concat(err).toString('utf8');
      resolve({ code, signal, stdout, stderr, seconds, cpuSeconds: usage.cpuSeconds, peakMB: usage.maxRSS / 1024 });
    });
  });
}

/** The strand roots (each strand's first point) of a hairtubes-strands document: bounding-box diagonal, distinct. */
function roots(path: string): { spread: number; distinct: number } {
  // Positions are in the groom frame where the document names one (world = origin + scale · point, issue 12 item 3).
  const doc = JSON.parse(readFileSync(path, 'utf8')) as { positions: number[]; offsets: number[]; frame?: { scale: number } };
  const scale = doc.frame?.scale ?? 1;
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  const distinct = new Set<string>();
  for (let s = 0; s + 1 < doc.offsets.length; s++) {
    const p = doc.positions.slice(3 * doc.offsets[s], 3 * doc.offsets[s] + 3);
    distinct.add(p.join(' '));
    for (let k = 0; k < 3; k++) {
      lo[k] = Math.min(lo[k], p[k]);
      hi[k] = Math.max(hi[k], p[k]);
    }
  }
  const spread = doc.offsets.length > 1 ? scale * Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) : 0;
  return { spread, distinct: distinct.size };
}

/** The wasm core's own status for a case refused at load, by its params or by the groom as a whole (the CLI
 *  prints only the message), from the Pipeline the CLI's session wraps. */
let corePromise: ReturnType<typeof loadCoreNode> | undefined;
async function coreStatus(c: CorpusCase, stage: 'load' | 'params' | 'groom'): Promise<{ ok: boolean; code?: string; message?: string }> {
  corePromise ??= loadCoreNode();
  const core = await corePromise;
  const p = new core.Pipeline();
  try {
    const ext = c.file.slice(c.file.lastIndexOf('.'));
    const format = ext === '.obj' ? 'obj' : ext === '.ply' ? 'ply' : 'auto';
    const load = JSON.parse(p.loadMesh(new Uint8Array(readFileSync(join(dir, c.file))), format)) as { ok: boolean };
    if (stage === 'load' || !load.ok) return load;
    if (c.style) {
      const params = JSON.parse(p.setParams(readFileSync(join(dir, c.style), 'utf8'))) as { ok: boolean };
      if (stage === 'params' || !params.ok) return params;
    }
    return JSON.parse(p.run()) as { ok: boolean };
  } finally {
    p.delete();
  }
}

/** The CLI names a failed tube on a line of its own: "hairtubes: tube ID: MESSAGE [CODE]". */
function namedOnStderr(stderr: string, tube: number, code: string): boolean {
  return stderr.split('\n').some((line) => line.startsWith(`hairtubes: tube ${tube}: `) && line.endsWith(` [${code}]`));
}

const timings: Array<[string, number, number, number]> = [];
afterAll(() => {
  // The slowest cases, for the record (npx vitest run tests/unit/adversarial.test.ts prints them).
  timings.sort((a, b) => b[1] - a[1]);
  const top = timings.slice(0, 8).map(([n, cpu, s, mb]) => `${n} ${cpu.toFixed(2)} s CPU (${s.toFixed(2)} s wall) ${mb.toFixed(0)} MB`);
  if (top.length) console.log(`adversarial corpus, slowest: ${top.join('; ')}`);
});

describe('the adversarial corpus', () => {
  it('exists (build/native/make_adversarial, run by scripts/setup.sh) and has at least 50 cases', () => {
    expect(cases.length).toBeGreaterThanOrEqual(50);
    expect(new Set(cases.map((c) => c.name)).size).toBe(cases.length);
    for (const c of cases) {
      expect(c.why, c.name).not.toBe('');
      expect(c.seconds, c.name).toBeLessThanOrEqual(5);
    }
  });
});

describe.concurrent('adversarial case, through the CLI', () => {
  for (const c of cases) {
    // HT_ADVERSARIAL_PENDING=1 runs the pending cases too (each should fail until its fix lands).
    if (c.pendingFix && process.env.HT_ADVERSARIAL_PENDING !== '1') {
      it.todo(`${c.name} (pending: ${c.pendingFix})`);
      continue;
    }
    it(c.name, async () => {
      const spreadFile = join(tmp, `${c.name}.strands.json`);
      const wantsSpread = 'hair' in c.expect && c.expect.hair.rootSpread !== undefined;
      const r = await slot(() => cli(c, wantsSpread ? ['-o', spreadFile] : []));
      const why = `${c.name} (${c.why}): exit ${r.code} ${r.signal ?? ''}\n${r.stderr.slice(0, 2000)}`;
      expect(r.signal, why).toBeNull();
      expect(r.stderr, why).not.toContain('internal error');
      expect(r.stderr, why).not.toMatch(/^\s+at .+[:(]/m); // no stack trace
      const e = c.expect;
      const path = join(dir, c.file);
      if ('error' in e && e.stage !== 'tube') {
        expect(r.code, why).toBe(2);
        const prefix = e.stage === 'params' ? `hairtubes: --style ${join(dir, c.style ?? '')}: ` : `hairtubes: ${path}: `;
        expect(r.stderr, why).toContain(prefix);
        expect(r.stderr.slice(r.stderr.indexOf(prefix) + prefix.length), why).toContain(e.message);
        // The code itself, from the same wasm core in this process (these cases fail before any strand is built).
        const status = await coreStatus(c, e.stage);
        expect(status.ok, why).toBe(false);
        expect(status.code, status.message).toBe(e.error);
      } else {
        const stats = JSON.parse(r.stdout) as Stats;
        for (const t of stats.tubes) expect(t.status, t.message).not.toBe('internal');
        if ('error' in e) {
          // Every tube fails; the CLI names each on stderr with its code and exits 3.
          expect(r.code, why).toBe(3);
          expect(stats.totals.groomed, why).toBe(0);
          const t = stats.tubes[e.tube ?? 0];
          expect(t.status, t.message).toBe(e.error);
          expect(t.message ?? '', why).toContain(e.message);
          expect(namedOnStderr(r.stderr, e.tube ?? 0, e.error), why).toBe(true);
        } else {
          const h = e.hair;
          const failed = h.failedTubes ?? [];
          expect(r.code, why).toBe(failed.length > 0 ? 3 : 0);
          expect(stats.totals.strands, why).toBeGreaterThanOrEqual(h.minStrands);
          expect(stats.totals.tubes, why).toBe(h.tubes);
          expect(stats.totals.groomed, why).toBe(h.groomed);
          for (const f of failed) {
            expect(stats.tubes[f.tube].status, why).toBe(f.code);
            expect(stats.tubes[f.tube].message ?? '', why).toContain(f.message);
            expect(namedOnStderr(r.stderr, f.tube, f.code), why).toBe(true);
          }
          if (h.warning !== undefined) {
            expect(stats.tubes.some((t) => t.warnings.some((w) => w.includes(h.warning ?? ''))), why).toBe(true);
          }
          if (h.meshWarning !== undefined) {
            expect(stats.warnings.some((w) => w.includes(h.meshWarning ?? '')), `${why}\nmesh warnings: ${stats.warnings.join('; ')}`).toBe(true);
            expect(r.stderr, why).toContain(`hairtubes: ${path}: warning: `);
          }
          if (h.rootSpread) {
            const got = roots(spreadFile);
            const fraction = got.spread / h.rootSpread.diameter;
            expect(fraction, `${c.name}: strand roots collapsed`).toBeGreaterThanOrEqual(h.rootSpread.minFraction);
            expect(fraction, `${c.name}: strand roots scattered`).toBeLessThanOrEqual(h.rootSpread.maxFraction);
            expect(got.distinct, `${c.name}: hairs share roots (float32 rounding)`)
              .toBeGreaterThanOrEqual(h.rootSpread.minDistinctFraction * stats.totals.strands);
          }
        }
      }
      timings.push([c.name, r.cpuSeconds, r.seconds, r.peakMB]);
      expect(r.cpuSeconds, `${c.name}: ${r.cpuSeconds.toFixed(2)} s CPU, stated ${c.seconds} s`).toBeLessThan(CPU_MARGIN * c.seconds);
      expect(r.seconds, `${c.name}: ${r.seconds.toFixed(2)} s wall, stated ${c.seconds} s`).toBeLessThan(WALL_MARGIN * c.seconds);
      expect(r.peakMB, `${c.name}: peak ${r.peakMB.toFixed(0)} MB, stated ${c.memoryMB} MB`).toBeLessThan(MEMORY_MARGIN * c.memoryMB);
    }, KILL_AFTER_MS + 60_000);
  }
});
