// Per-strand colour for both strand renderers (Display → colour). What the shaders compute, in linear RGB, with
// s = smoothstep(0, 1, t) and G(t) = mix(root, tip, s) the root → tip gradient:
//
//   gradient   colour(t) = G(t)
//   mesh       colour(t) = C · Y(G(t)) / max(Y(root), Y(tip))     C = buffers.color (the core's linear mesh colour)
//   texture    the same, C = the texture's bilinear sample at the strand's root UV, decoded from sRGB
//   clump      colour(t) = P(tube, clump id)                      the stable palette (palette.ts), flat
//
// Y is the relative luminance 0.2126 R + 0.7152 G + 0.0722 B; since it is linear, Y(G(t)) = mix(Y(root), Y(tip), s),
// so mesh and texture colours keep the gradient's light-to-dark profile (a dark root, a bright tip) but none of its
// hue. The shaded renderer multiplies in its lighting as it does for the gradient.
//
// The per-strand colour travels as sRGB bytes, one RGBA quadruple per *point* (P × 4; both renderers read point j:
// the line vertex j, the ribbon segment j → j+1), decoded to linear in the vertex shader: bytes keep it at a
// quarter of a float attribute, and sRGB bytes keep dark hair free of banding. It is built once per (buffers,
// source, texture); the root/tip colours stay uniforms, so colour-picker drags rebuild nothing.
import * as THREE from 'three';
import type { StrandBuffers } from '../core/session';
import type { ColorSource } from './displayTypes';
import { sampleTextureColors, type TextureImage } from './textureColors';
import { linearToSrgb, paletteSRGB, srgbToLinear } from './palette';

export const COLOR_SOURCES: readonly ColorSource[] = ['gradient', 'mesh', 'texture', 'clump'];

/** A saved or automated setting is untrusted: anything unknown is the gradient. */
export function normalizeColorSource(value: unknown): ColorSource {
  return (COLOR_SOURCES as readonly unknown[]).includes(value) ? value as ColorSource : 'gradient';
}

export interface StrandTexture {
  image: TextureImage;
  /** true for v-up UVs (OBJ, PLY), false for glTF's v-down UVs (see sampleTextureColors). */
  flipV: boolean;
}

export interface ResolvedColors {
  /** The source shown: the requested one, or 'gradient' when it has nothing to show. */
  source: ColorSource;
  /** Per strand sRGB in [0, 1], S × 3; null for the gradient. */
  rgb: Float32Array | null;
  /** Why the requested source fell back to the gradient (for a message); null when it did not. */
  note: string | null;
}

export const NOTES = {
  noTexture: 'Colour by texture: no texture loaded. Drop a PNG, JPEG or WebP image (with the mesh or after it); showing the gradient.',
  noUVs: 'Colour by texture: this mesh has no UVs (every root UV is 0, 0), so the texture cannot be sampled; showing the gradient.',
  noMeshColors: 'Colour by mesh: this mesh has no vertex colours; showing the gradient.',
  noClumps: 'Colour by clump: these strands carry no clump ids; showing the gradient.',
} as const;

function strandCount(buffers: StrandBuffers): number {
  return Math.max(0, buffers.offsets.length - 1);
}

function fallback(note: string): ResolvedColors {
  return { source: 'gradient', rgb: null, note };
}

/** The per-strand colours of `requested` for these buffers (pure; O(S)). */
export function resolveStrandColors(requested: ColorSource, buffers: StrandBuffers, texture: StrandTexture | null): ResolvedColors {
  const strands = strandCount(buffers);
  switch (normalizeColorSource(requested)) {
    case 'gradient':
      return { source: 'gradient', rgb: null, note: null };
    case 'mesh': {
      const color = buffers.color;
      // The core writes (1, 1, 1) for every strand of a mesh without colours (strands.h).
      if (!color || color.length < strands * 3 || color.subarray(0, strands * 3).every((c) => c === 1)) return fallback(NOTES.noMeshColors);
      const rgb = new Float32Array(strands * 3);
      for (let i = 0; i < rgb.length; i++) rgb[i] = linearToSrgb(color[i]);
      return { source: 'mesh', rgb, note: null };
    }
    case 'texture': {
      if (!texture) return fallback(NOTES.noTexture);
      const uv = buffers.rootUV;
      // The core writes (0, 0) for every strand of a mesh without UVs.
      if (!uv || uv.length < strands * 2 || uv.subarray(0, strands * 2).every((c) => c === 0)) return fallback(NOTES.noUVs);
      return { source: 'texture', rgb: sampleTextureColors(texture.image, uv.subarray(0, strands * 2), 'repeat', texture.flipV), note: null };
    }
    case 'clump': {
      const clump = buffers.clump;
      if (!clump || clump.length < strands) return fallback(NOTES.noClumps);
      const rgb = new Float32Array(strands * 3);
      for (let s = 0; s < strands; s++) rgb.set(paletteSRGB(buffers.tube[s] ?? 0, clump[s]), 3 * s);
      return { source: 'clump', rgb, note: null };
    }
  }
}

/** Per point: its strand's colour as sRGB bytes (RGBA, A = 255). Reuses `out` when it has the right length. */
export function pointColorBytes(offsets: Uint32Array, rgb: Float32Array, out?: Uint8Array): Uint8Array {
  const points = offsets.length > 0 ? offsets[offsets.length - 1] : 0;
  const bytes = out && out.length === points * 4 ? out : new Uint8Array(points * 4);
  for (let s = 0; s + 1 < offsets.length; s++) {
    const r = Math.round(Math.min(1, Math.max(0, rgb[3 * s])) * 255);
    const g = Math.round(Math.min(1, Math.max(0, rgb[3 * s + 1])) * 255);
    const b = Math.round(Math.min(1, Math.max(0, rgb[3 * s + 2])) * 255);
    for (let p = offsets[s]; p < offsets[s + 1]; p++) {
      bytes[4 * p] = r; bytes[4 * p + 1] = g; bytes[4 * p + 2] = b; bytes[4 * p + 3] = 255;
    }
  }
  return bytes;
}

/** The shader uniforms that pick the formula above. */
export interface ColorShading {
  /** 1: multiply the per-point colour in; 0: ignore it (the gradient, or no attribute yet). */
  useStrandColor: number;
  /** 1: take only the gradient's brightness; 0: its colour. */
  lumaOnly: number;
  /** Brightness at the root and at the tip (mixed by s like the gradient). */
  bRoot: number;
  bTip: number;
}

const luminance = (c: THREE.Color): number => 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;

export function colorShading(source: ColorSource, root: THREE.ColorRepresentation, tip: THREE.ColorRepresentation): ColorShading {
  if (source === 'gradient') return { useStrandColor: 0, lumaOnly: 0, bRoot: 1, bTip: 1 };
  if (source === 'clump') return { useStrandColor: 1, lumaOnly: 1, bRoot: 1, bTip: 1 };
  const yRoot = luminance(new THREE.Color(root)), yTip = luminance(new THREE.Color(tip));
  const peak = Math.max(yRoot, yTip, 1e-6);
  return { useStrandColor: 1, lumaOnly: 1, bRoot: yRoot / peak, bTip: yTip / peak };
}

const smoothstep01 = (t: number): number => { const x = Math.min(1, Math.max(0, t)); return x * x * (3 - 2 * x); };

/**
 * The shaders' base colour (before lighting) for a strand of sRGB colour `srgb` at t, in linear RGB: the
 * reference the GLSL in strandsFast.ts / strandsShaded.ts follows, and what the tests check.
 */
export function baseColor(srgb: readonly number[], t: number, root: THREE.ColorRepresentation, tip: THREE.ColorRepresentation, shading: ColorShading): [number, number, number] {
  const s = smoothstep01(t);
  const g = new THREE.Color(root).lerp(new THREE.Color(tip), s);
  const b = shading.bRoot + (shading.bTip - shading.bRoot) * s;
  const out: [number, number, number] = [0, 0, 0];
  const grad = [g.r, g.g, g.b];
  for (let c = 0; c < 3; c++) {
    const tint = shading.useStrandColor > 0.5 ? srgbToLinear(srgb[c]) : 1;
    out[c] = tint * (shading.lumaOnly > 0.5 ? b : grad[c]);
  }
  return out;
}

/** GLSL shared by both strand vertex shaders: the per-point colour attribute decoded to linear. */
export const STRAND_COLOR_VERTEX = /* glsl */ `
attribute vec4 strandColor;
uniform float useStrandColor;
varying vec3 vTint;
vec3 strandSrgbToLinear(vec3 c) {
  return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(0.04045, c));
}
void strandColorVertex() {
  vTint = useStrandColor > 0.5 ? strandSrgbToLinear(strandColor.rgb) : vec3(1.0);
}`;

/** GLSL shared by both fragment shaders: the base colour of the formula above at s = smoothstep(t). */
export const STRAND_COLOR_FRAGMENT = /* glsl */ `
uniform vec3 rootColor;
uniform vec3 tipColor;
uniform float lumaOnly;
uniform float bRoot;
uniform float bTip;
varying vec3 vTint;
vec3 strandBaseColor(float t) {
  float s = smoothstep(0.0, 1.0, t);
  vec3 gradient = mix(rootColor, tipColor, s);
  return vTint * mix(gradient, vec3(mix(bRoot, bTip, s)), lumaOnly);
}`;

/** Uniforms for a strand material (values set by applyShading). */
export function strandColorUniforms(): Record<string, THREE.IUniform> {
  return {
    rootColor: { value: new THREE.Color('#3b2314') },
    tipColor: { value: new THREE.Color('#d9a066') },
    useStrandColor: { value: 0 },
    lumaOnly: { value: 0 },
    bRoot: { value: 1 },
    bTip: { value: 1 },
  };
}

export function applyShading(uniforms: Record<string, THREE.IUniform>, root: THREE.ColorRepresentation, tip: THREE.ColorRepresentation, shading: ColorShading): void {
  (uniforms.rootColor.value as THREE.Color).set(root);
  (uniforms.tipColor.value as THREE.Color).set(tip);
  uniforms.useStrandColor.value = shading.useStrandColor;
  uniforms.lumaOnly.value = shading.lumaOnly;
  uniforms.bRoot.value = shading.bRoot;
  uniforms.bTip.value = shading.bTip;
}
