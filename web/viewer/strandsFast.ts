// Fast strand display: every strand in ONE draw call, a LineSegments over the core's own buffers. The position
// and t attributes ARE buffers.positions and buffers.t (no copy, METHOD §11: copied once out of the heap,
// transferred once, used as-is); only the segment index is built here. Colour is a root → tip gradient from t.
//
// Index order is by display-subset rank (displaySubset.ts): strands sorted by hash, so "display %" is a draw
// range over a prefix of the index, not a rebuild.
import * as THREE from 'three';
import type { StrandBuffers } from '../core/session';
import { prefixCount, rankByHash, strandHashes } from './displaySubset';

export interface FastStrands {
  object: THREE.LineSegments;
  geometry: THREE.BufferGeometry;
  material: THREE.ShaderMaterial;
  /** Per strand hash (shared with the shaded renderer). */
  hashes: Float32Array;
  setPercent(percent: number): void;
  setColors(root: THREE.ColorRepresentation, tip: THREE.ColorRepresentation): void;
  dispose(): void;
}

/** The segment index in rank order plus, per rank k, the index count covering the first k strands. */
export function buildRankedSegmentIndex(offsets: Uint32Array, order: Uint32Array): { index: Uint32Array; ends: Uint32Array } {
  const strands = offsets.length - 1;
  let total = 0;
  for (let s = 0; s < strands; s++) total += Math.max(0, offsets[s + 1] - offsets[s] - 1) * 2;
  const index = new Uint32Array(total);
  const ends = new Uint32Array(order.length + 1);
  let k = 0;
  for (let rank = 0; rank < order.length; rank++) {
    const s = order[rank];
    for (let p = offsets[s]; p + 1 < offsets[s + 1]; p++) {
      index[k++] = p;
      index[k++] = p + 1;
    }
    ends[rank + 1] = k;
  }
  return { index, ends };
}

const vertexShader = /* glsl */ `
attribute float t;
varying float vT;
void main() {
  vT = t;
  gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
}`;

const fragmentShader = /* glsl */ `
uniform vec3 rootColor;
uniform vec3 tipColor;
uniform float opacity;
varying float vT;
void main() {
  gl_FragColor = vec4(mix(rootColor, tipColor, smoothstep(0.0, 1.0, vT)), opacity);
  #include <colorspace_fragment>
}`;

export function createFastStrands(buffers: StrandBuffers, hashes = strandHashes(buffers.tube)): FastStrands {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(buffers.positions, 3));
  geometry.setAttribute('t', new THREE.BufferAttribute(buffers.t, 1));
  const order = rankByHash(hashes);
  const { index, ends } = buildRankedSegmentIndex(buffers.offsets, order);
  geometry.setIndex(new THREE.BufferAttribute(index, 1));
  geometry.computeBoundingSphere();

  const material = new THREE.ShaderMaterial({
    uniforms: {
      rootColor: { value: new THREE.Color('#3b2314') },
      tipColor: { value: new THREE.Color('#d9a066') },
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
    setColors(root, tip) {
      (material.uniforms.rootColor.value as THREE.Color).set(root);
      (material.uniforms.tipColor.value as THREE.Color).set(tip);
    },
    dispose() {
      geometry.dispose();
      material.dispose();
    },
  };
}
