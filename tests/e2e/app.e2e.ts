// The app end to end in headless Chromium (WebGL on SwiftShader), driven through window.hairtubes
// (web/app/automation.ts) and the page's own DOM: the default sample grooms at startup, a dropped OBJ grooms, the
// "hairs per tube" control regrooms, a garbage drop shows an error and keeps the previous hair, the screenshot has
// visible hair, and nothing logs a console error. The longest main-thread task is printed, not asserted.
// Run by scripts/e2e.sh, which serves the built app and sets HAIRTUBES_E2E_URL.
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import type { Browser, BrowserContext, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { type AppStats as Stats, appUrl, launchChromium } from './browser';

const root = fileURLToPath(new URL('../../', import.meta.url));
const url = appUrl();
const packageVersion: string = JSON.parse(readFileSync(join(root, 'package.json'), 'utf8')).version;

/** The OBJ to drop: a multi-tube fixture when the fixtures are built, else a generated sample. */
function dropMesh(): { name: string; bytes: Buffer; tubes: number } {
  const fixture = join(root, 'build/fixtures/many_tubes.obj');
  if (existsSync(fixture)) return { name: 'many_tubes.obj', bytes: readFileSync(fixture), tubes: 8 };
  return { name: 'mixed_faces.obj', bytes: readFileSync(join(root, 'public/samples/mixed_faces.obj')), tubes: 6 };
}

function garbage(): { name: string; bytes: Buffer } {
  const fixture = join(root, 'build/fixtures/garbage.obj');
  if (existsSync(fixture)) return { name: 'garbage.obj', bytes: readFileSync(fixture) };
  const noise = Buffer.alloc(2048);
  let x = 12345;
  for (let i = 0; i < noise.length; i++) {
    x = (x * 1103515245 + 12345) & 0x7fffffff;
    noise[i] = x & 0xff;
  }
  return { name: 'garbage.obj', bytes: Buffer.concat([Buffer.from('v 1 2\nf 1 2 x\n'), noise]) };
}

describe('hairtubes in Chromium', () => {
  let browser: Browser;
  let context: BrowserContext;
  let page: Page;
  const consoleErrors: string[] = [];
  let firstChecksum = '';
  /** ready() asked the moment window.hairtubes exists, before the default sample has groomed (or even loaded). */
  let earlyReady: Promise<Stats | null>;

  beforeAll(async () => {
    browser = await launchChromium();
    // launch() gives every run a fresh temporary profile (playwright forbids --user-data-dir there).
    context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    page = await context.newPage();
    page.on('console', (msg) => {
      if (msg.type() === 'error') consoleErrors.push(`console: ${msg.text()}`);
    });
    page.on('pageerror', (error) => consoleErrors.push(`pageerror: ${error.message}`));
    // Long tasks on the main thread, from the very first script on.
    await page.addInitScript(() => {
      const w = window as unknown as { __longtasks: number[] };
      w.__longtasks = [];
      try {
        new PerformanceObserver((list) => {
          for (const entry of list.getEntries()) w.__longtasks.push(entry.duration, entry.startTime);
        }).observe({ type: 'longtask', buffered: true });
      } catch {
        /* longtask unsupported: the report says so */
      }
    });
    await page.goto(url, { waitUntil: 'load' });
    await page.waitForFunction(() => window.hairtubes !== undefined, undefined, { timeout: 60000, polling: 10 });
    earlyReady = page.evaluate(() => window.hairtubes!.ready() as Promise<Stats | null>);
  });

  afterAll(async () => {
    await browser?.close();
  });

  const stats = () => page.evaluate(() => window.hairtubes!.ready() as Promise<Stats | null>);

  it('(a) opens with the sample groom and grooms it', { timeout: 170000 }, async () => {
    // ready() asked at once waits for the first groom and resolves with its stats.
    const early = await earlyReady;
    expect(early).not.toBeNull();
    const s = await stats();
    expect(s).not.toBeNull();
    expect(early!.checksum).toBe(s!.checksum);
    expect(s!.tubes).toBeGreaterThanOrEqual(40);
    expect(s!.strands).toBeGreaterThan(0);
    expect(s!.groomedTubes).toBeGreaterThan(0);
    expect(s!.checksum).toMatch(/^fnv1a32:[0-9a-f]{8}$/);
    // The app's version is package.json's, like the core's and the CLI's.
    expect(await page.evaluate(() => window.hairtubes!.version)).toBe(`hairtubes ${packageVersion}`);
    const version = await page.evaluate(() => `${window.hairtubes!.version} at ${(performance.now() / 1000).toFixed(1)} s`);
    console.log(`e2e: ${version}; sample groom: ${s!.tubes} tubes, ${s!.strands} strands, ${s!.points} points in ${Math.round(s!.ms.wall ?? 0)} ms`);
  });

  it('(b) grooms an OBJ dropped on the document', async () => {
    const mesh = dropMesh();
    const before = await stats();
    await page.evaluate(
      ({ name, base64 }) => {
        const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
        const data = new DataTransfer();
        data.items.add(new File([bytes], name, { type: 'model/obj' }));
        for (const type of ['dragenter', 'dragover', 'drop']) {
          document.dispatchEvent(new DragEvent(type, { dataTransfer: data, bubbles: true, cancelable: true }));
        }
      },
      { name: mesh.name, base64: mesh.bytes.toString('base64') },
    );
    await page.waitForFunction((previous) => {
      const s = window.hairtubes!.stats;
      return s !== null && s.checksum !== previous;
    }, before?.checksum, { timeout: 60000 });
    const s = (await stats())!;
    expect(s.tubes).toBe(mesh.tubes);
    expect(s.groomedTubes).toBe(mesh.tubes);
    expect(s.strands).toBeGreaterThan(0);
    expect(s.errors).toEqual([]);
    firstChecksum = s.checksum;
  });

  it('(c) the "hairs per tube" control regrooms', async () => {
    const before = (await stats())!;
    const current = await page.evaluate(() => window.hairtubes!.state.params.hairsPerTube);
    const next = current === 123 ? 124 : 123;
    const row = page.locator('.lil-controller', { has: page.locator('.lil-name', { hasText: /^hairs per tube$/ }) });
    let viaGui = false;
    if ((await row.count()) === 1) {
      // The folder may be closed: open every ancestor folder, then type into the number field like a user.
      await page.evaluate(() => {
        for (const name of document.querySelectorAll('.lil-name')) {
          if (name.textContent !== 'hairs per tube') continue;
          for (let n: Element | null = name; n; n = n.parentElement) {
            if (n.classList.contains('lil-gui') && n.classList.contains('lil-closed')) {
              (n.querySelector(':scope > .lil-title') as HTMLElement | null)?.click();
            }
          }
        }
      });
      const input = row.locator('input').first();
      await input.fill(String(next));
      await input.press('Enter');
      await input.blur();
      viaGui = true;
    } else {
      await page.evaluate((n) => window.hairtubes!.setParams({ hairsPerTube: n }), next);
    }
    await page.waitForFunction((previous) => window.hairtubes!.stats?.checksum !== previous, before.checksum, { timeout: 60000 });
    const s = (await stats())!;
    console.log(`e2e: hairs per tube ${current} -> ${next} via ${viaGui ? 'the GUI control' : 'window.hairtubes.setParams'}: ${before.strands} -> ${s.strands} strands`);
    expect(await page.evaluate(() => window.hairtubes!.state.params.hairsPerTube)).toBe(next);
    expect(s.strands).not.toBe(before.strands);
    expect(s.strands).toBe(next * s.groomedTubes);
    firstChecksum = s.checksum;
  });

  it('(d) a garbage drop shows an error and keeps the previous hair', async () => {
    const bad = garbage();
    const errorsBefore = await page.locator('.message-error').count();
    await page.evaluate(
      ({ name, base64 }) => {
        const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
        const data = new DataTransfer();
        data.items.add(new File([bytes], name));
        document.dispatchEvent(new DragEvent('drop', { dataTransfer: data, bubbles: true, cancelable: true }));
      },
      { name: bad.name, base64: bad.bytes.toString('base64') },
    );
    await page.waitForFunction((n) => document.querySelectorAll('.message-error, [role="alert"]').length > n, errorsBefore, { timeout: 30000 });
    const text = await page.locator('.message-error, [role="alert"]').last().innerText();
    console.log(`e2e: garbage drop -> "${text.replace(/\s+/g, ' ').slice(0, 160)}"`);
    expect(text.length).toBeGreaterThan(0);
    const s = (await stats())!;
    expect(s.checksum).toBe(firstChecksum);
    expect(s.strands).toBeGreaterThan(0);
  });

  it('(d2) hairs per tube beyond the strand memory limit is refused before it regrooms; the hair stays', async () => {
    const before = (await stats())!;
    const hairs = await page.evaluate(() => window.hairtubes!.state.params.hairsPerTube);
    const refusal = await page.evaluate(() => window.hairtubes!.setParams({ hairsPerTube: 200000 }).then(() => 'applied', (e: Error) => e.message));
    console.log(`e2e: hairs per tube 200000 -> "${refusal}"`);
    expect(refusal).toMatch(/^groom needs [\d.]+ GB of strand buffers \(\d+ tubes × 200,000 hairs × .* points\); the limit is 1\.5 GB \(limits\.strandMemory\)/);
    expect(await page.evaluate(() => window.hairtubes!.state.params.hairsPerTube)).toBe(hairs);
    const after = (await stats())!;
    expect(after.checksum).toBe(before.checksum);
    expect(after.strands).toBe(before.strands);
    await expect.poll(() => page.locator('.message-warning, [role="status"]').allInnerTexts().then((t) => t.join(' ')))
      .toContain('Not applied: groom needs');
  });

  it('(f) the screenshot shows hair', async () => {
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const canvas = page.locator('canvas').first();
    const png = await canvas.screenshot();
    mkdirSync(join(root, 'build/e2e'), { recursive: true });
    writeFileSync(join(root, 'build/e2e/screenshot.png'), png);
    await page.screenshot({ path: join(root, 'build/e2e/page.png') });
    // Decode in the page (no PNG library needed) and compare with the background, the most common colour.
    const { fraction, background } = await page.evaluate(async (base64) => {
      const blob = await (await fetch(`data:image/png;base64,${base64}`)).blob();
      const image = await createImageBitmap(blob);
      const c = new OffscreenCanvas(image.width, image.height);
      const g = c.getContext('2d')!;
      g.drawImage(image, 0, 0);
      const px = g.getImageData(0, 0, image.width, image.height).data;
      const counts = new Map<number, number>();
      for (let i = 0; i < px.length; i += 4 * 7) {
        const key = (px[i] << 16) | (px[i + 1] << 8) | px[i + 2];
        counts.set(key, (counts.get(key) ?? 0) + 1);
      }
      const bg = [...counts.entries()].sort((a, b) => b[1] - a[1])[0][0];
      const [br, bgc, bb] = [(bg >> 16) & 255, (bg >> 8) & 255, bg & 255];
      let differ = 0;
      for (let i = 0; i < px.length; i += 4) {
        if (Math.abs(px[i] - br) + Math.abs(px[i + 1] - bgc) + Math.abs(px[i + 2] - bb) > 24) differ++;
      }
      return { fraction: differ / (px.length / 4), background: `#${bg.toString(16).padStart(6, '0')}` };
    }, png.toString('base64'));
    console.log(`e2e: screenshot build/e2e/screenshot.png: ${(fraction * 100).toFixed(1)}% of pixels differ from the background ${background}`);
    expect(fraction).toBeGreaterThan(0.03);
  });

  it('(g) reports the longest main-thread task', async () => {
    const flat = await page.evaluate(() => (window as unknown as { __longtasks?: number[] }).__longtasks ?? []);
    const tasks: Array<{ duration: number; start: number }> = [];
    for (let i = 0; i + 1 < flat.length; i += 2) tasks.push({ duration: flat[i], start: flat[i + 1] });
    const longest = tasks.reduce((m, t) => Math.max(m, t.duration), 0);
    const top = [...tasks].sort((x, y) => y.duration - x.duration).slice(0, 5)
      .map((t) => `${t.duration.toFixed(0)} ms at ${(t.start / 1000).toFixed(1)} s`).join(', ');
    console.log(`e2e: longest main-thread task during load + groom + slider: ${longest.toFixed(0)} ms (${tasks.length} long tasks > 50 ms; longest: ${top})`);
    expect(Array.isArray(flat)).toBe(true);
  });

  it('(h) one software-rendering cap banner at a time: a new share replaces the last, none when under the cap', { timeout: 120000 }, async () => {
    const capBanners = () => page.evaluate(() => [...document.querySelectorAll('.message')]
      .map((m) => m.textContent ?? '').filter((t) => t.startsWith('Software rendering: drawing')));
    const before = await page.evaluate(() => ({ hairs: window.hairtubes!.state.params.hairsPerTube, percent: window.hairtubes!.state.display.percent }));
    // 40,000 strands whatever the groom on screen: 40 % and more of them are over the 12,000-strand cap.
    const tubes = (await stats())!.groomedTubes;
    await page.evaluate((h) => window.hairtubes!.setParams({ hairsPerTube: h }), Math.ceil(40000 / tubes));
    for (const percent of [40, 60, 80]) {
      await page.evaluate((p) => window.hairtubes!.setDisplay({ percent: p }), percent);
      // As soon as this share's banner is up (each lasts 10 s: waiting longer would let a stale one fade).
      await expect.poll(() => capBanners().then((b) => b.some((t) => t.includes(`instead of ${percent} %`))), { timeout: 8000 }).toBe(true);
      expect(await capBanners()).toEqual([expect.stringContaining(`instead of ${percent} %`)]);
    }
    await page.evaluate(() => window.hairtubes!.setDisplay({ percent: 5 }));
    await expect.poll(capBanners, { timeout: 8000 }).toEqual([]);
    await page.evaluate((b) => window.hairtubes!.setDisplay({ percent: b.percent }), before);
    await page.evaluate((b) => window.hairtubes!.setParams({ hairsPerTube: b.hairs }), before);
  });

  it('(e) no console errors over the whole run', () => {
    expect(consoleErrors).toEqual([]);
  });
});
