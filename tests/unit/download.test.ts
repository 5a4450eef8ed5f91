// Saving an export: the object URL outlives the browser's reading of the blob (revoked 10 s after the click, a 1 GB
// OBJ export was cancelled in Chromium), and is revoked in the end. The real download() on a fake DOM, URL and clock.
import { afterEach, describe, expect, it, vi } from 'vitest';
import { download, downloadUrlLifetimeMs } from '../../web/app/shell/download';
import { installFakeDom } from './support/fakeDom';

describe('download', () => {
  let uninstall: (() => void) | null = null;
  afterEach(() => {
    uninstall?.();
    uninstall = null;
    vi.unstubAllGlobals();
    vi.useRealTimers();
  });

  it('keeps the URL a minute plus a second per 10 MB', () => {
    expect(downloadUrlLifetimeMs(0)).toBe(60000);
    expect(downloadUrlLifetimeMs(1.0614e9)).toBeGreaterThan(160000);  // the OBJ of 800,000 strands
    expect(downloadUrlLifetimeMs(-5)).toBe(60000);
  });

  it('clicks a link to the blob named as the file, and revokes its URL only after that lifetime', () => {
    uninstall = installFakeDom();
    vi.useFakeTimers();
    vi.stubGlobal('window', globalThis);
    const created: Blob[] = [];
    const revoked: string[] = [];
    const clicked: Array<{ href: string; download: string }> = [];
    vi.stubGlobal('URL', {
      createObjectURL: (b: Blob) => { created.push(b); return `blob:${created.length}`; },
      revokeObjectURL: (u: string) => { revoked.push(u); },
    });
    const createElement = (globalThis as unknown as { document: { createElement: (t: string) => { click(): void; href?: string; download?: string } } }).document.createElement;
    (globalThis as unknown as { document: { createElement: unknown } }).document.createElement = (tag: string) => {
      const node = createElement(tag);
      node.click = () => clicked.push({ href: node.href!, download: node.download! });
      return node;
    };
    const part = new Uint8Array(2_000_000);  // 2 MB: 60.2 s
    download('groom-strands.obj', [part, 'tail'], 'text/plain');
    expect(clicked).toEqual([{ href: 'blob:1', download: 'groom-strands.obj' }]);
    expect(created[0].size).toBe(2_000_004);
    expect(created[0].type).toBe('text/plain');
    vi.advanceTimersByTime(60000);
    expect(revoked).toEqual([]);  // the old 10 s, and a minute: still readable
    vi.advanceTimersByTime(300);
    expect(revoked).toEqual(['blob:1']);
  });
});
