// The page bench (issue 13; docs/method.md §13): the built-in sample at 4000 hairs per tube (240,000 strands,
// 7.7 M points) in this machine's headless Chromium, lines at 20 % display. For each fast control, a change and
// its way back, `repeat` times: the time from window.hairtubes.setParams to its stats (the exact hair), when the
// preview was on screen, what the workers posted, and the longest main-thread task meanwhile; then a slider drag
// (a change every 40 ms, not awaited) and its longest task and longest gap between frames. With --tubes N, the
// groom is the benchmark groom of N tubes instead (make_fixtures --benchmark-groom, written to build/bench/ once):
// --tubes 250 at 4000 hairs is issue 13's 1 M strands. With --workers N the page runs N workers (Chromium is told
// the machine has N + 1 cores: the pool's default); --tubes 1 --hairs 100000 --workers 2 then grooms one tube in
// two parts (web/core/tubeParts.ts).
// Benchmarks measure, tests judge: nothing here fails on a figure. Prints a table and the JSON as its last line.
//   bash scripts/e2e.sh --bench [--repeat K] [--hairs N] [--percent P] [--tubes N] [--workers N]   (npm run bench:page)
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import type { Page } from 'playwright-core';
import { appUrl, launchChromium } from './browser';

interface Options { repeat: number; hairs: number; percent: number; tubes: number | null; workers: number | null }

function parseOptions(argv: readonly string[]): Options {
  const o: Options = { repeat: 3, hairs: 4000, percent: 20, tubes: null, workers: null };
  for (let i = 0; i < argv.length; i++) {
    const key = argv[i];
    const value = Number(argv[++i]);
    if (!Number.isInteger(value) || value < 1) throw new Error(`bench-page: ${key} expects a positive integer`);
    if (key === '--repeat') o.repeat = value;
    else if (key === '--hairs') o.hairs = value;
    else if (key === '--percent') o.percent = Math.min(100, value);
    else if (key === '--tubes') o.tubes = value;
    else if (key === '--workers') o.workers = value;
    else throw new Error(`bench-page: unknown option '${key}' (--repeat K, --hairs N, --percent P, --tubes N, --workers N)`);
  }
  return o;
}

// Each control's change and its way back, from the sample's opening style (the same keys the panel's sliders set).
const CONTROLS: Record<string, [change: object, back: object]> = {
  frizz: [{ frizz: { amplitude: 0.2 } }, { frizz: { amplitude: 0.05 } }],
  clump: [{ clump: { strength: 0.8 } }, { clump: { strength: 0.4 } }],
  strays: [{ strays: { percent: 4 } }, { strays: { percent: 1 } }],
  density: [{ density: { keys: [[0, 0.3], [0.7, 1], [1, 1]], interp: 'smooth' } }, { density: { keys: [[0, 1], [1, 1]], interp: 'linear' } }],
  hairsPerTube: [{ hairsPerTube: 3000 }, { hairsPerTube: 4000 }],
};

interface Sample {
  ms: number;          // setParams → its stats
  previewMs: number | null;  // the preview on screen, from the groom's start
  path: string;
  transferBytes: number;
  previewBytes: number | null;
  previewFirstStrands: number | null;  // of the preview's strands, the ones on screen at previewMs
  longestTask: number; // ms, the longest main-thread task meanwhile
}

async function timedSetParams(page: Page, patch: object): Promise<Sample> {
  return page.evaluate(async (p) => {
    const w = window as unknown as { __longtasks: number[] };
    const start = performance.now();
    const stats = await window.hairtubes!.setParams(p as never);
    const ms = performance.now() - start;
    let longestTask = 0;
    for (let i = 0; i + 1 < w.__longtasks.length; i += 2) {
      if (w.__longtasks[i + 1] >= start) longestTask = Math.max(longestTask, w.__longtasks[i]);
    }
    if (!stats) throw new Error(`setParams(${JSON.stringify(p)}) resolved without stats`);
    const d = stats.display;
    return {
      ms, previewMs: d.preview?.ms ?? null, path: d.path, transferBytes: d.transferBytes,
      previewBytes: d.preview?.transferBytes ?? null, previewFirstStrands: d.preview?.firstStrands ?? null, longestTask,
    };
  }, patch);
}

/** A drag: `steps` changes 40 ms apart, none awaited, then the last one's stats; longest task and frame gap. */
async function drag(page: Page, steps: number) {
  return page.evaluate(async (n) => {
    const w = window as unknown as { __longtasks: number[]; __frames: number[] };
    const start = performance.now();
    let last: Promise<unknown> = Promise.resolve();
    for (let k = 0; k < n; k++) {
      last = window.hairtubes!.setParams({ frizz: { amplitude: 0.05 + (0.2 * k) / n } } as never).catch(() => null);
      await new Promise((r) => setTimeout(r, 40));
    }
    await last;
    const ms = performance.now() - start;
    let longestTask = 0;
    for (let i = 0; i + 1 < w.__longtasks.length; i += 2) {
      if (w.__longtasks[i + 1] >= start) longestTask = Math.max(longestTask, w.__longtasks[i]);
    }
    const frames = w.__frames.filter((f) => f >= start);
    let maxFrameGap = 0;
    for (let i = 1; i < frames.length; i++) maxFrameGap = Math.max(maxFrameGap, frames[i] - frames[i - 1]);
    const previews = window.hairtubes!.debug.previews().filter((p) => p.at >= start).length;
    return { steps: n, ms, longestTask, maxFrameGap, frames: frames.length, previews };
  }, steps);
}

const median = (v: number[]) => {
  const s = [...v].sort((a, b) => a - b);
  return s.length === 0 ? 0 : s.length % 2 ? s[(s.length - 1) / 2] : 0.5 * (s[s.length / 2 - 1] + s[s.length / 2]);
};

/** The benchmark groom of `tubes` tubes, written once by the native make_fixtures (scripts/setup.sh builds it). */
function benchmarkGroom(tubes: number): string {
  const root = fileURLToPath(new URL('../../', import.meta.url));
  const file = `${root}build/bench/benchmark_groom_${tubes}.obj`;
  if (!existsSync(file)) {
    mkdirSync(`${root}build/bench`, { recursive: true });
    execFileSync(`${root}build/native/make_fixtures`, ['--benchmark-groom', String(tubes), file], { stdio: 'inherit' });
  }
  return file;
}

const o = parseOptions(process.argv.slice(2));
const meshFile = o.tubes === null ? null : benchmarkGroom(o.tubes);
const browser = await launchChromium();
try {
  const page = await browser.newPage({ viewport: { width: 1000, height: 700 } });
  // As text: tsx (esbuild, keepNames) would wrap a named function of a TypeScript callback in a __name() call the
  // page does not have, and the frame counter died silently (no frames were ever recorded).
  await page.addInitScript(`
    window.__longtasks = [];
    window.__frames = [];
    new PerformanceObserver((list) => {
      for (const e of list.getEntries()) window.__longtasks.push(e.duration, e.startTime);
    }).observe({ type: 'longtask', buffered: true });
    function tick(t) { window.__frames.push(t); requestAnimationFrame(tick); }
    requestAnimationFrame(tick);
  `);
  if (o.workers !== null) {
    // The pool's default is min(cores − 1, 4) workers (pool.ts defaultWorkerCount).
    const cdp = await page.context().newCDPSession(page);
    await cdp.send('Emulation.setHardwareConcurrencyOverride', { hardwareConcurrency: o.workers + 1 });
  }
  await page.goto(appUrl(), { waitUntil: 'load' });
  await page.waitForFunction(() => window.hairtubes !== undefined, undefined, { timeout: 60_000 });
  await page.evaluate(() => window.hairtubes!.ready());
  if (meshFile) {
    // Opened as an artist would: the file input (the groom at the default hairs per tube, then --hairs below).
    await page.setInputFiles('input[type=file]', meshFile);
    await page.waitForFunction((n) => window.hairtubes!.report?.tubes.length === n, o.tubes, { timeout: 120_000 });
    await page.evaluate(() => window.hairtubes!.ready());
  }
  await page.evaluate((p) => window.hairtubes!.setDisplay({ mode: 'fast', percent: p }), o.percent);
  const cold = await timedSetParams(page, { hairsPerTube: o.hairs });
  const groom = await page.evaluate(() => window.hairtubes!.stats);
  const controls: Record<string, { samples: Sample[]; ms: number; previewMs: number | null; transferMB: number; longestTask: number }> = {};
  for (const [name, [change, back]] of Object.entries(CONTROLS)) {
    const samples: Sample[] = [];
    for (let k = 0; k < o.repeat; k++) {
      samples.push(await timedSetParams(page, change));
      samples.push(await timedSetParams(page, back));
    }
    const previews = samples.map((s) => s.previewMs).filter((v): v is number => v !== null);
    controls[name] = {
      samples,
      ms: median(samples.map((s) => s.ms)),
      previewMs: previews.length ? median(previews) : null,
      transferMB: median(samples.map((s) => s.transferBytes)) / 1e6,
      longestTask: Math.max(...samples.map((s) => s.longestTask)),
    };
  }
  const dragged = await drag(page, 15);
  const result = {
    date: new Date().toISOString(),
    groom: { mesh: meshFile ? `benchmark groom, ${o.tubes} tubes` : 'sample', tubes: groom?.tubes, strands: groom?.strands, points: groom?.points, hairsPerTube: o.hairs, displayPercent: o.percent },
    workers: await page.evaluate(() => window.hairtubes!.debug.workers().map((w) => ({ tubes: w.tubes.length, parts: w.parts ?? [] }))),
    repeat: o.repeat,
    cold: { hairsPerTube: o.hairs, ...cold },
    controls,
    drag: dragged,
  };
  const pad = (s: string, n: number) => s.padStart(n);
  console.log(`hairtubes page bench: ${meshFile ? `the benchmark groom of ${o.tubes} tubes` : 'the sample'} at ${o.hairs} hairs per tube (${groom?.strands} strands, ${groom?.points} points), ` +
    `lines at ${o.percent} %; median of ${2 * o.repeat} changes per control`);
  console.log(`${'control'.padEnd(14)}${pad('exact ms', 10)}${pad('preview ms', 12)}${pad('first strands', 15)}${pad('posted MB', 11)}${pad('longest task', 14)}  path`);
  for (const [name, c] of Object.entries(controls)) {
    const first = c.samples.map((s) => s.previewFirstStrands).filter((v): v is number => v !== null);
    console.log(`${name.padEnd(14)}${pad(c.ms.toFixed(0), 10)}${pad(c.previewMs === null ? '—' : c.previewMs.toFixed(0), 12)}` +
      `${pad(first.length ? median(first).toFixed(0) : '—', 15)}` +
      `${pad(c.transferMB.toFixed(1), 11)}${pad(c.longestTask.toFixed(0), 14)}  ${[...new Set(c.samples.map((s) => s.path))].join('/')}`);
  }
  console.log(`drag (${dragged.steps} frizz changes 40 ms apart): ${dragged.ms.toFixed(0)} ms to the last one's stats, ${dragged.previews} previews, ` +
    `longest task ${dragged.longestTask.toFixed(0)} ms, ` +
    (dragged.frames > 1 ? `longest gap between frames ${dragged.maxFrameGap.toFixed(0)} ms over ${dragged.frames} frames` : 'no animation frame during the drag'));
  console.log(JSON.stringify(result));
} finally {
  await browser.close();
}
