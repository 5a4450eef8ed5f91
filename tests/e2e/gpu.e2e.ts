// The GPU expansion (docs/method.md §12c) in headless Chromium (SwiftShader): window.hairtubes.gpuCheck() expands
// over a million points of the sample groom in a WebGL2 vertex shader, captures them with transform feedback, and
// they match the core's strands within 1e-5 of the groom's size, with clumping, frizz, strays and fracture on; a
// restyle, or new strands of the same layout, is first drawn from its descriptions (docs/method.md §12d), and
// those lines are the exact groom's.
// Run by scripts/e2e.sh, which serves the built app and sets HAIRTUBES_E2E_URL.
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { GpuCheck } from '../../web/app/shell/automation';
import { appUrl, launchChromium } from './browser';

describe('GPU strand expansion', () => {
  let browser: Browser;
  let page: Page;
  const errors: string[] = [];

  beforeAll(async () => {
    browser = await launchChromium();
    page = await browser.newPage({ viewport: { width: 800, height: 600 } });
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(appUrl());
    await page.waitForFunction(() => window.hairtubes !== undefined, null, { timeout: 60_000 });
    await page.evaluate(() => window.hairtubes?.ready());
    await page.evaluate(() => window.hairtubes?.setDisplay({ mode: 'fast', percent: 5 }));
  }, 120_000);

  afterAll(async () => {
    await browser?.close();
  });

  const check = (): Promise<GpuCheck> => page.evaluate(() => window.hairtubes!.gpuCheck());

  it('a million points with clump, frizz and strays: the shader gives the core\'s strands', async () => {
    const stats = await page.evaluate(() => window.hairtubes?.setParams({
      hairsPerTube: 600, clump: { count: 9, strength: 0.6 }, frizz: { amplitude: 0.15 }, strays: { percent: 3 },
    } as never));
    expect(stats?.strands).toBe(60 * 600);
    expect(stats?.display.path).toBe('cpu');  // the shader does not draw yet
    expect(stats?.display.transferBytes).toBeGreaterThan(0);
    const c = await check();
    console.log(`gpuCheck: ${c.points} points, max error ${c.maxError.toExponential(2)} (${(c.maxError / c.diagonal).toExponential(2)} of the diagonal), ` +
      `t ${c.maxTError.toExponential(2)}, ${c.explicitStrands} explicit strands, ${(c.descriptionBytes / 1e6).toFixed(1)} MB of descriptions ` +
      `for ${(c.strandBytes / 1e6).toFixed(1)} MB of points, expanded in ${c.ms.toFixed(0)} ms`);
    expect(c.points).toBeGreaterThanOrEqual(1_000_000);
    expect(c.strands).toBe(60 * 600);
    expect(c.maxError).toBeLessThanOrEqual(1e-5 * c.diagonal);
    expect(c.maxTError).toBeLessThanOrEqual(1e-5);
    expect(c.explicitStrands).toBe(60 * 18);  // the strays, 3 % of 600 per tube
    expect(c.descriptionBytes * 5).toBeLessThan(c.strandBytes);
  }, 240_000);

  it('fracture on: still the core\'s strands', async () => {
    await page.evaluate(() => window.hairtubes?.setParams({ fracture: { enabled: true, cells: 4 } } as never));
    const c = await check();
    console.log(`gpuCheck with fracture: ${c.points} points, max error ${c.maxError.toExponential(2)}, ${c.explicitStrands} explicit strands`);
    expect(c.points).toBeGreaterThanOrEqual(1_000_000);
    expect(c.maxError).toBeLessThanOrEqual(1e-5 * c.diagonal);
    expect(c.explicitStrands).toBe(60 * 18);  // the strays: each cell's strands are blends in its sub-tube
    expect(errors).toEqual([]);
  }, 240_000);

  it('a restyle is first drawn from its descriptions on the GPU, and those lines are the exact restyle', async () => {
    // Fracture stays on from the test before: each cell's strands are blends in its sub-tube.
    await page.evaluate(() => window.hairtubes?.debug.keepPreviews(true));
    // The shader (this software rasterizer would expand on the CPU by itself), then the CPU expansion.
    const patches = [
      { on: 'gpu', patch: { frizz: { amplitude: 0.22, frequency: 8 } } },
      { on: 'gpu', patch: { clump: { count: 14, strength: 0.8 } } },
      { on: 'gpu', patch: { strays: { percent: 2, amount: 1.4, length: -0.3 } } },  // fewer strays: old strays that changed length are plain again
      { on: 'cpu', patch: { frizz: { amplitude: 0.1, frequency: 4 }, strays: { percent: 5, amount: 1, length: 0.4 } } },
      { on: 'cpu', patch: { clump: { count: 5, strength: 0.5 }, strays: { percent: 1, amount: 1, length: 0 } } },
      // New strands of the same layout (a density drag): every shown strand's t summed again from its points.
      { on: 'gpu', patch: { density: { keys: [[0, 0.3], [0.7, 1], [1, 1]], interp: 'smooth' } } },
      { on: 'cpu', patch: { jitter: 0.2, fracture: { separation: 0.45 }, frizz: { amplitude: 0.12, frequency: 5 } } },
    ] as const;
    // The same keys' values in `params` (deep): the patch that undoes `patch`.
    const undo = (patch: object, params: Record<string, unknown>): Record<string, unknown> => Object.fromEntries(
      Object.entries(patch).map(([k, v]) => [k, v !== null && typeof v === 'object' && !Array.isArray(v) && !('keys' in v)
        ? undo(v, params[k] as Record<string, unknown>) : params[k]]));
    for (const { on, patch } of patches) {
      await page.evaluate((where) => window.hairtubes?.debug.expandOn(where), on);
      // The exact hair may come before the preview is up, and then rightly no preview shows (a CPU expansion
      // on a loaded machine lost that race to the exact hair in the CI of a clean clone): undo and try again,
      // at most twice more.
      let stats: Awaited<ReturnType<NonNullable<typeof window.hairtubes>['setParams']>> | undefined;
      for (let attempt = 0; attempt < 3; attempt++) {
        const before = await page.evaluate(() => JSON.parse(JSON.stringify(window.hairtubes!.state.params)) as Record<string, unknown>);
        stats = await page.evaluate((p) => window.hairtubes?.setParams(p as never), patch);
        if (stats?.display.preview) break;
        console.log(`no preview of ${JSON.stringify(patch)} (${on}, attempt ${attempt + 1}): the exact hair came first; again`);
        await page.evaluate((p) => window.hairtubes?.setParams(p as never), undo(patch, before));
      }
      const preview = stats?.display.preview;
      expect(stats?.display.path).toBe(on);
      expect(preview?.on).toBe(on);
      const c = await page.evaluate(() => window.hairtubes!.debug.previewCheck());
      console.log(`preview (${on}) of ${JSON.stringify(patch)}: ${preview!.points} points of ${preview!.strands} strands (${preview!.firstStrands} first) on screen ` +
        `${preview!.ms.toFixed(0)} ms after the groom started (main thread ${preview!.gpuMs.toFixed(0)} ms, ${(preview!.uploadBytes / 1e6).toFixed(1)} MB uploaded, ` +
        `${(preview!.transferBytes / 1e6).toFixed(1)} MB posted); max error ${c!.maxError.toExponential(2)} of diagonal ${c!.diagonal.toFixed(2)}, t ${c!.maxTError.toExponential(2)}`);
      expect(c!.points).toBe(preview!.points);
      expect(c!.points).toBeGreaterThan(0);
      // On this software rasterizer the CPU expansion puts a first frame's strands up first (at most
      // MAX_SEGMENTS_PER_FRAME segments), the rest between frames; the readback above is of every shown strand.
      expect(preview!.firstStrands).toBeGreaterThan(0);
      expect(preview!.firstStrands).toBeLessThanOrEqual(preview!.strands);
      if (on === 'gpu') expect(preview!.firstStrands).toBe(preview!.strands);
      expect(c!.maxError).toBeLessThanOrEqual(1e-5 * c!.diagonal);
      expect(c!.maxTError).toBeLessThanOrEqual(1e-5);
      expect(preview!.transferBytes).toBeLessThan(stats!.display.transferBytes);
    }
    // More shown strands than any software frame's budget (MAX_SEGMENTS_PER_FRAME, 200,000 segments: the 12,000 the
    // software cap shows have ~370,000): the CPU preview surely puts a first frame up first, and the rest, finished
    // for the readback, is the exact restyle too.
    await page.evaluate(() => { window.hairtubes?.setDisplay({ percent: 40 }); window.hairtubes?.debug.expandOn('cpu'); });
    let checked = false;
    for (let attempt = 0; attempt < 3 && !checked; attempt++) {
      const split = await page.evaluate((a) => window.hairtubes?.setParams({ frizz: { amplitude: a } } as never), 0.13 + 0.01 * attempt);
      const preview = split?.display.preview;
      if (!preview) continue;  // the exact hair came first (as above): again
      const c = await page.evaluate(() => window.hairtubes!.debug.previewCheck());
      console.log(`preview (cpu) of ${preview.strands} strands, ${preview.firstStrands} first: max error ${c!.maxError.toExponential(2)} of diagonal ${c!.diagonal.toFixed(2)}`);
      expect(preview.points - preview.strands).toBeGreaterThan(200_000);
      expect(preview.firstStrands).toBeGreaterThan(0);
      expect(preview.firstStrands).toBeLessThan(preview.strands);
      expect(c!.points).toBe(preview.points);
      expect(c!.maxError).toBeLessThanOrEqual(1e-5 * c!.diagonal);
      expect(c!.maxTError).toBeLessThanOrEqual(1e-5);
      checked = true;
    }
    expect(checked, 'a CPU preview of more lines than a frame draws came before its exact hair').toBe(true);
    await page.evaluate(() => window.hairtubes?.setDisplay({ percent: 5 }));
    // Not a restyle (other strands): the core's points only.
    const more = await page.evaluate(() => window.hairtubes?.setParams({ hairsPerTube: 500 }));
    expect(more?.display.path).toBe('cpu');
    expect(more?.display.preview).toBeNull();
    await page.evaluate(() => { window.hairtubes?.debug.keepPreviews(false); window.hairtubes?.debug.expandOn('auto'); });
    expect(errors).toEqual([]);
  }, 240_000);

  it('a drag of the density ramp in the panel shows previews only, and its release the exact hair', async () => {
    // The default ramp again (a test above changed it), so its root key is where the drag starts.
    await page.evaluate(() => window.hairtubes?.setParams({ hairsPerTube: 800, fracture: { enabled: false }, density: { keys: [[0, 1], [1, 1]], interp: 'linear' } } as never));
    const before = await page.evaluate(() => ({ checksum: window.hairtubes!.stats!.checksum, previews: window.hairtubes!.debug.previews().length }));
    const canvas = page.locator('.ramp-widget', { has: page.locator('.ramp-title', { hasText: /density/i }) }).first().locator('canvas.ramp-canvas');
    await canvas.scrollIntoViewIfNeeded();
    const box = (await canvas.boundingBox())!;
    // The root key of the default ramp (r = 0, density 1) sits in the canvas's top left corner, 8 px in.
    await page.mouse.move(box.x + 8, box.y + 8);
    await page.mouse.down();
    for (let k = 1; k <= 12; k++) {
      await page.mouse.move(box.x + 8, box.y + 8 + (k * box.height * 0.5) / 12);
      await page.waitForTimeout(80);
    }
    await page.waitForFunction((n) => window.hairtubes!.debug.previews().length > n, before.previews, { timeout: 30_000 });
    const during = await page.evaluate(() => ({ checksum: window.hairtubes!.stats!.checksum, previews: window.hairtubes!.debug.previews().length, density: window.hairtubes!.state.params.density }));
    await page.mouse.up();
    const stats = await page.evaluate(() => window.hairtubes!.ready());
    const hair = await page.evaluate(() => window.hairtubes!.debug.hair());
    console.log(`density drag: ${during.previews - before.previews} previews during it, no exact groom (checksum ${during.checksum}); released: ${stats!.checksum}, density ${JSON.stringify(during.density)}`);
    expect(during.previews - before.previews).toBeGreaterThanOrEqual(1);
    expect(during.checksum).toBe(before.checksum);  // only previews while the button is down
    expect(during.density.keys[0][1]).toBeLessThan(0.9);
    expect(stats!.checksum).not.toBe(before.checksum);
    expect(hair?.checksum).toBe(stats!.checksum);  // the exact hair is on screen
    expect(await page.evaluate(() => window.hairtubes!.state.params.density)).toEqual(during.density);
    expect(errors).toEqual([]);
  }, 120_000);

  it('in the shaded mode a restyle is first drawn as ribbons over the shown strands, and their points are the exact restyle\'s', async () => {
    // Fewer strands first (ribbons on this software rasterizer draw every segment of the groom each frame).
    await page.evaluate(() => window.hairtubes?.setParams({ hairsPerTube: 30, fracture: { enabled: false } } as never));
    await page.evaluate(() => { window.hairtubes?.setDisplay({ mode: 'shaded', percent: 40 }); window.hairtubes?.debug.keepPreviews(true); });
    for (const patch of [{ frizz: { amplitude: 0.18, frequency: 6 } }, { clump: { count: 11, strength: 0.7 } }, { strays: { percent: 4, amount: 1.2, length: 0.3 } },
      { density: { keys: [[0, 0.4], [0.6, 1], [1, 1]], interp: 'smooth' } }]) {
      const before = await page.evaluate(() => window.hairtubes!.debug.previews().length);
      const stats = await page.evaluate((p) => window.hairtubes?.setParams(p as never), patch);
      const preview = stats?.display.preview;
      expect(preview?.on).toBe('cpu');  // ribbons read their points as instanced attributes: expanded on the CPU
      expect(preview!.strands).toBeGreaterThan(0);
      expect(preview!.strands).toBeLessThan(stats!.strands);  // the shown 40 % only
      expect(await page.evaluate(() => window.hairtubes!.debug.previews().length)).toBe(before + 1);
      const c = await page.evaluate(() => window.hairtubes!.debug.previewCheck());
      console.log(`shaded preview of ${JSON.stringify(patch)}: ${preview!.points} points of ${preview!.strands} strands, ${preview!.ms.toFixed(0)} ms after the groom started; max error ${c!.maxError.toExponential(2)}`);
      expect(c!.points).toBe(preview!.points);
      expect(c!.maxError).toBeLessThanOrEqual(1e-5 * c!.diagonal);
      expect(c!.maxTError).toBeLessThanOrEqual(1e-5);
    }
    await page.evaluate(() => { window.hairtubes?.debug.keepPreviews(false); window.hairtubes?.setDisplay({ mode: 'fast', percent: 5 }); });
    expect(errors).toEqual([]);
  }, 240_000);

});
