// Strands as a JSON document ("hairtubes-strands" v1): the §11 buffers as flat arrays, for tools and tests.
// Floats are written as the shortest decimal that reads back as the same float32, so a round trip through
// Float32Array.from(doc.positions) reproduces the buffers bit for bit. A groom moved into a frame (core/frame.ts:
// a mesh far from the origin or of an extreme size) adds "frame": positions and widths stay the buffers' float32
// values, and world = frame.origin + frame.scale · value.
import { type GroomFrame, isIdentityFrame } from '../core/frame';
import type { StrandBuffers } from '../core/session';
import { formatFloat32 } from './exportObj';

export const STRANDS_FORMAT = 'hairtubes-strands';
export const STRANDS_VERSION = 1;

/** The document's shape once parsed. */
export interface StrandsDocument {
  format: typeof STRANDS_FORMAT;
  version: typeof STRANDS_VERSION;
  strands: number;
  points: number;
  offsets: number[];
  positions: number[];
  tube: number[];
  r: number[];
  theta: number[];
  flags: number[];
  rootUV: number[];
  color: number[];
  t: number[];
  width: number[];
  /** Only when the groom's frame is not the identity. */
  frame?: GroomFrame;
}

// The v1 document's keys, in order (offsets first: a reader can size everything before positions arrive). A file
// format, so listed here rather than taken from core/strandBuffers.ts: a new buffer does not change v1.
const ARRAY_KEYS = ['offsets', 'positions', 'tube', 'r', 'theta', 'flags', 'rootUV', 'color', 't', 'width'] as const;
const VALUES_PER_CHUNK = 65536;

function* arrayChunks(values: Float32Array | Uint32Array): Generator<string> {
  const float = values instanceof Float32Array;
  yield '[';
  for (let start = 0; start < values.length; start += VALUES_PER_CHUNK) {
    const end = Math.min(values.length, start + VALUES_PER_CHUNK);
    const parts = new Array<string>(end - start);
    for (let i = start; i < end; i++) {
      const v = values[i];
      // JSON has no NaN/Infinity; the core never emits them in strand buffers, but never write invalid JSON.
      parts[i - start] = float ? (Number.isFinite(v) ? formatFloat32(v) : 'null') : String(v);
    }
    yield (start > 0 ? ',' : '') + parts.join(',');
  }
  yield ']';
}

/** The JSON document as a generator of chunks (a page drains it in slices, yielding between: no freeze). */
export function* generateJsonChunks(buffers: StrandBuffers, frame?: GroomFrame): Generator<string> {
  const strands = Math.max(0, buffers.offsets.length - 1);
  const points = buffers.positions.length / 3;
  yield `{"format":"${STRANDS_FORMAT}","version":${STRANDS_VERSION},"strands":${strands},"points":${points}`;
  if (frame && !isIdentityFrame(frame)) yield `,\n"frame":${JSON.stringify({ origin: frame.origin, scale: frame.scale })}`;
  for (const key of ARRAY_KEYS) {
    yield `,\n"${key}":`;
    yield* arrayChunks(buffers[key]);
  }
  yield '}\n';
}

/** The JSON document as chunks (concatenate them in order). */
export function exportJsonChunks(buffers: StrandBuffers, frame?: GroomFrame): string[] {
  return [...generateJsonChunks(buffers, frame)];
}

/** The whole JSON document as one string. */
export function exportJson(buffers: StrandBuffers, frame?: GroomFrame): string {
  return exportJsonChunks(buffers, frame).join('');
}
