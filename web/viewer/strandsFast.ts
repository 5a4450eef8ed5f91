// Fast strand display: every strand in ONE draw call, a LineSegments. With most strands on screen, the position
// and t attributes ARE buffers.positions and buffers.t (no copy, docs/method.md §11: copied once out of the heap,
// transferred once, used as-is) and only the segment index is built here; with few (display % below half), only
// the shown strands are gathered and uploaded. Colour is a root → tip gradient from t, optionally multiplied by a
// per-point colour attribute (strandColors.ts: the formulas, shared GLSL).
//
// Index order is by display-subset rank (displaySubset.ts): strands sorted by hash, so "display %" is a draw
// range over a prefix of the index (and of the gathered strands), not a rebuild.
import * as THREE from 'three';
import type { StrandBuffers } from '../core/session';
import { isPeriodicStrand } from '../io/strandData';
import { setBoxSphere } from './bounds';
import { prefixCount, rankByHash, strandHashes } from './displaySubset';
import {
  applyShading, colorShading, STRAND_COLOR_FRAGMENT, STRAND_COLOR_VERTEX, strandColorUniforms, type ColorShading,
} from './strandColors';

export interface FastStrands {
  object: THREE.LineSegments;
  /** The geometry on screen (replaced when display % needs other strands uploaded). */
  readonly geometry: THREE.BufferGeometry;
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
export interface FastIndex extends Partial<RankedIndex> {
  order: Uint32Array;
  /** The first ranked strands gathered, without colours. */
  prefix?: RankedPrefix;
}

/**
 * What createFastStrands builds before any GL object, as steps (HairView builds a big groom's between frames): the
 * rank order, and either the segment index over every point, when `percent` shows enough strands to draw the
 * buffers themselves, or the shown strands gathered with their room to grow (no colours: setStrandColors).
 */
export function* fastStrandsIndexSteps(buffers: StrandBuffers, hashes: Float32Array, percent = 100, rankOrder?: Uint32Array): Generator<void, FastIndex, void> {
  // A restyle keeps the strands (the pool hands back the same tube array): their rank order is the same.
  const order = rankOrder && rankOrder.length === hashes.length ? rankOrder : rankByHash(hashes);
  yield;
  const room = roomFor(percent >= 100 ? order.length : prefixCount(hashes, order, percent));
  if (room < PREFIX_SHARE * order.length) return { order, prefix: yield* gatherRankedPrefixSteps(buffers, order, room, null) };
  const { index, ends } = yield* rankedSegmentIndexSteps(buffers.offsets, order, buffers.flags);
  return { order, index, ends };
}

/** Strands gathered for `count` shown: room to grow by half before the next gather. */
export function roomFor(count: number): number {
  return Math.ceil(count * 1.5);
}

/**
 * Below this share of the strands on screen, the geometry holds only the shown strands (gathered in rank order);
 * at or above it, the buffers themselves with the ranked index (no copy).
 */
export const PREFIX_SHARE = 0.5;

/** The shown strands' points gathered in rank order: a prefix of the ranks is a prefix of the vertices. */
export interface RankedPrefix {
  positions: Float32Array;
  t: Float32Array;
  /** Per-point colour bytes (× 4) gathered the same way, when the buffers have them. */
  colors: Uint8Array | null;
  index: Uint32Array;
  /** Per rank k ≤ strands: the index count covering the first k ranked strands. */
  ends: Uint32Array;
  strands: number;
}

/** The per-point colour bytes (× 4) of the first `strands` ranked strands, in the order gatherRankedPrefix writes points. */
export function gatherRankedColors(offsets: Uint32Array, order: Uint32Array, strands: number, colors: Uint8Array): Uint8Array {
  let points = 0;
  for (let rank = 0; rank < strands; rank++) points += offsets[order[rank] + 1] - offsets[order[rank]];
  const out = new Uint8Array(points * 4);
  let at = 0;
  for (let rank = 0; rank < strands; rank++) {
    const s = order[rank], from = offsets[s], n = offsets[s + 1] - from;
    out.set(colors.subarray(4 * from, 4 * (from + n)), 4 * at);
    at += n;
  }
  return out;
}

/** The first `strands` ranked strands as their own vertex arrays and segment index (closing segments included). */
export function gatherRankedPrefix(
  buffers: Pick<StrandBuffers, 'positions' | 't' | 'offsets' | 'flags'>, order: Uint32Array, strands: number, colors: Uint8Array | null,
): RankedPrefix {
  const steps = gatherRankedPrefixSteps(buffers, order, strands, colors, Infinity);
  for (;;) {
    const step = steps.next();
    if (step.done) return step.value;
  }
}

/** Strands per step of gatherRankedPrefixSteps (a few ms). */
const GATHER_STEP = 4096;

/** gatherRankedPrefix as steps (a yield every `step` strands gathered), for building it between frames. */
export function* gatherRankedPrefixSteps(
  buffers: Pick<StrandBuffers, 'positions' | 't' | 'offsets' | 'flags'>, order: Uint32Array, strands: number, colors: Uint8Array | null,
  step = GATHER_STEP,
): Generator<void, RankedPrefix, void> {
  const { offsets, flags } = buffers;
  const closes = (s: number) => offsets[s + 1] - offsets[s] > 2 && isPeriodicStrand(flags, s);
  let points = 0, segments = 0;
  for (let rank = 0; rank < strands; rank++) {
    const s = order[rank], n = offsets[s + 1] - offsets[s];
    points += n;
    segments += Math.max(0, n - 1) + (closes(s) ? 1 : 0);
  }
  const positions = new Float32Array(points * 3), t = new Float32Array(points);
  const index = new Uint32Array(segments * 2), ends = new Uint32Array(strands + 1);
  let at = 0, k = 0;
  for (let rank = 0; rank < strands; rank++) {
    const s = order[rank], from = offsets[s], n = offsets[s + 1] - from;
    positions.set(buffers.positions.subarray(3 * from, 3 * (from + n)), 3 * at);
    t.set(buffers.t.subarray(from, from + n), at);
    for (let p = at; p + 1 < at + n; p++) { index[k++] = p; index[k++] = p + 1; }
    if (closes(s)) { index[k++] = at + n - 1; index[k++] = at; }
    at += n;
    ends[rank + 1] = k;
    if ((rank + 1) % step === 0 && rank + 1 < strands) yield;
  }
  return { positions, t, colors: colors ? gatherRankedColors(offsets, order, strands, colors) : null, index, ends, strands };
}

/** The fast renderer's material: a root → tip gradient from t, times the optional per-point colour (the GPU display path's lines use it too). */
export function fastStrandMaterial(): THREE.ShaderMaterial {
  return new THREE.ShaderMaterial({
    uniforms: {
      ...strandColorUniforms(),
      opacity: { value: 1 },
    },
    vertexShader,
    fragmentShader,
  });
}

/**
 * Fast strands over `buffers`. What the GPU gets depends on display %: at `percent` ≥ PREFIX_SHARE of the strands,
 * the buffers themselves and the ranked index (display % is then a draw range); below it, only the shown strands,
 * gathered in rank order with some room to grow. A restyle at 5 % display so uploads 5 % of the points, not all
 * (on a software renderer the uploads of a 7.7 M-point groom took 4 s of main thread). setPercent regathers only
 * when the shown strands outgrow the gathered ones or fall below a quarter of them.
 */
export function createFastStrands(buffers: StrandBuffers, hashes = strandHashes(buffers.tube), built?: FastIndex, percent = 100): FastStrands {
  const order = built?.order ?? rankByHash(hashes);
  const total = order.length;
  const material = fastStrandMaterial();
  let fullIndex: RankedIndex | null = built?.index && built.ends ? { index: built.index, ends: built.ends } : null;
  let colors: Uint8Array | null = null;
  /** What the geometry holds: every strand (the buffers themselves) or the first `capacity` ranked ones; −1: nothing yet. */
  let capacity = -1;
  let ends: Uint32Array = new Uint32Array(1);
  let geometry = new THREE.BufferGeometry();
  const object = new THREE.LineSegments(geometry, material);
  object.name = 'strands-fast';

  const build = (strands: number): void => {
    const next = new THREE.BufferGeometry();
    if (strands >= total) {
      fullIndex ??= buildRankedSegmentIndex(buffers.offsets, order, buffers.flags);
      next.setAttribute('position', new THREE.BufferAttribute(buffers.positions, 3));
      next.setAttribute('t', new THREE.BufferAttribute(buffers.t, 1));
      next.setIndex(new THREE.BufferAttribute(fullIndex.index, 1));
      if (colors) next.setAttribute('strandColor', new THREE.BufferAttribute(colors, 4, true));
      ends = fullIndex.ends;
      capacity = total;
    } else {
      // A prefix gathered ahead (between frames) serves when it holds these strands and no colours are wanted.
      const ahead = built?.prefix;
      const prefix = ahead && ahead.strands === strands && !colors ? ahead : gatherRankedPrefix(buffers, order, strands, colors);
      next.setAttribute('position', new THREE.BufferAttribute(prefix.positions, 3));
      next.setAttribute('t', new THREE.BufferAttribute(prefix.t, 1));
      next.setIndex(new THREE.BufferAttribute(prefix.index, 1));
      if (prefix.colors) next.setAttribute('strandColor', new THREE.BufferAttribute(prefix.colors, 4, true));
      ends = prefix.ends;
      capacity = strands;
    }
    // Culling and framing see the whole groom, whatever part of it is uploaded.
    setBoxSphere(next, buffers.positions);
    geometry.dispose();
    geometry = next;
    object.geometry = next;
  };
  const countAt = (p: number) => (p >= 100 ? total : prefixCount(hashes, order, p));
  const fit = (count: number): void => {
    if (count <= capacity && (capacity === total || count * 4 >= capacity)) return;
    const room = roomFor(count);
    build(room >= PREFIX_SHARE * total ? total : room);
  };
  fit(countAt(percent));

  return {
    object, material, hashes,
    get geometry() { return geometry; },
    setPercent(p: number) {
      const count = countAt(p);
      fit(count);
      geometry.setDrawRange(0, ends[Math.min(count, capacity)]);
    },
    setColors(root, tip, shading = colorShading('gradient', root, tip)) {
      applyShading(material.uniforms, root, tip, shading);
    },
    setStrandColors(bytes) {
      colors = bytes;
      if (capacity === total) {
        setPointColors(geometry, bytes, (array) => new THREE.BufferAttribute(array, 4, true));
      } else {
        const gathered = gatherRankedColors(buffers.offsets, order, capacity, bytes);
        setPointColors(geometry, gathered, (array) => new THREE.BufferAttribute(array, 4, true));
      }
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
