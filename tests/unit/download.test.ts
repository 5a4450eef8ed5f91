// Saving an export: each object URL lives 10 s plus a second per 10 MB, and a new export revokes the URLs of
// exports at least 10 s old at once (Chromium held every live blob against one budget: a third export of a groom at
// 4000 hairs per tube was cancelled). The real download() on a fake DOM, URL and clock.
import { afterEach, describe, expect, it, vi } from 'vitest';
import { download, DOWNLOAD_URL_MIN_MS, downloadUrlLifetimeMs } from '../../web/app/shell/download';
import { installFakeDom } from './support/fakeDom';

describe('download', () => {
  let uninstall: (() => void) | null = null;
  afterEach(() => {
    uninstall?.();
    uninstall = null;
    vi.unstubAllGlobals();
    vi.useRealTimers();
  });

  it('keeps a URL 10 s plus a second per 10 MB', () => {
    expect(downloadUrlLifetimeMs(0)).toBe(10000);
    expect(downloadUrlLifetimeMs(1.0614e9)).toBeCloseTo(116140, 0);  // the OBJ of 800,000 strands
    expect(downloadUrlLifetimeMs(-5)).toBe(10000);
    expect(DOWNLOAD_URL_MIN_MS).toBe(10000);
  });

  it('clicks a link to the blob named as the file; revokes its URL after its lifetime, or at a later export once 10 s old', () => {
    uninstall = installFakeDom();
    vi.useFakeTimers();
    let clock = 0;
    const created: Blob[] = [];
    const revoked: string[] = [];
    const clicked: Array<{ href: string; download: string }> = [];
    vi.stubGlobal('URL', {
      createObjectURL: (b: Blob) => { created.push(b); return `blob:${created.length}`; },
      revokeObjectURL: (u: string) => { revoked.push(u); },
    });
    const doc = (globalThis as unknown as { document: { createElement: (t: string) => { click(): void; href?: string; download?: string } } }).document;
    const createElement = doc.createElement;
    doc.createElement = (tag: string) => {
      const node = createElement(tag);
      node.click = () => clicked.push({ href: node.href!, download: node.download! });
      return node;
    };
    const wait = (ms: number) => { clock += ms; vi.advanceTimersByTime(ms); };
    download('groom-strands.obj', [new Uint8Array(200_000_000), 'tail'], 'text/plain', () => clock);  // lives 30 s
    expect(clicked).toEqual([{ href: 'blob:1', download: 'groom-strands.obj' }]);
    expect(created[0].size).toBe(200_000_004);
    expect(created[0].type).toBe('text/plain');
    wait(9000);
    download('groom-style.json', ['{}'], 'application/json', () => clock);  // the OBJ is 9 s old: kept
    expect(revoked).toEqual([]);
    wait(2000);
    expect(revoked).toEqual([]);  // the style's 10 s are not up, nor the OBJ's 30
    download('groom-strands.hair', [new Uint8Array(10)], 'application/octet-stream', () => clock);  // 11 s: the OBJ goes
    expect(revoked).toEqual(['blob:1']);
    wait(8000);
    expect(revoked).toEqual(['blob:1', 'blob:2']);  // the style's lifetime
    wait(2100);
    expect(revoked).toEqual(['blob:1', 'blob:2', 'blob:3']);
    wait(20000);
    expect(revoked).toHaveLength(3);  // the OBJ's own timer was cleared with it
  });
});
