// Worker faults in the page (issue 12, item 6), each on the default sample groom in headless Chromium:
//   (b) the core aborts for real on a named tube (window.hairtubes.debug.abortOnTube, a test facility);
//   (a) the worker's thread ends mid-groom without a word (the worker closes itself, as a browser kill looks);
//   (c) the worker hangs mid-groom and never answers (the pool's watchdog).
// In each case: the worker is replaced, the error names the tube, the user's params, link and controls stay, the
// failed tube keeps its previous hair on screen, and the next groom with the same params gives the checksum a
// clean groom gave. The faults are caused from outside the app where the platform allows it: (a) and (c) run code
// inside the worker through the DevTools protocol (playwright's Worker.evaluate), not through an app hook.
// Run by scripts/e2e.sh, which serves the built app and sets HAIRTUBES_E2E_URL.
import type { Browser, Page, Worker } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { type AppStats as Stats, appUrl, launchChromium } from './browser';

const url = appUrl();
// Two hair counts: grooms take about a second (so a fault lands mid-groom) and differ (so the hair changes).
const A = 600;
const B = 700;

describe('worker faults in Chromium', () => {
  let browser: Browser;
  let page: Page;
  const consoleErrors: string[] = [];
  /** Tubes the sample cannot groom anyway (none expected), so a fault's error is told apart. */
  let baseErrors: number[] = [];
  let tubes = 0;
  const clean: Record<number, string> = {};

  const stats = () => page.evaluate(() => window.hairtubes!.ready() as Promise<Stats | null>);
  const setHairs = (n: number) => page.evaluate((h) => window.hairtubes!.setParams({ hairsPerTube: h }) as Promise<Stats | null>, n);
  /** Start a groom with `n` hairs and return once a worker is inside a tube of it. */
  const startGroom = async (n: number) => {
    await page.evaluate((h) => { void window.hairtubes!.setParams({ hairsPerTube: h }); }, n);
    await page.waitForFunction(() => window.hairtubes!.debug.workers().some((w) => w.busyTube >= 0), undefined, { timeout: 30000, polling: 5 });
  };
  const replacements = () => page.evaluate(() => window.hairtubes!.debug.workers().reduce((n, w) => n + w.replacements, 0));
  const hair = () => page.evaluate(() => window.hairtubes!.debug.hair());
  const link = () => page.evaluate(() => window.hairtubes!.link());
  /** The pool's live worker (the pool has one per spare core; this machine has two cores, so one). */
  const poolWorkers = (): Worker[] => page.workers().filter((w) => /worker/i.test(w.url()));
  const newErrors = (s: Stats) => s.errors.filter((e) => !baseErrors.includes(e.tube));
  const alerts = () => page.locator('.message-error').allInnerTexts();

  const hash = () => page.evaluate(() => location.hash);
  const hairsInput = () => page.evaluate(() => {
    for (const name of document.querySelectorAll('.lil-name')) {
      if (name.textContent !== 'hairs per tube') continue;
      return (name.parentElement?.querySelector('input') as HTMLInputElement | null)?.value ?? null;
    }
    return null;
  });

  /**
   * What every fault must leave: the params, control and link as the user set them (the link and URL equal those
   * of the clean regroom that follows), and the previous hair for the failed tube. Returns the regroom's stats.
   */
  async function expectStateKept(s: Stats, hairs: number, previousHairs: number): Promise<Stats> {
    expect(await page.evaluate(() => window.hairtubes!.state.params.hairsPerTube)).toBe(hairs);
    expect(await hairsInput()).toBe(String(hairs));
    const linkAfter = await link();
    const hashAfter = await hash();
    const shown = (await hair())!;
    // The groomed tubes' new hair, plus the failed tube's previous hair (hairs per tube each).
    expect(shown.strands).toBe(s.strands + previousHairs);
    expect(s.strands).toBe(hairs * (tubes - baseErrors.length - 1));
    // The next groom of the same params is whole, and is the clean groom's; the link and URL were already its.
    const again = (await setHairs(hairs))!;
    expect(newErrors(again)).toEqual([]);
    expect(again.checksum).toBe(clean[hairs]);
    expect((await hair())!.checksum).toBe(clean[hairs]);
    expect(await link()).toBe(linkAfter);
    expect(await hash()).toBe(hashAfter);
    return again;
  }

  beforeAll(async () => {
    browser = await launchChromium();
    const context = await browser.newContext({ viewport: { width: 1000, height: 700 } });
    page = await context.newPage();
    page.on('console', (msg) => {
      if (msg.type() === 'error') consoleErrors.push(`console: ${msg.text()}`);
    });
    page.on('pageerror', (error) => consoleErrors.push(`pageerror: ${error.message}`));
    await page.goto(url, { waitUntil: 'load' });
    await page.waitForFunction(() => window.hairtubes !== undefined, undefined, { timeout: 60000, polling: 10 });
    await stats();
    // Small displays keep SwiftShader's frames short; the groom is what is under test.
    await page.evaluate(() => window.hairtubes!.setDisplay({ mode: 'fast', percent: 10 }));
    const b = (await setHairs(B))!;
    clean[B] = b.checksum;
    const a = (await setHairs(A))!;
    clean[A] = a.checksum;
    tubes = a.tubes;
    baseErrors = a.errors.map((e) => e.tube);
    console.log(`e2e faults: sample groom ${tubes} tubes (${baseErrors.length} not groomable); ${A} hairs ${a.checksum} in ${Math.round(a.ms.wall)} ms, ${B} hairs ${b.checksum} in ${Math.round(b.ms.wall)} ms; ${poolWorkers().length} pool worker(s)`);
    expect(a.strands).toBe(A * a.groomedTubes);
  }, 240000);

  afterAll(async () => {
    await browser?.close();
  });

  it('(b) a wasm abort on a named tube: replaced, tube named, state and last good hair kept', { timeout: 120000 }, async () => {
    // The debug hook checks its argument.
    await expect(page.evaluate(() => window.hairtubes!.debug.abortOnTube(1e9))).rejects.toThrow(`debug.abortOnTube: tube must be an integer in [0, ${tubes})`);
    await expect(page.evaluate(() => window.hairtubes!.debug.abortOnTube(2.5))).rejects.toThrow('debug.abortOnTube');
    const before = await replacements();
    const workersBefore = poolWorkers().length;
    const target = [...Array(tubes).keys()].find((t) => t >= 7 && !baseErrors.includes(t))!;
    await page.evaluate((t) => window.hairtubes!.debug.abortOnTube(t), target);
    const s = (await setHairs(B))!;
    expect(newErrors(s)).toEqual([{ tube: target, code: 'internal', message: expect.stringMatching(new RegExp(`^worker crashed on tube ${target}: RuntimeError: Aborted\\(`)) }]);
    expect(await replacements()).toBe(before + 1);
    expect((await alerts()).some((text) => text.includes(`tube ${target}: RuntimeError: Aborted(`) && text.includes('previous hair'))).toBe(true);
    expect(poolWorkers().length).toBe(workersBefore);
    await expectStateKept(s, B, A);
  });

  it('(a) a worker whose thread ends mid-groom: replaced at once, tube named, state and last good hair kept', { timeout: 150000 }, async () => {
    // On a loaded machine the close can land after the groom ended, or on the worker (b) replaced while the
    // browser still lists it: then nothing failed, and the fault is tried again the other way (at most 3 times).
    let [hairs, previous] = [A, B];
    for (let attempt = 1; ; attempt++) {
      const before = await replacements();
      await startGroom(hairs);
      const started = Date.now();
      // close() ends the worker's thread: no error event, no reply; only its life lock goes. The newest listed
      // worker is the live one.
      await poolWorkers().at(-1)!.evaluate(() => (self as unknown as { close(): void }).close()).catch(() => {});
      const s = (await stats())!;
      const detectedMs = Date.now() - started;
      const errors = newErrors(s);
      if (errors.length === 0 && attempt < 3) {
        console.log(`e2e faults: (a) attempt ${attempt}: the groom ended before the close landed; again`);
        await page.waitForTimeout(2000);  // a late close's replacement is counted before the next attempt
        [hairs, previous] = [previous, hairs];
        continue;
      }
      expect(errors).toHaveLength(1);
      expect(errors[0].message).toBe(`worker crashed on tube ${errors[0].tube}: the worker stopped without a word (its thread ended)`);
      expect(await replacements()).toBe(before + 1);
      expect((await alerts()).some((text) => text.includes(`tube ${errors[0].tube}: the worker stopped without a word`))).toBe(true);
      console.log(`e2e faults: (a) thread ended on tube ${errors[0].tube}; groom finished ${detectedMs} ms later (the watchdog would have needed ≥ 10 s)`);
      await expectStateKept(s, hairs, previous);
      break;
    }
    if (hairs !== A) await setHairs(A);  // (c) starts from A's hair, as without a retry
  });

  it('(c) a worker that never answers: the watchdog replaces it, tube named, state and last good hair kept', { timeout: 150000 }, async () => {
    const before = await replacements();
    // An endless loop inside the live worker (the newest listed), then the groom: the worker answers nothing, not
    // even a cancel, and its thread (and lock) live on. Hung mid-groom instead, by polling for a busy worker first,
    // this raced the groom: a fast groom's messages can reach the page in one burst, and after (a)'s retry the
    // poll never once saw the worker busy (the CI of a clean clone, 2026-12-18).
    void poolWorkers().at(-1)!.evaluate(() => { for (;;) { /* hang */ } }).catch(() => {});
    await page.waitForTimeout(300);  // the loop has started: the groom's request will wait behind it
    const started = Date.now();
    await page.evaluate((h) => { void window.hairtubes!.setParams({ hairsPerTube: h }); }, B);
    const s = (await stats())!;
    const detectedMs = Date.now() - started;
    const errors = newErrors(s);
    expect(errors).toHaveLength(1);
    expect(errors[0].message).toMatch(new RegExp(`^worker crashed on tube ${errors[0].tube}: no answer for \\d+\\.\\d s on tube ${errors[0].tube} \\(watchdog\\); the worker was replaced$`));
    expect(await replacements()).toBe(before + 1);
    expect((await alerts()).some((text) => text.includes(`tube ${errors[0].tube}: no answer for`))).toBe(true);
    console.log(`e2e faults: (c) hang on tube ${errors[0].tube}: "${errors[0].message}", groom finished ${detectedMs} ms after the hang began`);
    await expectStateKept(s, B, A);
  });

  it('no console errors over the whole run', () => {
    expect(consoleErrors).toEqual([]);
  });
});
