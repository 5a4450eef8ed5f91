// Shaded strand display: camera-facing ribbons, all strands in ONE draw call. Each segment (point j → j+1) is an
// instance of a 4-vertex quad; the vertex shader expands it sideways, perpendicular to both the segment and the
// view direction, by the per-point width (world units, never thinner than `minPixels`), and shades it with a
// Kajiya–Kay highlight from the tangent (Kajiya & Kay 1989).
//
// No copy of the strand buffers: the instance attributes are interleaved views over buffers.positions, buffers.t
// and buffers.width themselves (start = element j, end = element j + 1 of the same array). The only array built
// here is one float per segment: the strand's display hash (displaySubset.ts), or 2 for the segment that would
// join the last point of one strand to the root of the next (never drawn). "Display %" is a uniform. An optional
// per-point colour (strandColors.ts) is an instance attribute too: segment j takes point j's colour.
// Closed strands (STRAND_PERIODIC, a ring tube) need one more segment each, last point → first, which no view
// of the buffers can express: those few instances get their own small arrays, in a child mesh with the same
// material (closingSegments).
import * as THREE from 'three';
import type { StrandBuffers } from '../core/session';
import { isPeriodicStrand } from '../io/strandData';
import { strandHashes } from './displaySubset';
import {
  applyShading, colorShading, STRAND_COLOR_FRAGMENT, STRAND_COLOR_VERTEX, strandColorUniforms, type ColorShading,
} from './strandColors';
import { setPointColors } from './strandsFast';

export interface ShadedStrands {
  object: THREE.Mesh;
  geometry: THREE.InstancedBufferGeometry;
  material: THREE.ShaderMaterial;
  setPercent(percent: number): void;
  /** Root/tip colours and the colour formula (default: the plain gradient). */
  setColors(root: THREE.ColorRepresentation, tip: THREE.ColorRepresentation, shading?: ColorShading): void;
  /** Per-point sRGB bytes (P × 4, strandColors.pointColorBytes); pass the same array again after editing it. */
  setStrandColors(bytes: Uint8Array): void;
  setWidth(scale: number, minPixels: number): void;
  setViewport(heightPx: number): void;
  dispose(): void;
}

/** Per segment j (points j, j+1): the strand's hash, or 2 where j is a strand's last point. */
export function segmentHashes(offsets: Uint32Array, hashes: Float32Array): Float32Array {
  const points = offsets.length > 0 ? offsets[offsets.length - 1] : 0;
  const out = new Float32Array(Math.max(0, points - 1)).fill(2);
  for (let s = 0; s + 1 < offsets.length; s++) {
    for (let p = offsets[s]; p + 1 < offsets[s + 1]; p++) out[p] = hashes[s];
  }
  return out;
}

/** The closing segments of the closed strands: per segment the strand, its last point and its first point. */
export function closingSegments(offsets: Uint32Array, flags: Uint32Array | undefined): { strand: Uint32Array; last: Uint32Array; first: Uint32Array } {
  const strands: number[] = [];
  for (let s = 0; s + 1 < offsets.length; s++) if (offsets[s + 1] - offsets[s] > 2 && isPeriodicStrand(flags, s)) strands.push(s);
  const strand = Uint32Array.from(strands);
  return { strand, last: strand.map((s) => offsets[s + 1] - 1), first: strand.map((s) => offsets[s]) };
}

function closingGeometry(buffers: StrandBuffers, hashes: Float32Array, quad: THREE.InstancedBufferGeometry) {
  const { strand, last, first } = closingSegments(buffers.offsets, buffers.flags);
  if (strand.length === 0) return null;
  const geometry = new THREE.InstancedBufferGeometry();
  geometry.setAttribute('position', quad.getAttribute('position'));
  geometry.setIndex(quad.getIndex());
  const gather = (src: Float32Array, at: Uint32Array, size: number) => {
    const out = new Float32Array(at.length * size);
    at.forEach((p, i) => out.set(src.subarray(p * size, p * size + size), i * size));
    return new THREE.InstancedBufferAttribute(out, size);
  };
  geometry.setAttribute('aStart', gather(buffers.positions, last, 3));
  geometry.setAttribute('aEnd', gather(buffers.positions, first, 3));
  geometry.setAttribute('tStart', gather(buffers.t, last, 1));
  geometry.setAttribute('tEnd', gather(buffers.t, last, 1)); // the tip colour on, not back to the root's
  geometry.setAttribute('wStart', gather(buffers.width, last, 1));
  geometry.setAttribute('wEnd', gather(buffers.width, first, 1));
  geometry.setAttribute('segHash', new THREE.InstancedBufferAttribute(Float32Array.from(strand, (s) => hashes[s]), 1));
  geometry.instanceCount = strand.length;
  return { geometry, last };
}

const vertexShader = /* glsl */ `
attribute vec3 aStart;
attribute vec3 aEnd;
attribute float tStart;
attribute float tEnd;
attribute float wStart;
attribute float wEnd;
attribute float segHash;
uniform float percent;
uniform float widthScale;
uniform float minPixels;
uniform float viewportHeight;
varying float vT;
varying vec3 vTangent;
varying vec3 vWorld;
varying float vHash;
varying float vSide;
varying float vCoverage;
${STRAND_COLOR_VERTEX}
void main() {
  if (segHash >= percent) { gl_Position = vec4(2.0, 2.0, 2.0, 1.0); return; }
  float e = position.x;      // 0 at the segment start, 1 at its end
  float side = position.y;   // -1 or +1
  vec3 a = (modelMatrix * vec4(aStart, 1.0)).xyz;
  vec3 b = (modelMatrix * vec4(aEnd, 1.0)).xyz;
  vec3 p = mix(a, b, e);
  vec3 tangent = b - a;
  float len = length(tangent);
  tangent = len > 0.0 ? tangent / len : vec3(0.0, 1.0, 0.0);
  vec3 toEye = normalize(cameraPosition - p);
  vec3 across = cross(tangent, toEye);
  float al = length(across);
  across = al > 1e-6 ? across / al : normalize(cross(tangent, vec3(0.0, 0.0, 1.0) + 1e-3));
  float width = mix(wStart, wEnd, e) * widthScale;
  // World size of one pixel at this depth (perspective: 2 w / (P11 · H); orthographic: 2 / (P11 · H)).
  vec4 clip = projectionMatrix * viewMatrix * vec4(p, 1.0);
  float w = projectionMatrix[2][3] != 0.0 ? clip.w : 1.0;
  float pixel = 2.0 * w / (projectionMatrix[1][1] * viewportHeight);
  float minWidth = minPixels * pixel;
  vCoverage = clamp(width / max(minWidth, 1e-12), 0.25, 1.0); // sub-pixel hairs fade instead of flickering
  width = max(width, minWidth);
  p += across * side * 0.5 * width;
  vT = mix(tStart, tEnd, e);
  vTangent = tangent;
  vWorld = p;
  vHash = segHash;
  vSide = side;
  strandColorVertex();
  gl_Position = projectionMatrix * viewMatrix * vec4(p, 1.0);
}`;

const fragmentShader = /* glsl */ `
${STRAND_COLOR_FRAGMENT}
uniform vec3 specColor;
uniform vec3 keyDir;
uniform vec3 fillDir;
uniform vec3 keyColor;
uniform vec3 fillColor;
uniform vec3 ambient;
varying float vT;
varying vec3 vTangent;
varying vec3 vWorld;
varying float vHash;
varying float vSide;
varying float vCoverage;

// Kajiya–Kay: diffuse ∝ sin(T, L), specular ∝ sin(T, H)^p.
vec3 kk(vec3 T, vec3 L, vec3 V, vec3 lightColor, vec3 base) {
  float tl = dot(T, L);
  float diffuse = sqrt(max(0.0, 1.0 - tl * tl));
  vec3 H = normalize(L + V);
  float th = dot(T, H);
  float spec = pow(sqrt(max(0.0, 1.0 - th * th)), 80.0);
  float spec2 = pow(sqrt(max(0.0, 1.0 - th * th)), 12.0);  // broad secondary lobe tinted by the hair colour
  return lightColor * (base * (0.25 + 0.75 * diffuse) + specColor * spec * 0.5 + base * spec2 * 0.35);
}

void main() {
  vec3 T = normalize(vTangent);
  vec3 V = normalize(cameraPosition - vWorld);
  float variation = 0.82 + 0.36 * fract(vHash * 7919.0);
  vec3 base = strandBaseColor(vT) * variation;
  float occlusion = mix(0.45, 1.0, smoothstep(0.0, 0.6, vT));
  vec3 color = base * ambient + kk(T, normalize(keyDir), V, keyColor, base) + kk(T, normalize(fillDir), V, fillColor, base) * 0.6;
  color *= occlusion;
  // soft edges across the ribbon read as a round fibre
  float across = 1.0 - vSide * vSide * 0.35;
  gl_FragColor = vec4(color * across, vCoverage);
  #include <colorspace_fragment>
}`;

export function createShadedStrands(buffers: StrandBuffers, hashes = strandHashes(buffers.tube)): ShadedStrands {
  const points = buffers.positions.length / 3;
  const segments = Math.max(0, points - 1);
  const geometry = new THREE.InstancedBufferGeometry();
  // The quad: x = position along the segment (0/1), y = side (-1/+1).
  geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array([0, -1, 0, 0, 1, 0, 1, -1, 0, 1, 1, 0]), 3));
  geometry.setIndex([0, 2, 1, 1, 2, 3]);

  const pos = new THREE.InstancedInterleavedBuffer(buffers.positions, 3, 1);
  geometry.setAttribute('aStart', new THREE.InterleavedBufferAttribute(pos, 3, 0));
  geometry.setAttribute('aEnd', new THREE.InterleavedBufferAttribute(pos, 3, 3));
  const t = new THREE.InstancedInterleavedBuffer(buffers.t, 1, 1);
  geometry.setAttribute('tStart', new THREE.InterleavedBufferAttribute(t, 1, 0));
  geometry.setAttribute('tEnd', new THREE.InterleavedBufferAttribute(t, 1, 1));
  const width = new THREE.InstancedInterleavedBuffer(buffers.width, 1, 1);
  geometry.setAttribute('wStart', new THREE.InterleavedBufferAttribute(width, 1, 0));
  geometry.setAttribute('wEnd', new THREE.InterleavedBufferAttribute(width, 1, 1));
  geometry.setAttribute('segHash', new THREE.InstancedBufferAttribute(segmentHashes(buffers.offsets, hashes), 1));
  geometry.instanceCount = segments;

  const material = new THREE.ShaderMaterial({
    uniforms: {
      percent: { value: 1 },
      widthScale: { value: 1 },
      minPixels: { value: 1 },
      viewportHeight: { value: 800 },
      ...strandColorUniforms(),
      specColor: { value: new THREE.Color('#fff1dc') },
      keyDir: { value: new THREE.Vector3(0.6, 0.8, 0.5).normalize() },
      fillDir: { value: new THREE.Vector3(-0.7, 0.2, -0.4).normalize() },
      keyColor: { value: new THREE.Color(1.0, 0.97, 0.92) },
      fillColor: { value: new THREE.Color(0.55, 0.62, 0.75) },
      ambient: { value: new THREE.Color(0.18, 0.18, 0.2) },
    },
    vertexShader,
    fragmentShader,
    side: THREE.DoubleSide,
    transparent: false,
    alphaToCoverage: true, // with MSAA, sub-pixel hairs thin out instead of aliasing
  });
  const object = new THREE.Mesh(geometry, material);
  object.name = 'strands-shaded';
  object.frustumCulled = false; // the quad attribute says nothing about where the strands are
  const closing = closingGeometry(buffers, hashes, geometry);
  if (closing) {
    const child = new THREE.Mesh(closing.geometry, material);
    child.name = 'strands-shaded-closing';
    child.frustumCulled = false;
    object.add(child);
  }

  return {
    object, geometry, material,
    setPercent(percent: number) {
      material.uniforms.percent.value = percent >= 100 ? 1.5 : percent / 100;
    },
    setColors(root, tip, shading = colorShading('gradient', root, tip)) {
      applyShading(material.uniforms, root, tip, shading);
    },
    setStrandColors(bytes) {
      // One colour per point, read per instance (segment j → point j); the last point's entry is never read.
      setPointColors(geometry, bytes, (array) => new THREE.InstancedBufferAttribute(array, 4, true, 1));
      if (closing) {
        const own = new Uint8Array(closing.last.length * 4);
        closing.last.forEach((p, i) => own.set(bytes.subarray(4 * p, 4 * p + 4), 4 * i));
        setPointColors(closing.geometry, own, (array) => new THREE.InstancedBufferAttribute(array, 4, true, 1));
      }
    },
    setWidth(scale: number, minPixels: number) {
      material.uniforms.widthScale.value = scale;
      material.uniforms.minPixels.value = minPixels;
    },
    setViewport(heightPx: number) {
      material.uniforms.viewportHeight.value = Math.max(1, heightPx);
    },
    dispose() {
      geometry.dispose();
      closing?.geometry.dispose();
      material.dispose();
    },
  };
}
