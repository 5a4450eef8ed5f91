// The shaded mode's preview of a restyle (docs/method.md §12d): the ribbon renderer drawn over the shown strands
// only, their points expanded on the CPU from the restyle's descriptions (cpuExpand.ts). The shown strands are
// made into strand buffers of their own, so the ribbons are the same renderer, shader and closing segments as the
// exact hair's (strandsShaded.ts), and the preview stays until the exact hair replaces it.
import type { StrandBuffers } from '../core/session';

/**
 * The first `strands` ranked strands of `b` (order: rank → strand) as buffers of their own, in rank order, with
 * `positions` and `t` for their points in that order (the expansion's), and `width` when given (new strands: the
 * expansion's too), everything else gathered from `b`; and their strand hashes. Without `width`, a stray whose
 * length changes keeps the width it has in `b` until the exact hair comes.
 */
export function shownStrandBuffers(
  b: StrandBuffers, hashes: Float32Array, order: Uint32Array, strands: number, positions: Float32Array, t: Float32Array,
  givenWidth?: Float32Array,
): { buffers: StrandBuffers; hashes: Float32Array } {
  if (!(strands >= 0 && strands <= order.length)) throw new RangeError(`shown strands: ${strands} of ${order.length}`);
  const offsets = new Uint32Array(strands + 1);
  for (let k = 0; k < strands; k++) {
    const s = order[k];
    offsets[k + 1] = offsets[k] + (b.offsets[s + 1] - b.offsets[s]);
  }
  const points = offsets[strands];
  if (positions.length !== 3 * points || t.length !== points) {
    throw new RangeError(`shown strands: ${points} points, given ${positions.length / 3} positions and ${t.length} t`);
  }
  const perStrand = <A extends Float32Array | Uint32Array>(src: A, width: number, make: (n: number) => A): A => {
    const out = make(strands * width);
    for (let k = 0; k < strands; k++) out.set(src.subarray(order[k] * width, order[k] * width + width), k * width);
    return out;
  };
  const f32 = (n: number) => new Float32Array(n);
  const u32 = (n: number) => new Uint32Array(n);
  if (givenWidth && givenWidth.length !== points) throw new RangeError(`shown strands: ${points} points, given ${givenWidth.length} widths`);
  let width = givenWidth;
  if (!width) {
    width = new Float32Array(points);
    for (let k = 0; k < strands; k++) {
      const from = b.offsets[order[k]];
      width.set(b.width.subarray(from, from + offsets[k + 1] - offsets[k]), offsets[k]);
    }
  }
  const buffers: StrandBuffers = {
    positions, offsets, t, width,
    tube: perStrand(b.tube, 1, u32), r: perStrand(b.r, 1, f32), theta: perStrand(b.theta, 1, f32),
    flags: perStrand(b.flags, 1, u32), rootUV: perStrand(b.rootUV, 2, f32), color: perStrand(b.color, 3, f32),
    clump: perStrand(b.clump, 1, u32),
  };
  return { buffers, hashes: perStrand(hashes, 1, f32) };
}
