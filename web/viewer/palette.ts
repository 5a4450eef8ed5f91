// A stable categorical palette for ids (clumps, fracture cells): 16 colours, hues spread by the golden angle so
// consecutive ids land far apart on the colour wheel, lightness alternating so neighbours differ in value too
// (which is what still reads on a grey software renderer). The colour of (tube, id) depends on nothing else, so a
// clump keeps its colour across regrooms, and the strands of cell c (with clump count ≤ 1 the clump id is the
// cell) have the colour of that cell's outline in the fracture layer.

export const PALETTE_SIZE = 16;
/** Neighbouring tubes start the palette this many entries apart (coprime with 16: every id offset is reachable). */
const TUBE_STRIDE = 5;

const GOLDEN = 0.381966011250105; // 1 − 1/φ

function hslToRgb(h: number, s: number, l: number): [number, number, number] {
  const a = s * Math.min(l, 1 - l);
  const f = (n: number): number => {
    const k = (n + h * 12) % 12;
    return l - a * Math.max(-1, Math.min(k - 3, 9 - k, 1));
  };
  return [f(0), f(8), f(4)];
}

/** The palette in sRGB, components in [0, 1]. */
export const PALETTE_SRGB: ReadonlyArray<readonly [number, number, number]> = Array.from({ length: PALETTE_SIZE }, (_, i) =>
  hslToRgb((0.08 + i * GOLDEN) % 1, 0.7, i % 2 === 0 ? 0.62 : 0.46));

/** Palette entry of id `id` in tube `tube`. */
export function paletteIndex(tube: number, id: number): number {
  const k = (id + TUBE_STRIDE * tube) % PALETTE_SIZE;
  return k < 0 ? k + PALETTE_SIZE : k;
}

export function paletteSRGB(tube: number, id: number): readonly [number, number, number] {
  return PALETTE_SRGB[paletteIndex(tube, id)];
}

/** sRGB → linear (the IEC 61966-2-1 transfer function), one component. */
export function srgbToLinear(c: number): number {
  return c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4);
}

/** Linear → sRGB, one component (clamped to [0, 1]). */
export function linearToSrgb(c: number): number {
  const x = Math.min(1, Math.max(0, c));
  return x <= 0.0031308 ? x * 12.92 : 1.055 * Math.pow(x, 1 / 2.4) - 0.055;
}

/** The palette colour in linear RGB (what three.js vertex colours and shader uniforms hold). */
export function paletteLinear(tube: number, id: number): [number, number, number] {
  const [r, g, b] = paletteSRGB(tube, id);
  return [srgbToLinear(r), srgbToLinear(g), srgbToLinear(b)];
}
