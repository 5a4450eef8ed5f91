// The tab never freezes (issue 12, item 5): a 1,000-tube groom and a 1 M-face tube, opened through the page's
// file input in headless Chromium. Asserted: the known answers (tube, strand and point counts; progress moves
// through the tubes; Cancel stops the 1 M-face groom and the next mesh grooms). Reported, not asserted (timings
// depend on the machine): the longest main-thread task (PerformanceObserver 'longtask') and the longest gap
// between animation frames while each big mesh opens and grooms (until 5 s after the groom, so the new hair's
// first frames count). On this machine WebGL runs on SwiftShader, whose frames are part of these tasks.
// The meshes are written by tests/unit/support/tubeObj.ts into build/e2e/big/ (about 15 MB and 60 MB).
// Run by scripts/e2e.sh, which serves the built app and sets HAIRTUBES_E2E_URL.
import { existsSync, mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { cylindersObj, manyCylindersObj } from '../unit/support/tubeObj';
import { type AppStats as Stats, appUrl, launchChromium } from './browser';

const root = fileURLToPath(new URL('../../', import.meta.url));
const url = appUrl();
const dir = join(root, 'build/e2e/big');
const THOUSAND = join(dir, 'thousand_tubes.obj');
const MILLION = join(dir, 'million_faces.obj');
const HAIRS = 200;

function writeOnce(path: string, make: () => string): void {
  if (existsSync(path)) return;
  mkdirSync(dir, { recursive: true });
  writeFileSync(path, make());
}

interface Responsiveness {
  longest: number;
  longTasks: number;
  top: string;
  maxFrameGap: number;
  frames: number;
}

describe('big grooms keep the tab responsive', () => {
  let browser: Browser;
  let page: Page;
  const consoleErrors: string[] = [];

  const stats = () => page.evaluate(() => window.hairtubes!.ready() as Promise<Stats | null>);
  const now = () => page.evaluate(() => performance.now());
  const open = (path: string) => page.setInputFiles('input[type=file]', path);

  /** Long tasks and animation-frame gaps since `since` (page time, ms). */
  async function responsiveness(since: number): Promise<Responsiveness> {
    return page.evaluate((t0) => {
      const w = window as unknown as { __longtasks: number[]; __frames: number[] };
      const tasks: Array<{ d: number; s: number }> = [];
      for (let i = 0; i + 1 < w.__longtasks.length; i += 2) if (w.__longtasks[i + 1] >= t0) tasks.push({ d: w.__longtasks[i], s: w.__longtasks[i + 1] });
      const frames = w.__frames.filter((f) => f >= t0);
      let maxFrameGap = 0;
      for (let i = 1; i < frames.length; i++) maxFrameGap = Math.max(maxFrameGap, frames[i] - frames[i - 1]);
      const top = [...tasks].sort((a, b) => b.d - a.d).slice(0, 5).map((x) => `${x.d.toFixed(0)} ms at +${((x.s - t0) / 1000).toFixed(1)} s`).join(', ');
      return { longest: tasks.reduce((m, x) => Math.max(m, x.d), 0), longTasks: tasks.length, top, maxFrameGap, frames: frames.length };
    }, since);
  }

  /** Progress labels seen while waiting for `done` (sampled every 100 ms). */
  async function watchProgress(done: () => Promise<boolean>, timeoutMs: number): Promise<string[]> {
    const seen: string[] = [];
    const end = Date.now() + timeoutMs;
    while (Date.now() < end) {
      const label = await page.evaluate(() => {
        const box = document.querySelector<HTMLElement>('.groom-progress');
        return box && !box.hidden ? box.querySelector('.progress-label')?.textContent ?? '' : '';
      });
      if (label && seen[seen.length - 1] !== label) seen.push(label);
      if (await done()) return seen;
      await new Promise((r) => setTimeout(r, 100));
    }
    throw new Error(`timed out; progress seen: ${seen.join(' | ')}`);
  }

  beforeAll(async () => {
    writeOnce(THOUSAND, () => manyCylindersObj(1000));
    writeOnce(MILLION, () => cylindersObj([{ around: 1000, along: 1000, radius: 0.5, length: 4 }]));
    browser = await launchChromium();
    const context = await browser.newContext({ viewport: { width: 1000, height: 700 } });
    page = await context.newPage();
    page.on('console', (msg) => {
      if (msg.type() === 'error') consoleErrors.push(`console: ${msg.text()}`);
    });
    page.on('pageerror', (error) => consoleErrors.push(`pageerror: ${error.message}`));
    await page.addInitScript(() => {
      const w = window as unknown as { __longtasks: number[]; __frames: number[] };
      w.__longtasks = [];
      w.__frames = [];
      try {
        new PerformanceObserver((list) => {
          for (const entry of list.getEntries()) w.__longtasks.push(entry.duration, entry.startTime);
        }).observe({ type: 'longtask', buffered: true });
      } catch {
        /* no longtask timing: the report shows none */
      }
      const tick = (t: number) => { w.__frames.push(t); requestAnimationFrame(tick); };
      requestAnimationFrame(tick);
    });
    await page.goto(url, { waitUntil: 'load' });
    await page.waitForFunction(() => window.hairtubes !== undefined, undefined, { timeout: 60000, polling: 10 });
    await stats();
    await page.evaluate(() => window.hairtubes!.setDisplay({ mode: 'fast', percent: 10 }));
    await page.evaluate((h) => window.hairtubes!.setParams({ hairsPerTube: h }), HAIRS);
  }, 240000);

  afterAll(async () => {
    await browser?.close();
  });

  it('opens and grooms 1,000 tubes with live progress', { timeout: 400000 }, async () => {
    const t0 = await now();
    const started = Date.now();
    await open(THOUSAND);
    const seen = await watchProgress(async () => (await page.evaluate(() => window.hairtubes!.stats?.tubes ?? 0)) === 1000, 360000);
    const s = (await stats())!;
    const wallMs = Date.now() - started;
    expect(s).toMatchObject({ tubes: 1000, groomedTubes: 1000, strands: 1000 * HAIRS, errors: [] });
    // The hair goes up after the groom (built between frames, then drawn): measure past that too.
    await page.waitForTimeout(5000);
    // Progress moved through the tubes while the groom ran ("k / 1000 tubes"), more than once.
    const counts = seen.map((l) => /^(\d+) \/ 1000 tubes/.exec(l)?.[1]).filter((c): c is string => c !== undefined).map(Number);
    expect(new Set(counts).size).toBeGreaterThanOrEqual(3);
    const r = await responsiveness(t0);
    console.log(`e2e big: 1,000 tubes × ${HAIRS} hairs (${s.points} points) opened and groomed in ${(wallMs / 1000).toFixed(1)} s; `
      + `longest main-thread task ${r.longest.toFixed(0)} ms (${r.longTasks} over 50 ms: ${r.top || 'none'}); `
      + `longest gap between frames ${r.maxFrameGap.toFixed(0)} ms over ${r.frames} frames; ${counts.length} progress readings`);
  });

  it('opens a 1 M-face tube with live progress, and Cancel stops its groom', { timeout: 400000 }, async () => {
    const t0 = await now();
    const before = await page.evaluate(() => window.hairtubes!.debug.workers().reduce((n, w) => n + w.replacements, 0));
    // limits.tubeVertices (250,000 by default) would refuse this tube at once with a resource-limit error; raise it
    // so the long groom this test is about (live progress, Cancel) really runs.
    await page.evaluate(() => window.hairtubes!.setParams({ limits: { tubeVertices: 4000000, strandMemory: 1.5 } }));
    await open(MILLION);
    // Loaded (the report names one tube of 1 M faces) and grooming: a worker is inside tube 0.
    await page.waitForFunction(() => window.hairtubes!.debug.workers().some((w) => w.busyTube === 0), undefined, { timeout: 300000, polling: 50 });
    const report = await page.evaluate(() => window.hairtubes!.report);
    expect(report?.tubes.length).toBe(1);
    expect(report?.tubes[0].faces).toBe(1000 * 1000);
    const loadedAt = await now();
    // The groom runs (the field solve of a million faces takes minutes in wasm); the page keeps drawing frames.
    await page.waitForTimeout(3000);
    const label = await page.locator('.groom-progress .progress-label').innerText();
    expect(label).toMatch(/^0 \/ 1 tubes · operators \(tube 0\)$/);
    const cancelledAt = Date.now();
    await page.locator('.groom-progress .cancel-button').click();
    const s = await stats();
    const cancelMs = Date.now() - cancelledAt;
    expect(s).toBeNull(); // nothing of this mesh finished
    expect(await page.locator('.message').allInnerTexts()).toContainEqual(expect.stringContaining('Groom cancelled'));
    // The worker stuck in the tube was replaced, so the next mesh is not held back by it.
    expect(await page.evaluate(() => window.hairtubes!.debug.workers().reduce((n, w) => n + w.replacements, 0))).toBe(before + 1);
    const r = await responsiveness(t0);
    const during = await responsiveness(loadedAt);
    const next = await page.evaluate(() => window.hairtubes!.loadSample('one_lock') as Promise<Stats | null>);
    expect(next).toMatchObject({ tubes: 1, groomedTubes: 1, strands: HAIRS });
    console.log(`e2e big: 1 M-face tube: longest main-thread task ${r.longest.toFixed(0)} ms from the open (${r.longTasks} over 50 ms: ${r.top || 'none'}), `
      + `${during.longest.toFixed(0)} ms while grooming; longest gap between frames ${r.maxFrameGap.toFixed(0)} ms; Cancel answered in ${cancelMs} ms`);
  });

  it('no console errors over the whole run', () => {
    expect(consoleErrors).toEqual([]);
  });
});
