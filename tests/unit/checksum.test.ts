// The JS FNV-1a checksum: the published test vectors, the byte range of a view, and equality with the core's
// stats checksum on real grooms (the CLI, the tests and window.hairtubes all compare grooms by it).
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { beforeAll, describe, expect, it } from 'vitest';
import { fnv1a32, fnv1a32Update, formatChecksum, positionsChecksum } from '../../web/core/checksum';
import { loadCoreNode } from '../../web/core/loadCoreNode';
import { CoreSession, type HairtubesCore } from '../../web/core/session';

const here = (p: string) => fileURLToPath(new URL(p, import.meta.url));
const ascii = (s: string) => new TextEncoder().encode(s);

describe('fnv1a32', () => {
  it('matches the reference FNV-1a 32 vectors', () => {
    // From the FNV reference test suite (Fowler–Noll–Vo).
    expect(fnv1a32(ascii(''))).toBe(0x811c9dc5);
    expect(fnv1a32(ascii('a'))).toBe(0xe40c292c);
    expect(fnv1a32(ascii('foobar'))).toBe(0xbf9cf968);
  });

  it('hashes the little-endian bytes of the floats', () => {
    const floats = new Float32Array([1, -2.5, 0.1]);
    const bytes = new Uint8Array(floats.buffer);
    expect([...bytes.slice(0, 4)]).toEqual([0x00, 0x00, 0x80, 0x3f]); // 1.0f, little-endian
    expect(fnv1a32(floats)).toBe(fnv1a32(bytes));
  });

  it('covers only the view’s own bytes, not its whole buffer', () => {
    const all = new Float32Array([9, 1, 2, 9]);
    expect(fnv1a32(all.subarray(1, 3))).toBe(fnv1a32(new Float32Array([1, 2])));
    expect(fnv1a32(all.subarray(1, 3))).not.toBe(fnv1a32(all));
  });

  it('reads words as the bytes they hold: every offset and length, and slices chained, give the byte loop', () => {
    const byteLoop = (hash: number, b: Uint8Array) => {
      let h = hash | 0;
      for (let i = 0; i < b.length; i++) h = Math.imul(h ^ b[i], 0x01000193);
      return h >>> 0;
    };
    const bytes = new Uint8Array(64);
    for (let i = 0; i < bytes.length; i++) bytes[i] = (i * 151 + 7) & 0xff;  // every byte value class, high bit too
    for (let start = 0; start < 8; start++) {
      for (let end = start; end <= bytes.length; end++) {
        const view = bytes.subarray(start, end);
        expect(fnv1a32(view)).toBe(byteLoop(0x811c9dc5, view));
        const mid = start + ((end - start) >> 1);  // a slice boundary off the word grid
        expect(fnv1a32Update(fnv1a32(bytes.subarray(start, mid)), bytes.subarray(mid, end))).toBe(byteLoop(0x811c9dc5, view));
      }
    }
    const floats = new Float32Array([1, -2.5, 0.1, 3e38, -0]);
    expect(fnv1a32(floats.subarray(1, 4))).toBe(byteLoop(0x811c9dc5, new Uint8Array(floats.buffer, 4, 12)));
  });

  it('formats as fnv1a32: + 8 lowercase hex digits', () => {
    expect(formatChecksum(0x811c9dc5)).toBe('fnv1a32:811c9dc5');
    expect(formatChecksum(0x0000abcd)).toBe('fnv1a32:0000abcd');
    expect(positionsChecksum(new Float32Array(0))).toBe('fnv1a32:811c9dc5');
    expect(positionsChecksum(new Float32Array([1, 2, 3]))).toMatch(/^fnv1a32:[0-9a-f]{8}$/);
  });
});

describe('fnv1a32 against the core', () => {
  let core: HairtubesCore;
  beforeAll(async () => {
    core = await loadCoreNode();
  });

  it.each([
    ['tube_quads.obj', { hairsPerTube: 500 }],
    ['tube_bent_tapered.obj', { hairsPerTube: 1200, seed: 5 }],
    ['many_tubes.obj', { hairsPerTube: 300 }],
    ['nan.obj', { hairsPerTube: 200 }],
  ] as const)('%s: JS checksum of positions = stats checksum', (file, params) => {
    const session = new CoreSession(core);
    try {
      session.loadMesh(new Uint8Array(readFileSync(here(`../../build/fixtures/${file}`))), 'obj');
      session.setParams(params);
      const { stats, buffers } = session.run({ debug: false });
      expect(buffers.positions.length).toBeGreaterThan(0);
      expect(stats.checksum).toMatch(/^fnv1a32:[0-9a-f]{8}$/);
      expect(positionsChecksum(buffers.positions)).toBe(stats.checksum);
    } finally {
      session.dispose();
    }
  });
});
