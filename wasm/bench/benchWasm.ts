// The wasm benchmark (docs/method.md §13): the native bench's scenarios through CoreSession on the wasm core in Node, side by
// side with build/native/hairtubes_bench --json when it is built. Prints a table (stage × native/wasm, the §13
// target next to each figure), writes the combined JSON to build/bench/bench.json (or $HAIRTUBES_BENCH_OUT) and prints it
// as the last line.
//   node wasm/bench/bench-wasm.mjs [--json] [--tubes N] [--repeat K]
// Benchmarks measure, tests judge: a missed target is printed, not an error.
import { spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, statSync, writeFileSync } from 'node:fs';
import { dirname, relative } from 'node:path';
import { fileURLToPath } from 'node:url';
import { loadCoreNode } from '../../web/core/loadCoreNode';
import { CoreSession, type GroomParamsPatch, type GroomStats, type HairtubesCore, type StageCounters, type StrandBuffers } from '../../web/core/session';

const root = fileURLToPath(new URL('../../', import.meta.url));
const groomPath = `${root}build/fixtures/benchmark_groom.obj`;
const nativeBench = `${root}build/native/hairtubes_bench`;
// Where the combined JSON goes: HAIRTUBES_BENCH_OUT (a file; the suite's harness test writes a temporary one),
// else build/bench/bench.json.
const outFile = process.env.HAIRTUBES_BENCH_OUT || `${root}build/bench/bench.json`;

/** docs/method.md §13, for WebAssembly on a 2-core machine. */
const TARGETS = {
  coldMs: 1500,
  restyleMs: 100,
  perTubeParameterizationMs: 5,
  wasmOverNative: 1.5,
};

interface Options {
  json: boolean;
  tubes: number;
  repeat: number;
}

function parseOptions(argv: readonly string[]): Options {
  const o: Options = { json: false, tubes: 100, repeat: 1 };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const positive = (): number => {
      const v = argv[++i];
      if (v === undefined || !/^\d+$/.test(v) || Number(v) < 1) fail(`option ${a} expects a positive integer`);
      return Number(v);
    };
    if (a === '--json') o.json = true;
    else if (a === '--tubes') o.tubes = positive();
    else if (a === '--repeat') o.repeat = positive();
    else if (a === '-h' || a === '--help') {
      process.stdout.write('usage: node wasm/bench/bench-wasm.mjs [--json] [--tubes N] [--repeat K]\n');
      process.exit(0);
    } else fail(`unknown option '${a}'`);
  }
  return o;
}

function fail(message: string): never {
  process.stderr.write(`bench-wasm: ${message}\nusage: node wasm/bench/bench-wasm.mjs [--json] [--tubes N] [--repeat K]\n`);
  process.exit(2);
}

// --- statistics --------------------------------------------------------------------------------------------------------

function median(values: readonly number[]): number {
  if (values.length === 0) return 0;
  const v = [...values].sort((a, b) => a - b);
  const n = v.length;
  return n % 2 ? v[(n - 1) / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

interface Summary { mean: number; median: number; max: number; n: number }
function summary(values: readonly number[]): Summary {
  if (values.length === 0) return { mean: 0, median: 0, max: 0, n: 0 };
  return {
    mean: values.reduce((a, b) => a + b, 0) / values.length,
    median: median(values),
    max: Math.max(...values),
    n: values.length,
  };
}

const STAGES = ['load', 'operators', 'field', 'rings', 'strands', 'style', 'segments', 'buffers', 'run'] as const;
const TUBE_STAGES = ['operators', 'field', 'rings', 'strands'] as const;
type Stage = (typeof STAGES)[number];

function stageMedians(stats: readonly GroomStats[]): Record<Stage, number> {
  const out = {} as Record<Stage, number>;
  for (const s of STAGES) out[s] = median(stats.map((x) => x.totals.ms[s]));
  return out;
}

function perTube(stats: GroomStats): Record<string, Summary> {
  const out: Record<string, Summary> = {};
  for (const s of TUBE_STAGES) out[s] = summary(stats.tubes.map((t) => t.ms[s]));
  out.operatorsAndField = summary(stats.tubes.map((t) => t.ms.operators + t.ms.field));
  out.parameterization = summary(stats.tubes.map((t) => t.ms.operators + t.ms.field + t.ms.rings + (t.ms.segments ?? 0)));
  return out;
}

function counterDelta(a: StageCounters, b: StageCounters): StageCounters {
  const out = {} as StageCounters;
  for (const k of Object.keys(a) as Array<keyof StageCounters>) out[k] = b[k] - a[k];
  return out;
}

const untouched = (d: StageCounters): boolean => d.eigenSolves === 0 && d.fields === 0 && d.operators === 0;

// --- scenarios ---------------------------------------------------------------------------------------------------------

const BASE = { hairsPerTube: 4000, isolines: 32 };
const RESTYLES = {
  restyleA: { changed: { hairsPerTube: 3000 }, restored: { hairsPerTube: 4000 } },
  restyleB: {
    changed: { density: { keys: [[0, 0.3], [0.7, 1], [1, 1]], interp: 'smooth' } },
    restored: { density: { keys: [[0, 1], [1, 1]], interp: 'linear' } },
  },
} as const;
// One restyle per style control (docs/method.md §9–10), from the unstyled groom and back; the same list as bench.cpp.
const STYLE_RESTYLES = {
  clump: { changed: { clump: { count: 8, strength: 0.5 } }, restored: { clump: { count: 0 } } },
  frizz: { changed: { frizz: { amplitude: 0.1 } }, restored: { frizz: { amplitude: 0 } } },
  strays: { changed: { strays: { percent: 5 } }, restored: { strays: { percent: 0 } } },
  fracture: { changed: { fracture: { enabled: true, cells: 5 } }, restored: { fracture: { enabled: false } } },
} as const;
type RestyleSpec = { changed: object; restored: object };

/** With --tubes N below the file's count, groom only tubes 0…N−1 (the file always holds the full groom). */
function activate(session: CoreSession, tubes: number): void {
  if (tubes < session.tubeCount()) session.setActiveTubes([...Array(tubes).keys()]);
}

/**
 * The strand buffers the bench holds from its last run: a restyle copies out only the arrays that changed, into
 * these (RunOptions.recycle: memory already touched, where a fresh array's page faults cost 8–14× the copy).
 */
interface Held {
  buffers?: StrandBuffers;
}

function restyle(session: CoreSession, r: RestyleSpec, repeat: number, held: Held) {
  const before = session.counters();
  const runs: number[] = [];
  const stats: GroomStats[] = [];
  let delta: StageCounters | undefined;
  for (let k = 0; k < repeat; k++) {
    const start = performance.now();
    session.setParams(r.changed as GroomParamsPatch);
    const result = session.run({ debug: false, reuse: held.buffers, recycle: held.buffers, checksum: false });
    runs.push(performance.now() - start);
    held.buffers = result.buffers;
    stats.push(result.stats);
    if (k === 0) delta = counterDelta(before, session.counters());
    session.setParams(r.restored as GroomParamsPatch);
    held.buffers = session.run({ debug: false, reuse: held.buffers, recycle: held.buffers, checksum: false }).buffers;
  }
  const loopDelta = counterDelta(before, session.counters());
  return {
    change: r.changed,
    ms: median(runs),
    runs,
    stages: stageMedians(stats),
    counterDelta: delta!,
    counterDeltaAllRuns: loopDelta,
    noEigenResolve: untouched(delta!) && untouched(loopDelta),
    strands: stats[0].totals.strands,
    points: stats[0].totals.points,
  };
}

/**
 * One memory pass (issue 11): write a Float32Array the size of the positions buffer once, the value depending on the
 * index so the stores stay. A first pass faults the pages in, then `passes` timed ones (median): what one write of
 * the strand buffers costs at best in this runtime, the unit the figures are also given in. The values come from a
 * 64 K-float block copied along the array: an element-by-element JS loop measures V8 (~160 ms here), not memory.
 */
function memoryPass(floats: number, passes: number) {
  const a = new Float32Array(floats);
  const block = new Float32Array(Math.min(floats, 1 << 16));
  const pass = (salt: number): number => {
    const start = performance.now();
    for (let i = 0; i < block.length; i++) block[i] = (i & 1023) + salt;
    for (let at = 0; at < floats; at += block.length) {
      a.set(at + block.length <= floats ? block : block.subarray(0, floats - at), at);
    }
    const ms = performance.now() - start;
    if (floats > 0 && Number.isNaN(a[floats >> 1])) throw new Error('memory pass: unreachable');
    return ms;
  };
  const firstMs = floats > 0 ? pass(0.5) : 0;
  const runs: number[] = [];
  for (let k = 0; k < passes && floats > 0; k++) runs.push(pass(k));
  return { ms: median(runs), firstMs, bytes: floats * 4, runs };
}

const NS_PER_POINT_STAGES = ['strands', 'style', 'buffers', 'run'] as const;

/** Beside a scenario's ms figures: each as a multiple of the memory pass, the point-proportional ones in ns per point. */
function annotate<T extends { ms: number; stages: Record<Stage, number> }>(scenario: T, passMs: number, points: number) {
  const x = (ms: number) => (passMs > 0 ? ms / passMs : null);
  const ns = (ms: number) => (points > 0 ? (ms * 1e6) / points : null);
  return {
    ...scenario,
    xMemoryPass: x(scenario.ms),
    nsPerPoint: ns(scenario.ms),
    stagesXMemoryPass: Object.fromEntries(STAGES.map((s) => [s, x(scenario.stages[s])])) as Record<Stage, number | null>,
    stagesNsPerPoint: Object.fromEntries(NS_PER_POINT_STAGES.map((s) => [s, ns(scenario.stages[s])])) as Record<
      (typeof NS_PER_POINT_STAGES)[number],
      number | null
    >,
  };
}

function wasmHeapBytes(core: HairtubesCore): number | null {
  // Emscripten 3.1.6 still hangs HEAP8 on the module object; the d.ts does not declare it (not part of our API).
  const heap = (core as unknown as { HEAP8?: Int8Array }).HEAP8;
  return heap ? heap.buffer.byteLength : null;
}

/**
 * The resident size of the wasm memory (MB), from the process's mappings (Linux): the one mapping exactly the
 * memory's size, as V8 maps it. The heap's size is its high-water mark, grown in steps; the pages it never touched
 * (growth slack, the core's untouched out-of-memory reserve) take no RSS. Null where /proc is not there or no
 * mapping matches.
 */
function wasmHeapResidentMB(heapBytes: number | null): number | null {
  if (heapBytes === null) return null;
  let smaps: string;
  try {
    smaps = readFileSync('/proc/self/smaps', 'utf8');
  } catch {
    return null;
  }
  const want = heapBytes / 1024;  // kB
  let size = -1;
  for (const line of smaps.split('\n')) {
    if (/^[0-9a-f]+-[0-9a-f]+ /.test(line)) size = -1;
    const m = /^(Size|Rss):\s+(\d+) kB/.exec(line);
    if (!m) continue;
    if (m[1] === 'Size') size = Number(m[2]);
    else if (size === want) return Number(m[2]) / 1024;
  }
  return null;
}

async function benchWasm(o: Options) {
  if (!existsSync(groomPath)) fail(`${groomPath} is missing: run "npm run setup" (make_fixtures writes it)`);
  // The file is read for each load and not held after it (17.5 MB the app's workers do not keep either).
  const fileBytes = statSync(groomPath).size;
  const core = await loadCoreNode();

  const coldRuns: number[] = [];
  const coldStats: GroomStats[] = [];
  const checksumRuns: number[] = [];  // the stats record with the checksum (FNV-1a of the positions), after a cold run
  let warm: CoreSession | undefined;
  const held: Held = {};
  for (let k = 0; k < o.repeat; k++) {
    warm?.dispose();
    const session = new CoreSession(core);
    const bytes = readFileSync(groomPath);
    const start = performance.now();
    session.loadMesh(bytes, 'obj');
    session.setParams(BASE);
    activate(session, o.tubes);
    // As the worker runs it (handler.ts) and as the native bench times it: the checksum is not part of bytes →
    // buffers (the app's merge hashes the merged positions), so it is timed on its own below.
    const { buffers } = session.run({ debug: false, checksum: false });
    coldRuns.push(performance.now() - start);
    const hashStart = performance.now();
    const stats = session.stats();
    checksumRuns.push(performance.now() - hashStart);
    coldStats.push(stats);
    held.buffers = buffers;
    warm = session;
  }
  const session = warm!;
  const last = coldStats[coldStats.length - 1];
  const afterCold = session.counters();
  const restyleA = restyle(session, RESTYLES.restyleA, o.repeat, held);
  const restyleB = restyle(session, RESTYLES.restyleB, o.repeat, held);
  const styleRestyles = Object.fromEntries(
    Object.entries(STYLE_RESTYLES).map(([name, r]) => [name, restyle(session, r, o.repeat, held)]),
  ) as Record<keyof typeof STYLE_RESTYLES, ReturnType<typeof restyle>>;
  const heapAfterGroom = wasmHeapBytes(core);
  const heapResidentMB = wasmHeapResidentMB(heapAfterGroom);
  session.dispose();

  // Tube 0 alone, fresh pipeline each run (the native bench's firstTube).
  const first: number[] = [];
  for (let k = 0; k < o.repeat; k++) {
    const s = new CoreSession(core);
    s.loadMesh(readFileSync(groomPath), 'obj');
    s.setParams(BASE);
    s.setActiveTubes([0]);
    const { stats } = s.run({ debug: false });
    first.push(stats.tubes[0].ms.operators + stats.tubes[0].ms.field);
    s.dispose();
  }

  // The process's peak is read before the memory pass, whose array is not the core's.
  const peakRssMB = process.resourceUsage().maxRSS / 1024;
  const rssMB = process.memoryUsage().rss / (1024 * 1024);
  const pass = memoryPass(last.totals.points * 3, 3);
  const cold = { ms: median(coldRuns), runs: coldRuns, stages: stageMedians(coldStats), perTube: perTube(last), counters: afterCold };

  return {
    build: 'wasm',
    repeat: o.repeat,
    groom: { tubes: last.totals.tubes, file: 'build/fixtures/benchmark_groom.obj', bytes: fileBytes, ...BASE },
    cold: annotate(cold, pass.ms, last.totals.points),
    restyleA: annotate(restyleA, pass.ms, restyleA.points),
    restyleB: annotate(restyleB, pass.ms, restyleB.points),
    styleRestyles: Object.fromEntries(
      Object.entries(styleRestyles).map(([name, r]) => [name, annotate(r, pass.ms, r.points)]),
    ) as Record<keyof typeof STYLE_RESTYLES, ReturnType<typeof annotate<ReturnType<typeof restyle>>>>,
    noEigenResolveOnRestyle:
      restyleA.noEigenResolve && restyleB.noEigenResolve && Object.values(styleRestyles).every((r) => r.noEigenResolve),
    totals: {
      tubes: last.totals.tubes, groomed: last.totals.groomed, failed: last.totals.failed,
      strands: last.totals.strands, points: last.totals.points,
    },
    checksum: last.checksum,
    checksumMs: median(checksumRuns),
    firstTube: { cold: first[0], median: median(first) },
    // maxRSS is the process's peak (kB); rss is now. The heap only grows, so its size now is its peak.
    peakRssMB,
    rssMB,
    memoryPass: pass,
    memoryPassMs: pass.ms,
    wasmHeapMB: heapAfterGroom === null ? null : heapAfterGroom / (1024 * 1024),
    wasmHeapResidentMB: heapResidentMB,
  };
}

type WasmResult = Awaited<ReturnType<typeof benchWasm>>;
// The native bench's --json has the same shape (plus singleTube); read loosely, it may be absent or older.
type NativeResult = Partial<WasmResult> & { singleTube?: { cold: { total: number }; median: { total: number }; vertices: number; field: string } };

function benchNative(o: Options): { result?: NativeResult; note?: string } {
  if (!existsSync(nativeBench)) return { note: 'build/native/hairtubes_bench not built' };
  // --groom: the native build grooms the very file the wasm build loaded, so the checksums must agree.
  const args = ['--json', '--groom', groomPath, '--tubes', String(o.tubes), '--repeat', String(o.repeat)];
  const run = spawnSync(nativeBench, args, {
    encoding: 'utf8',
    maxBuffer: 64 * 1024 * 1024,
  });
  if (run.status !== 0) return { note: `hairtubes_bench exited ${run.status}: ${run.stderr.trim().slice(0, 300)}` };
  const lines = run.stdout.trim().split('\n');
  try {
    return { result: JSON.parse(lines[lines.length - 1]) as NativeResult };
  } catch {
    return { note: 'hairtubes_bench --json printed no JSON' };
  }
}

// --- the table ---------------------------------------------------------------------------------------------------------

type Row = [label: string, native: number | null | undefined, wasm: number | null | undefined, target: string, ratio?: boolean, rel?: Rel];
/** A figure relative to the memory pass (× pass) and per point (ns/pt), native and wasm. */
type Rel = { nx?: number | null; wx?: number | null; nns?: number | null; wns?: number | null };
type Annotated = { xMemoryPass?: number | null; nsPerPoint?: number | null; stagesXMemoryPass?: Partial<Record<string, number | null>>; stagesNsPerPoint?: Partial<Record<string, number | null>> };

function rel(n: Annotated | undefined, w: Annotated, stage?: string): Rel {
  if (stage === undefined) return { nx: n?.xMemoryPass, wx: w.xMemoryPass, nns: n?.nsPerPoint, wns: w.nsPerPoint };
  return { nx: n?.stagesXMemoryPass?.[stage], wx: w.stagesXMemoryPass?.[stage], nns: n?.stagesNsPerPoint?.[stage], wns: w.stagesNsPerPoint?.[stage] };
}

function fmt(v: number | null | undefined, unit = 'ms'): string {
  if (v === null || v === undefined || !Number.isFinite(v)) return '—';
  return `${v.toFixed(v < 10 ? 3 : 1)} ${unit}`;
}

function table(native: NativeResult | undefined, wasm: WasmResult, nativeNote?: string): string {
  const rows: Row[] = [
    ['cold: bytes → buffers', native?.cold?.ms, wasm.cold.ms, `≤ ${TARGETS.coldMs} ms`, true, rel(native?.cold, wasm.cold)],
    ...STAGES.map((s): Row => [`  cold ${s} (all tubes)`, native?.cold?.stages?.[s], wasm.cold.stages[s], '', true, rel(native?.cold, wasm.cold, s)]),
    ...(['operators', 'field', 'rings', 'strands', 'operatorsAndField', 'parameterization'] as const).flatMap((s): Row[] => [
      [`  per tube ${s} mean`, native?.cold?.perTube?.[s]?.mean, wasm.cold.perTube[s].mean, s === 'parameterization' ? `≤ ${TARGETS.perTubeParameterizationMs} ms` : '', true],
      [`  per tube ${s} median`, native?.cold?.perTube?.[s]?.median, wasm.cold.perTube[s].median, '', true],
      [`  per tube ${s} max`, native?.cold?.perTube?.[s]?.max, wasm.cold.perTube[s].max, '', true],
    ]),
    ['restyle A (hairsPerTube 4000→3000)', native?.restyleA?.ms, wasm.restyleA.ms, `≤ ${TARGETS.restyleMs} ms`, true, rel(native?.restyleA, wasm.restyleA)],
    ...(['strands', 'buffers', 'run'] as const).map((s): Row => [`  restyle A ${s}`, native?.restyleA?.stages?.[s], wasm.restyleA.stages[s], '', true, rel(native?.restyleA, wasm.restyleA, s)]),
    ['restyle B (density ramp)', native?.restyleB?.ms, wasm.restyleB.ms, `≤ ${TARGETS.restyleMs} ms`, true, rel(native?.restyleB, wasm.restyleB)],
    ...(['strands', 'buffers', 'run'] as const).map((s): Row => [`  restyle B ${s}`, native?.restyleB?.stages?.[s], wasm.restyleB.stages[s], '', true, rel(native?.restyleB, wasm.restyleB, s)]),
    ...(Object.keys(STYLE_RESTYLES) as Array<keyof typeof STYLE_RESTYLES>).flatMap((name): Row[] => [
      [`style ${name} ${JSON.stringify(STYLE_RESTYLES[name].changed)}`, native?.styleRestyles?.[name]?.ms, wasm.styleRestyles[name].ms, `≤ ${TARGETS.restyleMs} ms`, true, rel(native?.styleRestyles?.[name], wasm.styleRestyles[name])],
      [`  style ${name}: style stage`, native?.styleRestyles?.[name]?.stages?.style, wasm.styleRestyles[name].stages.style, '', true, rel(native?.styleRestyles?.[name], wasm.styleRestyles[name], 'style')],
    ]),
    ['checksum: the stats with FNV-1a of the positions', native?.checksumMs, wasm.checksumMs, '', true],
    ['tube 0 alone: operators + field (cold)', native?.firstTube?.cold, wasm.firstTube.cold, `≤ ${TARGETS.perTubeParameterizationMs} ms`, true],
    ['tube 0 alone: operators + field (median)', native?.firstTube?.median, wasm.firstTube.median, `≤ ${TARGETS.perTubeParameterizationMs} ms`, true],
    ['single 24×96 tube: operators + field (cold)', native?.singleTube?.cold.total, undefined, `≤ ${TARGETS.perTubeParameterizationMs} ms`],
    ['single 24×96 tube: operators + field (median)', native?.singleTube?.median.total, undefined, `≤ ${TARGETS.perTubeParameterizationMs} ms`],
  ];
  // × pass: the figure over one memory pass of the same runtime; ns/pt: per point of the groom.
  const header = ['figure', 'native', 'wasm', 'wasm/native', 'native × pass', 'wasm × pass', 'native ns/pt', 'wasm ns/pt', 'target (§13)'];
  const num = (v: number | null | undefined, digits: number) => (v === null || v === undefined || !Number.isFinite(v) ? '' : v.toFixed(digits));
  const body = rows.map(([label, n, w, target, ratio, r]) => [
    label,
    fmt(n),
    fmt(w),
    ratio && n && w && n > 0 ? `${(w / n).toFixed(2)}×` : '',
    num(r?.nx, 2),
    num(r?.wx, 2),
    num(r?.nns, 1),
    num(r?.wns, 1),
    target,
  ]);
  body.unshift(['memory pass (write the positions once)', fmt(native?.memoryPassMs), fmt(wasm.memoryPassMs), '', '1.00', '1.00', '', '', '']);
  body.push(['peak RSS', fmt(native?.peakRssMB, 'MB'), fmt(wasm.peakRssMB, 'MB'), '', '', '', '', '', '']);
  body.push(['wasm heap (after the groom)', '', fmt(wasm.wasmHeapMB, 'MB'), '', '', '', '', '', '']);
  body.push(['  of it resident', '', fmt(wasm.wasmHeapResidentMB, 'MB'), '', '', '', '', '', '']);
  const widths = header.map((h, i) => Math.max(h.length, ...body.map((r) => r[i].length)));
  const line = (r: string[]) => r.map((c, i) => (i === 0 ? c.padEnd(widths[i]) : c.padStart(widths[i]))).join('  ');
  const lines = [
    `hairtubes bench: ${wasm.groom.tubes} tubes × ${BASE.hairsPerTube} hairs, ${BASE.isolines} isolines; median of ${wasm.repeat} run(s)`,
    line(header),
    widths.map((w) => '-'.repeat(w)).join('  '),
    ...body.map(line),
    `no eigen re-solve on restyle: native ${native?.noEigenResolveOnRestyle === undefined ? '—' : native.noEigenResolveOnRestyle ? 'yes' : 'NO'}, ` +
      `wasm ${wasm.noEigenResolveOnRestyle ? 'yes' : 'NO'} (counter deltas A ${JSON.stringify(wasm.restyleA.counterDelta)}, B ${JSON.stringify(wasm.restyleB.counterDelta)})`,
    `checksum: native ${native?.checksum ?? '—'}, wasm ${wasm.checksum}${native?.checksum ? (native.checksum === wasm.checksum ? ' (identical)' : ' (DIFFERENT)') : ''}`,
    `strands ${wasm.totals.strands}, points ${wasm.totals.points}, groomed ${wasm.totals.groomed}/${wasm.totals.tubes}`,
  ];
  if (nativeNote) lines.push(`native: ${nativeNote}`);
  return lines.join('\n');
}

function ratio(n: number | undefined, w: number): number | null {
  return n && n > 0 ? w / n : null;
}

const options = parseOptions(process.argv.slice(2));
const wasm = await benchWasm(options);
const { result: native, note } = benchNative(options);
const combined = {
  date: new Date().toISOString(),
  targets: TARGETS,
  native: native ?? null,
  nativeNote: note ?? null,
  wasm,
  ratios: {
    cold: ratio(native?.cold?.ms, wasm.cold.ms),
    restyleA: ratio(native?.restyleA?.ms, wasm.restyleA.ms),
    restyleB: ratio(native?.restyleB?.ms, wasm.restyleB.ms),
    perTubeParameterizationMean: ratio(native?.cold?.perTube?.parameterization?.mean, wasm.cold.perTube.parameterization.mean),
    firstTube: ratio(native?.firstTube?.median, wasm.firstTube.median),
    memoryPass: ratio(native?.memoryPassMs, wasm.memoryPassMs),
  },
  checksumsMatch: native?.checksum === undefined ? null : native.checksum === wasm.checksum,
};
mkdirSync(dirname(outFile), { recursive: true });
writeFileSync(outFile, `${JSON.stringify(combined, null, 2)}\n`);
if (!options.json) process.stdout.write(`${table(native, wasm, note)}\nwrote ${relative(root, outFile) || outFile}\n`);
process.stdout.write(`${JSON.stringify(combined)}\n`);
