// Strands in Cem Yuksel's binary .hair format (http://www.cemyuksel.com/research/hairmodels/), little-endian:
//
//   bytes 0–3     "HAIR"
//   4–7           uint32 hair count            8–11   uint32 point count
//   12–15         uint32 arrays present: bit0 segments, bit1 points (always), bit2 thickness, bit3 transparency,
//                 bit4 colour
//   16–19         uint32 default segments      20–23  float32 default thickness
//   24–27         float32 default transparency 28–39  float32 × 3 default colour
//   40–127        char[88] info, ASCII, zero padded (we keep a terminating zero: at most 87 characters)
//   then, in this order, the arrays present: segments uint16 per hair (points − 1), points float32 × 3,
//   thickness float32 per point, transparency float32 per point, colour float32 × 3 per point.
//
// Thickness is our width buffer as it is: the full width (a diameter) in mesh units. Colour per point is the
// strand's colour (options.colors or the root colour), times an optional root→tip gradient over t. With `compact`
// (default) an array whose values are all equal is left out and its value goes to the header default — in
// particular segments when every strand has the same point count (every strand of a tube has the same count, so
// a groom whose tubes share a ring count needs no segments array). The transparency array is never written (default 0, or
// options.transparency). A hair has at most 65535 segments (uint16) whether or not the array is written.
// Strands with fewer than two points are not curves and are left out. The arrays after `segments` can start at an
// odd offset, so everything is written through a DataView.
import { type GroomFrame, isIdentityFrame, worldCoordinate } from '../core/frame';
import type { StrandBuffers } from '../core/session';
import { checkStrandBuffers, type ColorGradient, type ExportStrands, MIN_CURVE_POINTS, pointColor } from './strandData';

export const HAIR_HEADER_BYTES = 128;
export const HAIR_INFO_BYTES = 88;
export const HAIR_MAX_SEGMENTS = 0xffff;

export const HAIR_HAS_SEGMENTS = 1 << 0;
export const HAIR_HAS_POINTS = 1 << 1;
export const HAIR_HAS_THICKNESS = 1 << 2;
export const HAIR_HAS_TRANSPARENCY = 1 << 3;
export const HAIR_HAS_COLOR = 1 << 4;

export interface HairExportOptions {
  /** Per-strand colour S × 3 in place of buffers.color. */
  colors?: Float32Array;
  /** Point colour = strand colour × mix(root, tip, t). */
  gradient?: ColorGradient;
  /** The header's info text (ASCII; other characters become '?'; cut at 87). Default: a hairtubes summary. */
  info?: string;
  /** Header default transparency (default 0, opaque). */
  transparency?: number;
  /** Leave out arrays whose values are all equal (default true); false writes segments, thickness and colour. */
  compact?: boolean;
  /** The groom's frame: points and thickness are written in world units (float32, as the format holds them). */
  frame?: GroomFrame;
}

/** What a call will write, known before any byte is: the CLI can size a file, the tests check the length. */
export interface HairLayout {
  hairs: number;
  points: number;
  flags: number;
  defaultSegments: number;
  defaultThickness: number;
  defaultTransparency: number;
  defaultColor: [number, number, number];
  info: string;
  byteLength: number;
  /** Strand indices written, in buffer order. */
  strands: Uint32Array;
}

function asciiInfo(text: string): string {
  return text.replace(/[^\x20-\x7e]/g, '?').slice(0, HAIR_INFO_BYTES - 1);
}

/** The header fields, the arrays present and the byte length for these buffers and options. */
export function hairLayout(buffers: ExportStrands, options: HairExportOptions = {}): HairLayout {
  const strands = buffers;
  checkStrandBuffers(strands, options.colors);
  const { offsets, width, t } = strands;
  const colors = options.colors ?? strands.color;
  const gradient = options.gradient;
  const compact = options.compact ?? true;
  if (options.transparency !== undefined && !Number.isFinite(options.transparency)) {
    throw new RangeError('.hair: transparency must be a finite number');
  }

  const kept: number[] = [];
  let points = 0;
  for (let s = 0; s + 1 < offsets.length; s++) {
    const n = offsets[s + 1] - offsets[s];
    if (n < MIN_CURVE_POINTS) continue;
    if (n - 1 > HAIR_MAX_SEGMENTS) {
      throw new RangeError(`.hair: strand ${s} has ${n - 1} segments; the format allows at most ${HAIR_MAX_SEGMENTS}`);
    }
    kept.push(s);
    points += n;
  }
  if (kept.length > 0xffffffff || points > 0xffffffff) throw new RangeError('.hair: more hairs or points than a uint32 counts');

  // First value of each array, and whether every value equals it.
  const first = kept.length > 0 ? kept[0] : -1;
  const segments0 = first >= 0 ? offsets[first + 1] - offsets[first] - 1 : 0;
  const width0 = first >= 0 ? width[offsets[first]] : 1;
  const color0: [number, number, number] = [1, 1, 1];
  if (first >= 0) for (let c = 0; c < 3; c++) color0[c] = Math.fround(pointColor(colors, first, c, t[offsets[first]], gradient));
  let sameSegments = true, sameWidth = true, sameColor = true;
  for (const s of kept) {
    if (offsets[s + 1] - offsets[s] - 1 !== segments0) sameSegments = false;
    for (let p = offsets[s]; p < offsets[s + 1]; p++) {
      if (width[p] !== width0) sameWidth = false;
      if (sameColor) {
        for (let c = 0; c < 3; c++) if (Math.fround(pointColor(colors, s, c, t[p], gradient)) !== color0[c]) sameColor = false;
      }
    }
  }

  let flags = HAIR_HAS_POINTS;
  if (!compact || !sameSegments) flags |= HAIR_HAS_SEGMENTS;
  if (!compact || !sameWidth) flags |= HAIR_HAS_THICKNESS;
  if (!compact || !sameColor) flags |= HAIR_HAS_COLOR;

  let byteLength = HAIR_HEADER_BYTES + 12 * points;
  if (flags & HAIR_HAS_SEGMENTS) byteLength += 2 * kept.length;
  if (flags & HAIR_HAS_THICKNESS) byteLength += 4 * points;
  if (flags & HAIR_HAS_COLOR) byteLength += 12 * points;

  const tubes = new Set<number>();
  for (const s of kept) tubes.add(strands.tube[s]);
  return {
    hairs: kept.length,
    points,
    flags,
    defaultSegments: segments0,
    defaultThickness: width0,
    defaultTransparency: Math.fround(options.transparency ?? 0),
    defaultColor: color0,
    info: asciiInfo(options.info ?? `hairtubes: ${tubes.size} tubes, ${kept.length} strands, ${points} points`),
    byteLength,
    strands: Uint32Array.from(kept),
  };
}

/**
 * Write the .hair file into `target` at `byteOffset` (any offset: DataView writes are unaligned-safe).
 * Returns the bytes written; throws a RangeError when the target is too small.
 */
export function writeHair(
  target: Uint8Array,
  byteOffset: number,
  buffers: ExportStrands,
  options: HairExportOptions = {},
): number {
  return writeLayout(target, byteOffset, buffers, options, hairLayout(buffers, options));
}

function writeLayout(
  target: Uint8Array,
  byteOffset: number,
  buffers: ExportStrands,
  options: HairExportOptions,
  layout: HairLayout,
): number {
  if (!(byteOffset >= 0) || byteOffset + layout.byteLength > target.length) {
    throw new RangeError(`.hair: ${layout.byteLength} bytes do not fit at offset ${byteOffset} of a ${target.length}-byte target`);
  }
  const view = new DataView(target.buffer, target.byteOffset + byteOffset, layout.byteLength);
  const { offsets, positions, width, t } = buffers;
  const colors = options.colors ?? buffers.color;
  const le = true;

  for (let k = 0; k < 4; k++) view.setUint8(k, 'HAIR'.charCodeAt(k));
  view.setUint32(4, layout.hairs, le);
  view.setUint32(8, layout.points, le);
  view.setUint32(12, layout.flags, le);
  view.setUint32(16, layout.defaultSegments, le);
  view.setFloat32(20, layout.defaultThickness, le);
  view.setFloat32(24, layout.defaultTransparency, le);
  for (let c = 0; c < 3; c++) view.setFloat32(28 + 4 * c, layout.defaultColor[c], le);
  for (let k = 0; k < HAIR_INFO_BYTES; k++) view.setUint8(40 + k, k < layout.info.length ? layout.info.charCodeAt(k) : 0);

  let at = HAIR_HEADER_BYTES;
  if (layout.flags & HAIR_HAS_SEGMENTS) {
    for (const s of layout.strands) {
      view.setUint16(at, offsets[s + 1] - offsets[s] - 1, le);
      at += 2;
    }
  }
  for (const s of layout.strands) {
    for (let i = 3 * offsets[s]; i < 3 * offsets[s + 1]; i++) {
      view.setFloat32(at, positions[i], le);
      at += 4;
    }
  }
  if (layout.flags & HAIR_HAS_THICKNESS) {
    for (const s of layout.strands) {
      for (let p = offsets[s]; p < offsets[s + 1]; p++) {
        view.setFloat32(at, width[p], le);
        at += 4;
      }
    }
  }
  if (layout.flags & HAIR_HAS_COLOR) {
    for (const s of layout.strands) {
      for (let p = offsets[s]; p < offsets[s + 1]; p++) {
        for (let c = 0; c < 3; c++) {
          view.setFloat32(at, pointColor(colors, s, c, t[p], options.gradient), le);
          at += 4;
        }
      }
    }
  }
  return at;
}

/** The .hair file as bytes. */
export function exportHair(buffers: ExportStrands, options: HairExportOptions = {}): Uint8Array {
  const strands = inWorld(buffers, options.frame);
  const layout = hairLayout(strands, options);
  const bytes = new Uint8Array(layout.byteLength);
  writeLayout(bytes, 0, strands, options, layout);
  return bytes;
}

/** The buffers in world units (a copy of positions and widths), or the buffers themselves in the identity frame. */
function inWorld(buffers: ExportStrands, frame: GroomFrame | undefined): ExportStrands {
  if (!frame || isIdentityFrame(frame)) return buffers;
  const positions = new Float32Array(buffers.positions.length);
  for (let i = 0; i < positions.length; i++) positions[i] = worldCoordinate(frame, i % 3, buffers.positions[i]);
  const width = new Float32Array(buffers.width.length);
  for (let i = 0; i < width.length; i++) width[i] = buffers.width[i] * frame.scale;
  return { ...buffers, positions, width };
}
