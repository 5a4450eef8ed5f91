// A one-lock groom split over workers in headless Chromium (web/core/tubeParts.ts): real Web Workers, real transfer
// lists. Chromium is told the machine has 4 cores (CDP's Emulation.setHardwareConcurrencyOverride), so the page runs
// 3 workers; the "One lock" sample at 9000 hairs is then two parts of its strands on two of them. Through a cold
// groom and style changes (strays that change length: the parts' times patches), its checksums are those of a page
// with one worker, and a real wasm abort in the first part's worker names the tube, after which the same params give
// the same hair again. Run by scripts/e2e.sh, which serves the built app and sets HAIRTUBES_E2E_URL.
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { type AppStats as Stats, appUrl, launchChromium } from './browser';

const STEPS: object[] = [
  { hairsPerTube: 9000, seed: 5 },
  { frizz: { amplitude: 0.3 }, strays: { percent: 4, length: 0.4 } },
  { clump: { count: 5, strength: 0.6 } },
  { frizz: { amplitude: 0.1 } },
];

describe('a tube split over workers in Chromium', () => {
  let browser: Browser;
  const pages: Record<number, Page> = {};
  const consoleErrors: string[] = [];

  async function open(workers: number): Promise<Page> {
    const page = await browser.newPage({ viewport: { width: 800, height: 600 } });
    page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
    page.on('pageerror', (e) => consoleErrors.push(String(e)));
    const cdp = await page.context().newCDPSession(page);
    await cdp.send('Emulation.setHardwareConcurrencyOverride', { hardwareConcurrency: workers + 1 });
    await page.goto(appUrl(), { waitUntil: 'load' });
    await page.waitForFunction(() => window.hairtubes !== undefined, undefined, { timeout: 60000 });
    await page.evaluate(() => window.hairtubes!.ready());
    await page.evaluate(() => window.hairtubes!.loadSample('one_lock'));
    return page;
  }
  const setParams = (page: Page, patch: object) => page.evaluate((p) => window.hairtubes!.setParams(p as never) as Promise<Stats | null>, patch);

  beforeAll(async () => {
    browser = await launchChromium();
    pages[1] = await open(1);
    pages[3] = await open(3);
  }, 120000);
  afterAll(async () => {
    await browser?.close();
  });

  it('its checksums are one worker\'s, step by step, with its parts on two workers', { timeout: 180000 }, async () => {
    expect(await pages[3].evaluate(() => window.hairtubes!.debug.workers().length)).toBe(3);
    for (const [k, patch] of STEPS.entries()) {
      const one = (await setParams(pages[1], patch))!;
      const three = (await setParams(pages[3], patch))!;
      expect(three.errors, `step ${k}`).toEqual([]);
      expect(three.strands, `step ${k}`).toBe(9000);
      expect(three.checksum, `step ${k}`).toBe(one.checksum);
      expect(await pages[3].evaluate(() => window.hairtubes!.debug.hair()?.checksum), `step ${k}: the hair on screen`).toBe(one.checksum);
    }
    const parts = await pages[3].evaluate(() => window.hairtubes!.debug.workers().map((w) => w.parts ?? []));
    expect(parts.flat()).toEqual([{ tube: 0, index: 0, of: 2 }, { tube: 0, index: 1, of: 2 }]);
    expect(parts[0]).toEqual([{ tube: 0, index: 0, of: 2 }]);
  });

  it('a wasm abort in a part names the tube once; the same params then give the same hair', { timeout: 180000 }, async () => {
    const page = pages[3];
    const want = (await setParams(pages[1], { seed: 6 }))!;
    await page.evaluate(() => window.hairtubes!.debug.abortOnTube(0));
    const aborted = (await setParams(page, { seed: 6 }))!;
    expect(aborted.errors).toEqual([{ tube: 0, code: 'internal', message: expect.stringMatching(/^worker crashed on tube 0: RuntimeError: Aborted\(/) }]);
    const again = (await setParams(page, { seed: 7 }))!;
    const back = (await setParams(page, { seed: 6 }))!;
    expect(again.errors).toEqual([]);
    expect(back.errors).toEqual([]);
    expect(back.checksum).toBe(want.checksum);
  });

  it('no console errors but the abort\'s own', () => {
    expect(consoleErrors.filter((e) => !/Aborted\(|worker crashed on tube 0/.test(e))).toEqual([]);
  });
});
