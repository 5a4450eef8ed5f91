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

/** Continue an FNV-1a 32 over more bytes (so a long buffer can be hashed in slices, between frames). */
export function fnv1a32Update(hash: number, view: ArrayBufferView): number {
  const bytes = new Uint8Array(view.buffer, view.byteOffset, view.byteLength);
  let h = hash | 0;
  for (let i = 0; i < bytes.length; i++) {
    h ^= bytes[i];
    h = Math.imul(h, PRIME);
  }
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
