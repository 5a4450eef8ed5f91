// The groom frame (wasm/include/hairtubes/frame.h): the core moves a mesh far from the origin, or of an extreme
// size, into frame = (world − origin) / scale before anything else, so float32 strands keep their precision.
// Everything the core gives (strand buffers, widths, the cleaned mesh, debug layers) is in the frame; the exports
// go back to world coordinates in double. For every ordinary mesh the frame is the identity.

export interface GroomFrame {
  origin: [number, number, number];
  /** A power of two. */
  scale: number;
}

export const IDENTITY_FRAME: Readonly<GroomFrame> = Object.freeze({ origin: [0, 0, 0] as [number, number, number], scale: 1 });

export function isIdentityFrame(frame: GroomFrame | undefined): boolean {
  return frame === undefined || (frame.scale === 1 && frame.origin[0] === 0 && frame.origin[1] === 0 && frame.origin[2] === 0);
}

/** The frame a core record carries (stats or the validation report), checked; absent or malformed: the identity. */
export function frameOf(record: { frame?: unknown } | undefined): GroomFrame {
  const f = record?.frame as Partial<GroomFrame> | undefined;
  const finite = (v: unknown): v is number => typeof v === 'number' && Number.isFinite(v);
  if (!f || !Array.isArray(f.origin) || f.origin.length !== 3 || !f.origin.every(finite) || !finite(f.scale) || !(f.scale > 0)) {
    return { origin: [0, 0, 0], scale: 1 };
  }
  return { origin: [f.origin[0], f.origin[1], f.origin[2]], scale: f.scale };
}

/** World coordinate `axis` (0, 1, 2) of a frame coordinate, in double. */
export function worldCoordinate(frame: GroomFrame, axis: number, value: number): number {
  return frame.origin[axis] + frame.scale * value;
}
