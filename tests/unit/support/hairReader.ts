// A .hair reader for the tests, written from Cem Yuksel's format description (not from the writer): the 128-byte
// little-endian header, then the arrays its bit field announces, read through a DataView at the view's own offset
// (so a file inside a bigger buffer, at any offset, reads the same). Strict: the byte length must be exact.

export interface HairFile {
  hairCount: number;
  pointCount: number;
  flags: number;
  defaultSegments: number;
  defaultThickness: number;
  defaultTransparency: number;
  defaultColor: [number, number, number];
  info: string;
  /** Per hair (from the array, or the default when it is absent). */
  segments: number[];
  hasSegments: boolean;
  points: Float32Array;
  thickness: Float32Array | null;
  transparency: Float32Array | null;
  colors: Float32Array | null;
}

export function readHair(bytes: Uint8Array): HairFile {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (bytes.byteLength < 128) throw new Error(`.hair: ${bytes.byteLength} bytes, shorter than the header`);
  const signature = String.fromCharCode(view.getUint8(0), view.getUint8(1), view.getUint8(2), view.getUint8(3));
  if (signature !== 'HAIR') throw new Error(`.hair: bad signature '${signature}'`);
  const hairCount = view.getUint32(4, true);
  const pointCount = view.getUint32(8, true);
  const flags = view.getUint32(12, true);
  if (flags & ~0x1f) throw new Error(`.hair: reserved bits set in ${flags.toString(2)}`);
  if (!(flags & 2)) throw new Error('.hair: no points array');
  const defaultSegments = view.getUint32(16, true);
  const defaultThickness = view.getFloat32(20, true);
  const defaultTransparency = view.getFloat32(24, true);
  const defaultColor: [number, number, number] = [view.getFloat32(28, true), view.getFloat32(32, true), view.getFloat32(36, true)];
  let info = '';
  for (let k = 40; k < 128 && view.getUint8(k) !== 0; k++) info += String.fromCharCode(view.getUint8(k));

  let at = 128;
  const floats = (count: number): Float32Array => {
    const out = new Float32Array(count);
    for (let i = 0; i < count; i++, at += 4) out[i] = view.getFloat32(at, true);
    return out;
  };
  const hasSegments = (flags & 1) !== 0;
  const segments: number[] = [];
  for (let h = 0; h < hairCount; h++) {
    if (hasSegments) {
      segments.push(view.getUint16(at, true));
      at += 2;
    } else {
      segments.push(defaultSegments);
    }
  }
  const expected = segments.reduce((n, s) => n + s + 1, 0);
  if (expected !== pointCount) throw new Error(`.hair: segments add up to ${expected} points, header says ${pointCount}`);
  const need = at + 12 * pointCount + (flags & 4 ? 4 * pointCount : 0) + (flags & 8 ? 4 * pointCount : 0) + (flags & 16 ? 12 * pointCount : 0);
  if (need !== bytes.byteLength) throw new Error(`.hair: ${bytes.byteLength} bytes, the header announces ${need}`);
  const points = floats(3 * pointCount);
  const thickness = flags & 4 ? floats(pointCount) : null;
  const transparency = flags & 8 ? floats(pointCount) : null;
  const colors = flags & 16 ? floats(3 * pointCount) : null;
  return {
    hairCount, pointCount, flags, defaultSegments, defaultThickness, defaultTransparency, defaultColor, info,
    segments, hasSegments, points, thickness, transparency, colors,
  };
}
