// Strand colours: texture sampling on synthetic images (bilinear, wrap, v flip), the stable clump palette, the
// per-strand colours of every colour source with its fallbacks, the shaders' base-colour formula, and the
// per-point colour attribute in both renderers (no rebuild for display-only changes).
import { describe, expect, it } from 'vitest';
import * as THREE from 'three';
import type { StrandBuffers } from '../../web/core/session';
import { decodeSize, isTextureName, sampleTextureColors, type TextureImage } from '../../web/viewer/textureColors';
import { partitionDrop } from '../../web/app/shell/dropZone';
import { defaultDisplay, type DisplaySettings } from '../../web/app/state/state';
import { linearToSrgb, PALETTE_SIZE, PALETTE_SRGB, paletteIndex, paletteLinear, paletteSRGB, srgbToLinear } from '../../web/viewer/palette';
import {
  baseColor, colorShading, normalizeColorSource, NOTES, pointColorBytes, resolveStrandColors,
} from '../../web/viewer/strandColors';
import { createFastStrands } from '../../web/viewer/strandsFast';
import { createShadedStrands } from '../../web/viewer/strandsShaded';
import { HairView } from '../../web/viewer/hairView';

/** 2 × 2 RGBA: top row red, green; bottom row blue, white (row 0 = top, as ImageData). */
function quad(): TextureImage {
  const px = [[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 255]];
  const data = new Uint8ClampedArray(16);
  px.forEach((c, i) => data.set([...c, 255], i * 4));
  return { width: 2, height: 2, data };
}

const near = (a: ArrayLike<number>, b: ArrayLike<number>, eps = 1e-6): void => {
  expect(a.length).toBe(b.length);
  for (let i = 0; i < a.length; i++) expect(Math.abs(a[i] - b[i]), `index ${i}: ${a[i]} vs ${b[i]}`).toBeLessThan(eps);
};

/** Three strands in two tubes: 2, 3 and 2 points. */
function buffers(over: Partial<StrandBuffers> = {}): StrandBuffers {
  const points = 7;
  return {
    positions: new Float32Array(points * 3).map((_, i) => i * 0.1),
    offsets: new Uint32Array([0, 2, 5, 7]),
    tube: new Uint32Array([0, 0, 1]),
    r: new Float32Array(3),
    theta: new Float32Array(3),
    flags: new Uint32Array(3),
    rootUV: new Float32Array([0.25, 0.75, 0.75, 0.75, 0.25, 0.25]),
    color: new Float32Array([1, 0, 0, 0.5, 0.5, 0.5, 0, 0, 1]),
    clump: new Uint32Array([0, 1, 0]),
    t: new Float32Array([0, 1, 0, 0.5, 1, 0, 1]),
    width: new Float32Array(points).fill(0.01),
    ...over,
  };
}

describe('texture sampling', () => {
  it('hits texel centres exactly, v up (OBJ) flipped to the image rows', () => {
    const uv = new Float32Array([0.25, 0.75, 0.75, 0.75, 0.25, 0.25, 0.75, 0.25]);
    near(sampleTextureColors(quad(), uv), [1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1]);
  });

  it('v down (glTF) reads rows as they are', () => {
    near(sampleTextureColors(quad(), new Float32Array([0.25, 0.25, 0.25, 0.75]), 'repeat', false), [1, 0, 0, 0, 0, 1]);
  });

  it('is bilinear between texel centres', () => {
    near(sampleTextureColors(quad(), new Float32Array([0.5, 0.5])), [0.5, 0.5, 0.5]); // the mean of all four
    near(sampleTextureColors(quad(), new Float32Array([0.5, 0.75])), [0.5, 0.5, 0]); // between red and green
    // A quarter texel right of and below red's centre: weights 9/16 red, 3/16 green, 3/16 blue, 1/16 white.
    near(sampleTextureColors(quad(), new Float32Array([0.375, 0.625])), [0.625, 0.25, 0.25]);
    // A 4 × 1 ramp in red: x = u·4 − ½ = 1.25 → 85 + ¼ · 85.
    const ramp: TextureImage = { width: 4, height: 1, data: new Uint8ClampedArray([0, 0, 0, 255, 85, 0, 0, 255, 170, 0, 0, 255, 255, 0, 0, 255]) };
    const [r] = sampleTextureColors(ramp, new Float32Array([1.75 / 4, 0.5]));
    expect(r).toBeCloseTo((85 + 0.25 * 85) / 255, 6);
  });

  it('repeats outside [0, 1] (and across the seam); clamp extends the edge', () => {
    const a = sampleTextureColors(quad(), new Float32Array([0.25, 0.75]));
    near(sampleTextureColors(quad(), new Float32Array([1.25, 0.75, -0.75, 1.75, 3.25, -0.25])), [...a, ...a, ...a]);
    // u = 0: halfway between the last column (wrapped) and the first.
    near(sampleTextureColors(quad(), new Float32Array([0, 0.75])), [0.5, 0.5, 0]);
    near(sampleTextureColors(quad(), new Float32Array([0, 0.75]), 'clamp'), [1, 0, 0]);
  });

  it('non-finite UVs and empty images give black, never NaN', () => {
    near(sampleTextureColors(quad(), new Float32Array([Number.NaN, 0.5])), [0, 0, 0]);
    near(sampleTextureColors({ width: 0, height: 0, data: new Uint8ClampedArray(0) }, new Float32Array([0.5, 0.5])), [0, 0, 0]);
  });

  it('recognises dropped images and sorts a drop into mesh + texture', () => {
    expect(['a.PNG', 'b.jpg', 'c.jpeg', 'd.webp'].every(isTextureName)).toBe(true);
    expect(['a.obj', 'png', 'b.gif'].some(isTextureName)).toBe(false);
    const files = [{ name: 'skin.png' }, { name: 'hair.obj' }, { name: 'extra.jpg' }, { name: 'two.ply' }];
    expect(partitionDrop(files)).toEqual({ mesh: files[1], texture: files[0], ignored: [files[2], files[3]] });
    expect(partitionDrop([{ name: 'only.webp' }])).toEqual({ mesh: null, texture: { name: 'only.webp' }, ignored: [] });
    expect(decodeSize(8192, 2048)).toEqual({ width: 4096, height: 1024 });
    expect(decodeSize(640, 480)).toEqual({ width: 640, height: 480 });
  });
});

describe('clump palette', () => {
  it('is stable: the same (tube, id) always gets the same colour', () => {
    expect(paletteSRGB(3, 7)).toEqual(paletteSRGB(3, 7));
    expect(paletteIndex(0, PALETTE_SIZE)).toBe(paletteIndex(0, 0));
    expect(paletteIndex(2, 5)).toBe((5 + 5 * 2) % PALETTE_SIZE);
    // Golden values: a changed palette changes every saved screenshot.
    expect(PALETTE_SRGB.length).toBe(16);
    expect(PALETTE_SRGB[0].map((c) => Math.round(c * 255))).toEqual([226, 155, 90]); // hsl(29°, 70 %, 62 %)
  });

  it('neighbouring ids and neighbouring tubes differ', () => {
    for (let id = 0; id < 40; id++) {
      expect(paletteSRGB(0, id)).not.toEqual(paletteSRGB(0, id + 1));
      expect(paletteSRGB(id, 0)).not.toEqual(paletteSRGB(id + 1, 0));
    }
    expect(new Set(PALETTE_SRGB.map((c) => c.join())).size).toBe(16);
  });

  it('linear is the sRGB decode of the same entry', () => {
    expect(paletteLinear(1, 2)).toEqual(paletteSRGB(1, 2).map(srgbToLinear));
    expect(linearToSrgb(srgbToLinear(0.3))).toBeCloseTo(0.3, 6);
  });
});

describe('colour sources', () => {
  it('gradient: no per-strand colour', () => {
    expect(resolveStrandColors('gradient', buffers(), null)).toEqual({ source: 'gradient', rgb: null, note: null });
    expect(normalizeColorSource('sepia')).toBe('gradient');
    expect(defaultDisplay().colorSource).toBe('gradient');
  });

  it('mesh: the core\'s linear colours, encoded to sRGB; none (all white) falls back with a note', () => {
    const r = resolveStrandColors('mesh', buffers(), null);
    expect(r.source).toBe('mesh');
    near(r.rgb!, [1, 0, 0, linearToSrgb(0.5), linearToSrgb(0.5), linearToSrgb(0.5), 0, 0, 1]);
    expect(resolveStrandColors('mesh', buffers({ color: new Float32Array(9).fill(1) }), null)).toEqual({ source: 'gradient', rgb: null, note: NOTES.noMeshColors });
  });

  it('texture: sampled at each root UV; no texture or no UVs falls back with a note', () => {
    const r = resolveStrandColors('texture', buffers(), { image: quad(), flipV: true });
    expect(r.source).toBe('texture');
    near(r.rgb!, [1, 0, 0, 0, 1, 0, 0, 0, 1]);
    expect(resolveStrandColors('texture', buffers(), null).note).toBe(NOTES.noTexture);
    expect(resolveStrandColors('texture', buffers({ rootUV: new Float32Array(6) }), { image: quad(), flipV: true }).note).toBe(NOTES.noUVs);
  });

  it('clump: the palette over (tube, clump id); missing ids fall back', () => {
    const r = resolveStrandColors('clump', buffers(), null);
    near(r.rgb!, [...paletteSRGB(0, 0), ...paletteSRGB(0, 1), ...paletteSRGB(1, 0)]);
    const old = buffers();
    (old as Partial<StrandBuffers>).clump = undefined;
    expect(resolveStrandColors('clump', old, null).note).toBe(NOTES.noClumps);
  });

  it('per-point bytes: each point carries its strand\'s sRGB colour', () => {
    const rgb = new Float32Array([1, 0, 0, 0, 0.5, 0, 0, 0, 1]);
    const bytes = pointColorBytes(new Uint32Array([0, 2, 5, 7]), rgb);
    expect(bytes.length).toBe(7 * 4);
    const px = (p: number) => [...bytes.subarray(4 * p, 4 * p + 4)];
    expect([0, 1].map(px)).toEqual([[255, 0, 0, 255], [255, 0, 0, 255]]);
    expect([2, 3, 4].map(px)).toEqual([[0, 128, 0, 255], [0, 128, 0, 255], [0, 128, 0, 255]]);
    expect([5, 6].map(px)).toEqual([[0, 0, 255, 255], [0, 0, 255, 255]]);
    expect(pointColorBytes(new Uint32Array([0, 2, 5, 7]), rgb, bytes)).toBe(bytes); // refilled in place
  });

  it('the base-colour formula of each source', () => {
    const root = '#3b2314', tip = '#d9a066';
    const g = (t: number) => { const s = t * t * (3 - 2 * t); const c = new THREE.Color(root).lerp(new THREE.Color(tip), s); return [c.r, c.g, c.b]; };
    const Y = (c: string) => { const k = new THREE.Color(c); return 0.2126 * k.r + 0.7152 * k.g + 0.0722 * k.b; };
    // gradient: G(t), whatever the strand colour
    near(baseColor([0.2, 0.9, 0.1], 0.3, root, tip, colorShading('gradient', root, tip)), g(0.3));
    // mesh / texture: C · Y(G(t)) / max(Y(root), Y(tip))
    const mesh = colorShading('mesh', root, tip);
    expect(mesh).toMatchObject({ useStrandColor: 1, lumaOnly: 1, bTip: 1 });
    expect(mesh.bRoot).toBeCloseTo(Y(root) / Y(tip), 6);
    const lin = [0.2, 0.9, 0.1].map(srgbToLinear);
    for (const t of [0, 0.3, 1]) {
      const yG = 0.2126 * g(t)[0] + 0.7152 * g(t)[1] + 0.0722 * g(t)[2];
      near(baseColor([0.2, 0.9, 0.1], t, root, tip, mesh), lin.map((c) => c * yG / Y(tip)), 1e-5);
    }
    expect(colorShading('texture', root, tip)).toEqual(mesh);
    // clump: the palette colour, flat along the strand
    const clump = colorShading('clump', root, tip);
    near(baseColor(paletteSRGB(0, 3), 0, root, tip, clump), paletteLinear(0, 3));
    near(baseColor(paletteSRGB(0, 3), 1, root, tip, clump), paletteLinear(0, 3));
    // black root and tip: no division by zero
    expect(Number.isFinite(colorShading('mesh', '#000000', '#000000').bRoot)).toBe(true);
  });
});

describe('per-point colour attribute in the renderers', () => {
  it('fast: a normalized RGBA byte attribute over the bytes themselves, updated in place', () => {
    const b = buffers();
    const fast = createFastStrands(b);
    const bytes = pointColorBytes(b.offsets, resolveStrandColors('clump', b, null).rgb!);
    fast.setStrandColors(bytes);
    const attr = fast.geometry.getAttribute('strandColor') as THREE.BufferAttribute;
    expect(attr.array).toBe(bytes);
    expect([attr.itemSize, attr.normalized, attr.count]).toEqual([4, true, 7]);
    const version = attr.version;
    fast.setStrandColors(bytes);
    expect(fast.geometry.getAttribute('strandColor')).toBe(attr);
    expect(attr.version).toBe(version + 1);
    fast.setColors('#ff0000', '#0000ff', colorShading('clump', '#ff0000', '#0000ff'));
    expect(fast.material.uniforms.useStrandColor.value).toBe(1);
    expect(fast.material.uniforms.lumaOnly.value).toBe(1);
    fast.setColors('#ff0000', '#0000ff');
    expect(fast.material.uniforms.useStrandColor.value).toBe(0);
    expect(fast.material.vertexShader).toContain('attribute vec4 strandColor');
  });

  it('shaded: an instance attribute (segment j reads point j)', () => {
    const b = buffers();
    const shaded = createShadedStrands(b);
    const bytes = pointColorBytes(b.offsets, resolveStrandColors('mesh', b, null).rgb!);
    shaded.setStrandColors(bytes);
    const attr = shaded.geometry.getAttribute('strandColor') as THREE.InstancedBufferAttribute;
    expect(attr).toBeInstanceOf(THREE.InstancedBufferAttribute);
    expect(attr.array).toBe(bytes);
    expect(attr.meshPerAttribute).toBe(1);
    expect(shaded.material.fragmentShader).toContain('strandBaseColor(vT)');
  });

  it('HairView: colour source switches refill the same bytes; root/tip drags touch uniforms only', () => {
    const display: DisplaySettings = { ...defaultDisplay(), mode: 'fast' };
    const hair = new HairView(display);
    const notes: Array<string | null> = [];
    hair.onColorNote = (n) => notes.push(n);
    hair.setBuffers(buffers());
    const object = hair.group.children[0] as THREE.LineSegments;
    expect(object.geometry.getAttribute('strandColor')).toBeUndefined(); // gradient: nothing allocated
    display.colorSource = 'clump';
    hair.apply();
    const attr = object.geometry.getAttribute('strandColor') as THREE.BufferAttribute;
    expect([...attr.array.subarray(0, 3)]).toEqual(paletteSRGB(0, 0).map((c) => Math.round(c * 255)));
    display.colorSource = 'mesh';
    hair.apply();
    expect(object.geometry.getAttribute('strandColor')).toBe(attr);
    expect([...attr.array.subarray(0, 3)]).toEqual([255, 0, 0]);
    const version = attr.version;
    display.tipColor = '#ffffff';
    hair.apply();
    expect(attr.version).toBe(version);
    expect(hair.group.children[0]).toBe(object);
    display.colorSource = 'texture';
    hair.apply();
    expect(hair.shownColorSource).toBe('gradient');
    expect(notes).toEqual([NOTES.noTexture]);
    hair.setTexture({ image: quad(), flipV: true });
    expect(hair.shownColorSource).toBe('texture');
    expect(notes).toEqual([NOTES.noTexture, null]);
    expect([...attr.array.subarray(8, 11)]).toEqual([0, 255, 0]); // strand 1's first point (point 2)
    // Switching renderers hands the same bytes to the new one.
    display.mode = 'shaded';
    hair.apply();
    const mesh = hair.group.children[0] as THREE.Mesh;
    expect((mesh.geometry.getAttribute('strandColor') as THREE.BufferAttribute).array).toBe(attr.array);
  });
});
