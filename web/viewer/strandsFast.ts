// Fast strand display: every strand in ONE draw call, a LineSegments over the core's own buffers. The position
// and t attributes ARE buffers.positions and buffers.t (no copy, docs/method.md §11: copied once out of the heap,
// transferred once, used as-is); only the segment index is built here. Colour is a root → tip gradient from t,
// optionally multiplied by a per-point colour attribute (strandColors.ts: the formulas, shared GLSL).
//
// Index order is by display-subset rank (displaySubset.ts): strands sorted by hash, so "display %" is a draw
// range over a prefix of the index, not a rebuild.
import * as THREE from 'three';
import type { StrandBuffers } from '../core/session';
import { isPeriodicStrand } from '../io/strandData';
import { setBoundingSphere } from './bounds';
import { prefixCount, rankByHash, strandHashes } from './displaySubset';
import {
  applyShading, colorShading, STRAND_COLOR_FRAGMENT, STRAND_COLOR_VERTEX, strandColorUniforms, type ColorShading,
} from './strandColors';

export interface FastStrands {
  object: THREE.LineSegments;
  geometry: THREE.BufferGeometry;
  material: THREE.ShaderMaterial;
  /** Per strand hash (shared with the shaded renderer). */
  hashes: Float32Array;
  setPercent(percent: number): void;
  /** Root/tip colours and the colour formula (default: the plain gradient). */
  setColors(root: THREE.ColorRepresentation, tip: THREE.ColorRepresentation, shading?: ColorShading): void;
  /** Per-point sRGB bytes (P × 4, strandColors.pointColorBytes); pass the same array again after editing it. */
  setStrandColors(bytes: Uint8Array): void;
  dispose(): void;
}

/**
 * The segment index in rank order plus, per rank k, the index count covering the first k strands. A closed strand
 * (STRAND_PERIODIC in `flags`) gets its closing segment, last point → first.
 */
export function buildRankedSegmentIndex(
  offsets: Uint32Array,
  order: Uint32Array,
  flags?: Uint32Array,
): RankedIndex {
  const steps = rankedSegmentIndexSteps(offsets, order, flags);
  for (;;) {
    const step = steps.next();
    if (step.done) return step.value;
  }
}

export interface RankedIndex {
  index: Uint32Array;
  ends: Uint32Array;
}

/** Strands per step of rankedSegmentIndexSteps (a few ms of work). */
const INDEX_STEP = 16384;

/** buildRankedSegmentIndex as steps (a yield every INDEX_STEP strands), for building it between frames. */
export function* rankedSegmentIndexSteps(
  offsets: Uint32Array,
  order: Uint32Array,
  flags?: Uint32Array,
): Generator<void, RankedIndex, void> {
  const strands = offsets.length - 1;
  const closes = (s: number) => offsets[s + 1] - offsets[s] > 2 && isPeriodicStrand(flags, s);
  let total = 0;
  for (let s = 0; s < strands; s++) total += (Math.max(0, offsets[s + 1] - offsets[s] - 1) + (closes(s) ? 1 : 0)) * 2;
  const index = new Uint32Array(total);
  const ends = new Uint32Array(order.length + 1);
  let k = 0;
  for (let rank = 0; rank < order.length; rank++) {
    const s = order[rank];
    for (let p = offsets[s]; p + 1 < offsets[s + 1]; p++) {
      index[k++] = p;
      index[k++] = p + 1;
    }
    if (closes(s)) {
      index[k++] = offsets[s + 1] - 1;
      index[k++] = offsets[s];
    }
    ends[rank + 1] = k;
    if ((rank + 1) % INDEX_STEP === 0) yield;
  }
  return { index, ends };
}

const vertexShader = /* glsl */ `
attribute float t;
varying float vT;
${STRAND_COLOR_VERTEX}
void main() {
  vT = t;
  strandColorVertex();
  gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
}`;

const fragmentShader = /* glsl */ `
uniform float opacity;
varying float vT;
${STRAND_COLOR_FRAGMENT}
void main() {
  gl_FragColor = vec4(strandBaseColor(vT), opacity);
  #include <colorspace_fragment>
}`;

/** The rank order and segment index of fast strands, built ahead (fastStrandsIndexSteps) or by createFastStrands. */
export interface FastIndex extends RankedIndex {
  order: Uint32Array;
}

/** What createFastStrands builds before any GL object, as steps (HairView builds a big groom's between frames). */
export function* fastStrandsIndexSteps(buffers: StrandBuffers, hashes: Float32Array): Generator<void, FastIndex, void> {
  const order = rankByHash(hashes);
  yield;
  const { index, ends } = yield* rankedSegmentIndexSteps(buffers.offsets, order, buffers.flags);
  return { order, index, ends };
}

export function createFastStrands(buffers: StrandBuffers, hashes = strandHashes(buffers.tube), built?: FastIndex): FastStrands {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(buffers.positions, 3));
  geometry.setAttribute('t', new THREE.BufferAttribute(buffers.t, 1));
  const order = built?.order ?? rankByHash(hashes);
  const { index, ends } = built ?? buildRankedSegmentIndex(buffers.offsets, order, buffers.flags);
  geometry.setIndex(new THREE.BufferAttribute(index, 1));
  setBoundingSphere(geometry, buffers.positions);

  const material = new THREE.ShaderMaterial({
    uniforms: {
      ...strandColorUniforms(),
      opacity: { value: 1 },
    },
    vertexShader,
    fragmentShader,
  });
  const object = new THREE.LineSegments(geometry, material);
  object.name = 'strands-fast';

  return {
    object, geometry, material, hashes,
    setPercent(percent: number) {
      const count = percent >= 100 ? order.length : prefixCount(hashes, order, percent);
      geometry.setDrawRange(0, ends[count]);
    },
    setColors(root, tip, shading = colorShading('gradient', root, tip)) {
      applyShading(material.uniforms, root, tip, shading);
    },
    setStrandColors(bytes) {
      setPointColors(geometry, bytes, (array) => new THREE.BufferAttribute(array, 4, true));
    },
    dispose() {
      geometry.dispose();
      material.dispose();
    },
  };
}

/**
 * Put per-point colour bytes on a geometry: upload in place when the attribute already holds (or can hold) them,
 * else add it once. Replacing an attribute would leave its GL buffer behind, and the length never changes for
 * one renderer (it is P × 4 of the buffers it was built for).
 */
export function setPointColors(
  geometry: THREE.BufferGeometry,
  bytes: Uint8Array,
  make: (array: Uint8Array) => THREE.BufferAttribute,
): void {
  const current = geometry.getAttribute('strandColor') as THREE.BufferAttribute | undefined;
  if (current && current.array.length === bytes.length) {
    if (current.array !== bytes) (current.array as Uint8Array).set(bytes);
    current.needsUpdate = true;
    return;
  }
  if (current) geometry.deleteAttribute('strandColor');
  geometry.setAttribute('strandColor', make(bytes));
}
