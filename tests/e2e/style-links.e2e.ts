// Styling, fracture, style links, exports and the education mode end to end in headless Chromium, against the
// built app (scripts/e2e.sh sets HAIRTUBES_E2E_URL): strays and fracture change the hair without errors; a copied
// link opened in a fresh page gives the same strand checksum, and so does the CLI with the exported style; every
// export downloads and parses (USD with its own reader, .hair with an independent reader); each education step
// renders with its caption; a damaged link gives a message and the default groom.
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import type { Browser, BrowserContext, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { readHair } from '../unit/support/hairReader';
import { type AppStats as Stats, appUrl, launchChromium } from './browser';
import { allPrims, parseUsda } from '../unit/support/usdaReader';

const root = fileURLToPath(new URL('../../', import.meta.url));
const url = appUrl();
const out = join(root, 'build/e2e');

describe('style, fracture, links, exports and education in Chromium', () => {
  let browser: Browser;
  let context: BrowserContext;
  let page: Page;
  const pageErrors: string[] = [];

  async function openPage(ctx: BrowserContext, address: string): Promise<Page> {
    const p = await ctx.newPage();
    p.on('console', (msg) => { if (msg.type() === 'error') pageErrors.push(`console: ${msg.text()}`); });
    p.on('pageerror', (error) => pageErrors.push(`pageerror: ${error.message}`));
    await p.goto(address, { waitUntil: 'load' });
    await p.waitForFunction(() => window.hairtubes !== undefined && window.hairtubes.stats !== null, undefined, { timeout: 150000, polling: 200 });
    return p;
  }
  const ready = (p: Page) => p.evaluate(() => window.hairtubes!.ready() as Promise<Stats | null>);

  beforeAll(async () => {
    mkdirSync(out, { recursive: true });
    browser = await launchChromium();
    context = await browser.newContext({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
    page = await openPage(context, url);
  }, 170000);

  afterAll(async () => {
    await browser?.close();
  });

  it('strays change the hair and keep the strand count', { timeout: 120000 }, async () => {
    const before = (await ready(page))!;
    const percent = await page.evaluate(() => window.hairtubes!.state.params.strays.percent);
    const next = percent === 5 ? 6 : 5;
    const s = (await page.evaluate((p) => {
      const strays = { ...window.hairtubes!.state.params.strays, percent: p };
      return window.hairtubes!.setParams({ strays }) as Promise<Stats | null>;
    }, next))!;
    expect(s.checksum).not.toBe(before.checksum);
    expect(s.strands).toBe(before.strands);  // style never changes the count
    expect(s.errors).toEqual([]);
  });

  it('the Fracture "enabled" control splits tubes into sub-tubes', { timeout: 120000 }, async () => {
    const before = (await ready(page))!;
    // Through the GUI like a user: the Fracture folder's "enabled" checkbox.
    await page.evaluate(() => {
      for (const title of document.querySelectorAll('.lil-title')) {
        if (title.textContent?.trim() !== 'Fracture') continue;
        const folder = title.parentElement!;
        if (folder.classList.contains('lil-closed')) (title as HTMLElement).click();
      }
    });
    const fractureFolder = page.locator('.lil-gui', { has: page.locator(':scope > .lil-title', { hasText: /^Fracture$/ }) });
    const enabled = fractureFolder.locator('.lil-controller', { has: page.locator('.lil-name', { hasText: /^enabled$/ }) }).locator('input[type=checkbox]').first();
    await enabled.check();
    await page.waitForFunction((previous) => window.hairtubes!.stats?.checksum !== previous, before.checksum, { timeout: 60000 });
    const s = (await ready(page))!;
    expect(await page.evaluate(() => window.hairtubes!.state.params.fracture.enabled)).toBe(true);
    expect(s.checksum).not.toBe(before.checksum);
    expect(s.strands).toBe(before.strands);
    expect(s.errors).toEqual([]);
    // A few more cells, through setParams, regroom too.
    const more = (await page.evaluate(() => {
      const fracture = { ...window.hairtubes!.state.params.fracture, cells: 7, separation: 0.4 };
      return window.hairtubes!.setParams({ fracture }) as Promise<Stats | null>;
    }))!;
    expect(more.checksum).not.toBe(s.checksum);
    expect(more.errors).toEqual([]);
  });

  it('setParams merges a nested partial patch; a refused one leaves the state as it was and says why', { timeout: 180000 }, async () => {
    await ready(page);
    // Was: TypeError in the tubeCells getter, and every later mesh open threw until a reload.
    const merged = await page.evaluate(async () => {
      const stats = await window.hairtubes!.setParams({ fracture: { enabled: true, cells: 4 } });
      const f = window.hairtubes!.state.params.fracture;
      return { cells: f.cells, enabled: f.enabled, tubeCells: f.tubeCells, errors: (stats as Stats | null)?.errors ?? null };
    });
    expect(merged).toEqual({ cells: 4, enabled: true, tubeCells: [], errors: [] });
    const refused = await page.evaluate(async () => {
      const before = JSON.stringify(window.hairtubes!.state.params);
      try {
        await window.hairtubes!.setParams({ hairsPerTube: 50, fracture: { cells: 999 } });
        return { message: null, unchanged: true };
      } catch (error) {
        return { message: (error as Error).message, unchanged: JSON.stringify(window.hairtubes!.state.params) === before };
      }
    });
    expect(refused.message).toContain('parameter "fracture.cells": must be an integer from 1 to 256');
    expect(refused.unchanged).toBe(true);
    // And the app still opens meshes.
    const reopened = (await page.evaluate(() => window.hairtubes!.loadSample('sample_groom') as Promise<Stats | null>))!;
    expect(reopened.errors).toEqual([]);
    expect(reopened.strands).toBeGreaterThan(0);
  });

  it('a copied link opens in a fresh page with the same strands, and the CLI agrees', { timeout: 240000 }, async () => {
    const s = (await ready(page))!;
    await page.evaluate(() => window.hairtubes!.setCamera({ position: [0.5, 1.5, 3.5], target: [0, 1, 0], fov: 35 }));
    const link = await page.evaluate(() => window.hairtubes!.link());
    expect(link).toMatch(/#s=2\.[jz]\./);
    const fresh = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    try {
      const other = await openPage(fresh, link);
      const t = (await ready(other))!;
      expect(t.checksum).toBe(s.checksum);
      expect(t.strands).toBe(s.strands);
      const params = await other.evaluate(() => JSON.stringify(window.hairtubes!.state.params));
      expect(JSON.parse(params)).toEqual(JSON.parse(await page.evaluate(() => JSON.stringify(window.hairtubes!.state.params))));
      await other.close();
    } finally {
      await fresh.close();
    }
    // The style export, fed to the CLI on the same sample file, gives the same checksum.
    const style = await download(page, 'style');
    writeFileSync(join(out, 'style.json'), style);
    const cli = execFileSync(process.execPath, [join(root, 'cli/bin.mjs'), 'groom', join(root, 'public/samples/sample_groom.obj'), '--style', join(out, 'style.json'), '--stats'], { cwd: root, maxBuffer: 256 * 1024 * 1024 }).toString();
    expect(JSON.parse(cli).checksum).toBe(s.checksum);
    console.log(`e2e: link of ${link.length} characters reopened with ${s.checksum}; the CLI with the exported style agrees`);
  });

  it('exports download and parse: USD, .hair, OBJ, guides, sub-tubes', { timeout: 240000 }, async () => {
    // 50 hairs per tube: every file is still checked against the groom's counts; parsing the USD text took 6.5 s
    // at 200 (26 MB) and most of a minute at the default 1000 (1.9 M points).
    const s = (await page.evaluate(() => window.hairtubes!.setParams({ hairsPerTube: 50 })))!;
    expect(s.strands).toBe(50 * s.groomedTubes);
    const usda = (await download(page, 'usda')).toString('utf8');
    const layer = parseUsda(usda);
    expect(layer.metadata.upAxis?.value).toBe('Y');
    const curves = allPrims(layer).filter((p) => p.typeName === 'BasisCurves' && p.name.startsWith('tube_'));
    expect(curves.length).toBe(s.groomedTubes);
    let strands = 0, points = 0;
    for (const prim of curves) {
      const counts = prim.attributes.get('curveVertexCounts')!.value as number[];
      const pts = prim.attributes.get('points')!.value as unknown[];
      strands += counts.length;
      points += pts.length;
      expect(counts.reduce((a, b) => a + b, 0)).toBe(pts.length);
      expect((prim.attributes.get('widths')!.value as unknown[]).length).toBe(pts.length);
    }
    expect(strands).toBe(s.strands);
    expect(points).toBe(s.points);

    const hair = readHair(new Uint8Array(await download(page, 'hair')));
    expect(hair.hairCount).toBe(s.strands);
    expect(hair.pointCount).toBe(s.points);
    expect(hair.points.length).toBe(3 * s.points);

    const obj = (await download(page, 'obj')).toString('utf8');
    expect((obj.match(/^l /gm) ?? []).length).toBe(s.strands);
    expect((obj.match(/^v /gm) ?? []).length).toBe(s.points);

    const guides = (await download(page, 'guides')).toString('utf8');
    expect((guides.match(/^l /gm) ?? []).length).toBe(s.groomedTubes);

    const sub = (await download(page, 'subtubes')).toString('utf8');
    const objects = (sub.match(/^o tube_\d+_cell_\d+$/gm) ?? []).length;
    expect(objects).toBeGreaterThanOrEqual(s.groomedTubes * 2);  // fracture is on from the test above
    const vertices = (sub.match(/^v /gm) ?? []).length;
    const indices = (sub.match(/^f .*$/gm) ?? []).flatMap((face) => face.slice(2).split(' ').map(Number));
    expect(indices.length).toBeGreaterThan(0);
    expect(indices.every((i) => Number.isInteger(i) && i >= 1 && i <= vertices)).toBe(true);
    console.log(`e2e: exports parsed: USD ${curves.length} prims, .hair ${hair.hairCount} strands, OBJ, guides, ${objects} sub-tubes`);
  });

  it('every education step renders with its caption', { timeout: 240000 }, async () => {
    const steps = await page.evaluate(() => window.hairtubes!.education.steps as readonly string[]);
    expect(steps).toEqual(expect.arrayContaining(['a', 'b', 'c', 'd', 'e', 'f', 'fig3', 'fig5']));
    for (const step of steps.filter((s) => s !== 'off')) {
      await page.evaluate((s) => window.hairtubes!.education.setStep(s as never), step);
      const panel = page.locator(`.edu-panel[data-step="${step}"]`);
      await panel.waitFor({ state: 'visible', timeout: 60000 });
      const caption = (await panel.locator('.edu-caption').innerText()).trim();
      expect(caption.split(/(?<=[.!?])\s+/).length).toBeGreaterThanOrEqual(2);
      await page.screenshot({ path: join(out, `education-${step}.png`) });
    }
    // The step is part of the link.
    expect(await page.evaluate(() => window.hairtubes!.link())).toMatch(/#s=2\./);
    await page.evaluate(() => window.hairtubes!.education.setStep('off'));
    expect(await page.evaluate(() => window.hairtubes!.state.params.field)).toBe('auto');
    expect(await page.evaluate(() => window.hairtubes!.state.params.geodesic)).toBe(false);
  });

  it('a damaged link gives a message and the default groom', { timeout: 200000 }, async () => {
    const fresh = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    try {
      const base = url.replace(/#.*$/, '');
      const other = await openPage(fresh, `${base}#s=2.z.AAAA%3Cimg%20src%3Dx%20onerror%3Dalert(1)%3E`);
      const s = (await ready(other))!;
      expect(s.strands).toBeGreaterThan(0);
      const messages = await other.locator('.message').allInnerTexts();
      expect(messages.join(' ')).toMatch(/link/i);
      expect(await other.locator('img[src="x"]').count()).toBe(0);
      await other.close();
    } finally {
      await fresh.close();
    }
  });

  it('a dropped file travels in the link by name and hash: reopens from IndexedDB, elsewhere asks for the file', { timeout: 240000 }, async () => {
    const mesh = readFileSync(join(root, 'build/fixtures/many_tubes.obj'));
    const before = (await ready(page))!;
    await dropFile(page, 'many_tubes.obj', mesh);
    await page.waitForFunction((previous) => window.hairtubes!.stats?.checksum !== previous, before.checksum, { timeout: 60000 });
    const s = (await ready(page))!;
    expect(s.tubes).toBe(8);
    const link = await page.evaluate(() => window.hairtubes!.link());
    // Same browser profile: the file is in IndexedDB, the link opens it by its hash.
    const same = await openPage(context, link);
    await same.waitForFunction(() => window.hairtubes!.stats?.tubes === 8, undefined, { timeout: 60000 });
    expect((await ready(same))!.checksum).toBe(s.checksum);
    await same.close();
    // Another profile: the sample meanwhile, a message naming the file; a different file dropped is flagged.
    const fresh = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    try {
      const other = await openPage(fresh, link);
      await other.waitForFunction(() => document.querySelector('.messages')?.textContent?.includes('many_tubes.obj') ?? false, undefined, { timeout: 60000 });
      const sample = (await ready(other))!;
      await dropFile(other, 'other.obj', readFileSync(join(root, 'build/fixtures/tube_quads.obj')));
      await other.waitForFunction((previous) => window.hairtubes!.stats?.checksum !== previous, sample.checksum, { timeout: 60000 });
      expect((await other.locator('.message-warning').allInnerTexts()).join(' ')).toMatch(/not the mesh the link was made with/);
      // The right file dropped: the link's groom, byte for byte.
      await dropFile(other, 'many_tubes.obj', mesh);
      await other.waitForFunction(() => window.hairtubes!.stats?.tubes === 8, undefined, { timeout: 60000 });
      expect((await ready(other))!.checksum).toBe(s.checksum);
      await other.close();
    } finally {
      await fresh.close();
    }
  });

  it('a branching sample grooms as one lock per spike; the segments step shows it; the CLI agrees', { timeout: 240000 }, async () => {
    // On a groom with no branching tube the step says so.
    await page.evaluate(() => window.hairtubes!.education.setStep('seg'));
    await page.locator('.edu-panel[data-step="seg"]').waitFor({ state: 'visible', timeout: 60000 });
    expect(await page.locator('.edu-panel .edu-note').innerText()).toMatch(/^No tube of this groom branches/);
    await page.evaluate(() => window.hairtubes!.education.setStep('off'));
    const s = (await page.evaluate(() => window.hairtubes!.loadSample('spiky_hairdo')))!;
    expect(s.errors).toEqual([]);
    expect(s.tubes).toBe(1);
    const hairs = await page.evaluate(() => window.hairtubes!.state.params.hairsPerTube);
    expect(s.strands).toBe(11 * hairs);  // docs/method.md §3b: the hub is the root, each spike a lock
    await page.evaluate(() => window.hairtubes!.education.setStep('seg'));
    const panel = page.locator('.edu-panel[data-step="seg"]');
    await panel.waitFor({ state: 'visible', timeout: 60000 });
    expect(await panel.locator('.edu-readout').innerText()).toMatch(/segments\s*11/);
    await page.screenshot({ path: join(out, 'education-seg-spiky.png') });
    await page.evaluate(() => window.hairtubes!.education.setStep('off'));
    const styled = (await ready(page))!;
    writeFileSync(join(out, 'spiky-style.json'), JSON.stringify(await page.evaluate(() => window.hairtubes!.state.params)));
    const cli = execFileSync(process.execPath, [join(root, 'cli/bin.mjs'), 'groom', join(root, 'public/samples/spiky_hairdo.obj'),
      '--style', join(out, 'spiky-style.json'), '--stats'], { cwd: root, maxBuffer: 256 * 1024 * 1024 }).toString();
    expect(JSON.parse(cli).checksum).toBe(styled.checksum);
    await page.evaluate(() => window.hairtubes!.loadSample('sample_groom'));
  });

  it('no console or page errors', () => {
    expect(pageErrors).toEqual([]);
  });
});

/** Drop a file on the document, as a user would. */
async function dropFile(page: Page, name: string, bytes: Buffer): Promise<void> {
  await page.evaluate(({ name, base64 }) => {
    const data = new DataTransfer();
    data.items.add(new File([Uint8Array.from(atob(base64), (c) => c.charCodeAt(0))], name));
    for (const type of ['dragenter', 'dragover', 'drop']) {
      document.dispatchEvent(new DragEvent(type, { dataTransfer: data, bubbles: true, cancelable: true }));
    }
  }, { name, base64: bytes.toString('base64') });
}

/** Trigger an export the way the File → Export buttons do, and return the downloaded bytes. */
async function download(page: Page, kind: string): Promise<Buffer> {
  const [file] = await Promise.all([
    page.waitForEvent('download', { timeout: 120000 }),
    page.evaluate((k) => window.hairtubes!.exportFile(k), kind),
  ]);
  const path = await file.path();
  return readFileSync(path);
}
