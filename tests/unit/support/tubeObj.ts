// Open cylinders written as OBJ text, for grooms of any shape and size the tests need (uneven tube sizes, a
// thousand tubes, a million faces) without a file in the repo. Each cylinder is one tube of around × along quads.
export interface CylinderSpec {
  around: number;
  along: number;
  radius?: number;
  length?: number;
  /** Where its root ring's centre sits. */
  origin?: [number, number, number];
}

/** One OBJ with every cylinder as its own tube (vertex rows along z, faces wound outward). */
export function cylindersObj(specs: readonly CylinderSpec[]): string {
  const lines: string[] = ['# tests/unit/support/tubeObj.ts'];
  const faces: string[] = [];
  let base = 1;
  for (const s of specs) {
    const r = s.radius ?? 0.1;
    const length = s.length ?? 1;
    const [ox, oy, oz] = s.origin ?? [0, 0, 0];
    for (let j = 0; j <= s.along; j++) {
      const z = oz + (length * j) / s.along;
      for (let i = 0; i < s.around; i++) {
        const a = (2 * Math.PI * i) / s.around;
        lines.push(`v ${(ox + r * Math.cos(a)).toFixed(6)} ${(oy + r * Math.sin(a)).toFixed(6)} ${z.toFixed(6)}`);
      }
    }
    for (let j = 0; j < s.along; j++) {
      for (let i = 0; i < s.around; i++) {
        const i1 = (i + 1) % s.around;
        const v = (jj: number, ii: number) => base + jj * s.around + ii;
        faces.push(`f ${v(j, i)} ${v(j, i1)} ${v(j + 1, i1)} ${v(j + 1, i)}`);
      }
    }
    base += (s.along + 1) * s.around;
  }
  return `${lines.join('\n')}\n${faces.join('\n')}\n`;
}

/** `count` small cylinders on a grid (a thousand-tube groom). */
export function manyCylindersObj(count: number, around = 8, along = 12): string {
  const side = Math.ceil(Math.sqrt(count));
  return cylindersObj(Array.from({ length: count }, (_, t) => ({
    around, along, radius: 0.04, length: 0.6 + 0.2 * ((t * 7) % 5) / 4, origin: [0.12 * (t % side), 0.12 * Math.floor(t / side), 0] as [number, number, number],
  })));
}
