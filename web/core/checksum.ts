// The positions checksum shared by the core's stats (`fnv1a32` in pipeline.h), the CLI and window.hairtubes:
// 32-bit FNV-1a over the raw bytes of a Float32Array. Byte order is the platform's, which is little-endian for
// every JS engine we run on and for wasm, so the same floats give the same bytes as the core hashes.

const OFFSET_BASIS = 0x811c9dc5;
const PRIME = 0x01000193;

/** FNV-1a 32 over the bytes of any typed array view (only its own byte range, not the whole buffer). */
export function fnv1a32(view: ArrayBufferView): number {
  return fnv1a32Update(OFFSET_BASIS, view);
}

/** The FNV-1a 32 state before any byte (fnv1a32Update's first `hash`). */
export const FNV1A32_START = OFFSET_BASIS;

/**
 * Continue an FNV-1a 32 over more bytes (so a long buffer can be hashed in slices, between frames). The same bytes
 * in the same order as a byte loop, but read four at a time from 32-bit words (little-endian: the low byte
 * first): 2.3× faster in V8 (92 MB of positions, 296–323 → 130–142 ms in Node), as each byte no longer costs a load
 * and a loop test. The unaligned head and tail go byte by byte.
 */
export function fnv1a32Update(hash: number, view: ArrayBufferView): number {
  const { buffer, byteOffset, byteLength } = view;
  const bytes = new Uint8Array(buffer, byteOffset, byteLength);
  const head = Math.min(byteLength, (4 - (byteOffset & 3)) & 3);
  const wordCount = (byteLength - head) >>> 2;
  let h = hash | 0;
  for (let i = 0; i < head; i++) h = Math.imul(h ^ bytes[i], PRIME);
  // No words: past a short view's head the offset may be unaligned, which an Int32Array refuses even when empty.
  const words = wordCount > 0 ? new Int32Array(buffer, byteOffset + head, wordCount) : new Int32Array(0);
  for (let k = 0; k < wordCount; k++) {
    const w = words[k];
    h = Math.imul(h ^ (w & 0xff), PRIME);
    h = Math.imul(h ^ ((w >>> 8) & 0xff), PRIME);
    h = Math.imul(h ^ ((w >>> 16) & 0xff), PRIME);
    h = Math.imul(h ^ (w >>> 24), PRIME);
  }
  for (let i = head + 4 * wordCount; i < byteLength; i++) h = Math.imul(h ^ bytes[i], PRIME);
  return h >>> 0;
}

/** 'fnv1a32:' + 8 lowercase hex digits, the format of the stats record's `checksum`. */
export function formatChecksum(hash: number): string {
  return `fnv1a32:${(hash >>> 0).toString(16).padStart(8, '0')}`;
}

/** The checksum of a positions buffer exactly as the core reports it. */
export function positionsChecksum(positions: Float32Array): string {
  return formatChecksum(fnv1a32(positions));
}
