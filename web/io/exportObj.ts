// Strands as a Wavefront OBJ: one `v` per point, one `l` polyline per strand (1-based indices), the way DCC tools
// import curves; a closed strand (a ring tube's, STRAND_PERIODIC) repeats its first index at the end of its line.
// Pure functions over StrandBuffers, shared by the app and the CLI.
//
// Output is built as an array of chunks joined once (string concatenation in a loop is quadratic in the worst
// case); exportObjChunks lets the CLI stream a groom too large for one JS string (V8 caps strings at ~512 MB).
import { type GroomFrame, isIdentityFrame, worldCoordinate } from '../core/frame';
import type { StrandBuffers } from '../core/session';
import { isPeriodicStrand } from './strandData';

/** Shortest decimal that reads back as the same float32 (7 significant digits usually do, 9 always do). */
export function formatFloat32(value: number): string {
  if (!Number.isFinite(value)) return String(value);
  if (value === 0) return '0';
  for (const digits of [7, 8]) {
    const text = value.toPrecision(digits);
    if (Math.fround(Number(text)) === value) return trimZeros(text);
  }
  return trimZeros(value.toPrecision(9));
}

function trimZeros(text: string): string {
  // "1.500000" -> "1.5", "2.000000e-7" -> "2e-7"; an integer-looking toPrecision has no '.' to trim.
  const e = text.indexOf('e');
  const mantissa = e < 0 ? text : text.slice(0, e);
  const exponent = e < 0 ? '' : text.slice(e);
  if (!mantissa.includes('.')) return text;
  return mantissa.replace(/\.?0+$/, '') + exponent;
}

/**
 * `v x y z` of point p: the float32 values as they are in the identity frame; otherwise the world coordinates,
 * origin + scale · value in double, written shortest round-trip (a float32 cannot hold a point far from the origin).
 */
export function vertexLine(points: Float32Array, p: number, frame?: GroomFrame): string {
  if (isIdentityFrame(frame)) {
    return `v ${formatFloat32(points[3 * p])} ${formatFloat32(points[3 * p + 1])} ${formatFloat32(points[3 * p + 2])}\n`;
  }
  const f = frame as GroomFrame;
  return `v ${worldCoordinate(f, 0, points[3 * p])} ${worldCoordinate(f, 1, points[3 * p + 1])} ${worldCoordinate(f, 2, points[3 * p + 2])}\n`;
}

/** Number of distinct tube ids among the strands. */
export function countTubes(buffers: StrandBuffers): number {
  return new Set(buffers.tube).size;
}

const LINES_PER_CHUNK = 8192;

/** The OBJ text as a generator of chunks (a page drains it in slices, yielding between: no freeze). */
export function* generateObjChunks(buffers: StrandBuffers, frame?: GroomFrame): Generator<string> {
  const { positions, offsets } = buffers;
  const strands = Math.max(0, offsets.length - 1);
  const points = positions.length / 3;
  yield `# hairtubes strands: ${countTubes(buffers)} tubes, ${strands} strands, ${points} points\n` +
    '# one `l` polyline per strand, root first\n';
  let lines: string[] = [];
  for (let p = 0; p < points; p++) {
    lines.push(vertexLine(positions, p, frame));
    if (lines.length >= LINES_PER_CHUNK) {
      yield lines.join('');
      lines = [];
    }
  }
  for (let s = 0; s < strands; s++) {
    let line = 'l';
    for (let p = offsets[s]; p < offsets[s + 1]; p++) line += ` ${p + 1}`;
    // A closed loop (STRAND_PERIODIC) ends on its first vertex again.
    if (offsets[s + 1] - offsets[s] > 1 && isPeriodicStrand(buffers.flags, s)) line += ` ${offsets[s] + 1}`;
    lines.push(`${line}\n`);
    if (lines.length >= LINES_PER_CHUNK) {
      yield lines.join('');
      lines = [];
    }
  }
  if (lines.length > 0) yield lines.join('');
}

/** The OBJ text as chunks (concatenate them in order). */
export function exportObjChunks(buffers: StrandBuffers, frame?: GroomFrame): string[] {
  return [...generateObjChunks(buffers, frame)];
}

/** The whole OBJ document as one string. */
export function exportObj(buffers: StrandBuffers, frame?: GroomFrame): string {
  return exportObjChunks(buffers, frame).join('');
}
