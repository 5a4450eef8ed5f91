// The display path of docs/method.md §12d (issue 13): the strands on screen expanded on the GPU from their
// descriptions (web/core/expansion.ts), straight into the WebGL buffer the lines draw from. Nothing is read back:
// a restyle moves descriptions (a few MB) instead of points (94 MB at 240,000 strands), and the points the lines
// show are computed where they are drawn.
//
// Only the strands shown are expanded (the display subset, displaySubset.ts, in rank order, with room to grow as
// the fast renderer gathers them), each vertex told which set and which point of it it is (`ref`) and its t (the
// buffers' t of the strand, which a style change leaves alone: t is the arc length of the unstyled strand).
// The one exception: a strand that was a stray changing length in the style on screen has a stray's t there;
// its vertices sum the arc length of its base points in the shader (the `ref` flag) to get the plain t back.
//
// Layout, all sets of the groom in one draw: a vec4 data texture (the phase table first, then per set its
// pieces, ring strands, axis, ramp tables, clump centres, frame, per-point frizz terms and explicit points), a
// record texture (two RGBA32UI texels a strand, all sets' strands in the buffers' order) and a header texture
// (four texels a set: its P, flags, strength, record base, fade and section offsets). GPU_TEXTURE_WIDTH texels a row.
import { EXPANSION_RECORD_WORDS, EXPANSION_TABLE_STEPS, SOURCE_EXPLICIT, phaseTable, type TubeExpansion } from '../core/expansion';

export const GPU_TEXTURE_WIDTH = 4096;
const PHASES = 1024;
const HEADER_TEXELS = 4;
/** The ref flag: this vertex's t is summed from its strand's base points, not taken from tIn. */
export const REF_SUM_T = 0x80000000;

/** Every description of the groom packed for the shader (packDisplaySets). */
export interface DisplayPack {
  /** RGBA texels, GPU_TEXTURE_WIDTH a row. */
  data: Float32Array;
  dataRows: number;
  /** Two RGBA32UI texels a strand, over every set in order. */
  records: Uint32Array;
  recordRows: number;
  /** HEADER_TEXELS RGBA32UI texels a set. */
  headers: Uint32Array;
  headerRows: number;
  /** Per set its first strand in `records` (and in the buffers), then the total. */
  strandStart: Uint32Array;
  /** Per set its points per strand. */
  points: Uint32Array;
  /** The bytes uploaded. */
  bytes: number;
}

function rowsFor(texels: number): number {
  return Math.max(1, Math.ceil(texels / GPU_TEXTURE_WIDTH));
}

/** The texels a set takes in the data texture. */
function setTexels(e: TubeExpansion): number {
  const P = e.points;
  return e.pieceCount + e.ringStrands.length / 3 + e.axis.length / 3 + (EXPANSION_TABLE_STEPS + 1) +
    e.centres.length / 3 + 2 * P + 2 * P + e.explicitStrands.length * P;
}

/** Per set its first strand in the buffers' order, then the total (DisplayPack.strandStart without packing). */
export function setStrandStarts(sets: readonly TubeExpansion[]): Uint32Array {
  const out = new Uint32Array(sets.length + 1);
  sets.forEach((e, k) => { out[k + 1] = out[k] + e.strands; });
  return out;
}

/** Pack the groom's descriptions, in the buffers' strand order, into the three textures' contents. */
export function packDisplaySets(sets: readonly TubeExpansion[]): DisplayPack {
  return runSteps(packDisplaySetsSteps(sets));
}

/** Run a steps generator to its end in one go. */
export function runSteps<T>(steps: Generator<void, T, void>): T {
  for (;;) {
    const step = steps.next();
    if (step.done) return step.value;
  }
}

/** packDisplaySets as steps (a yield after each set), for packing between frames. */
export function* packDisplaySetsSteps(sets: readonly TubeExpansion[]): Generator<void, DisplayPack, void> {
  let texels = PHASES;
  let strands = 0;
  for (const e of sets) {
    texels += setTexels(e);
    strands += e.strands;
  }
  const dataRows = rowsFor(texels);
  const recordRows = rowsFor(2 * strands);
  const headerRows = rowsFor(HEADER_TEXELS * sets.length);
  const data = new Float32Array(dataRows * GPU_TEXTURE_WIDTH * 4);
  const records = new Uint32Array(recordRows * GPU_TEXTURE_WIDTH * 4);
  const headers = new Uint32Array(headerRows * GPU_TEXTURE_WIDTH * 4);
  const strandStart = new Uint32Array(sets.length + 1);
  const points = new Uint32Array(sets.length);
  const phases = phaseTable();
  for (let j = 0; j < PHASES; j++) {
    data[4 * j] = phases[2 * j];
    data[4 * j + 1] = phases[2 * j + 1];
  }
  let at = PHASES;  // next free texel
  let strandAt = 0;
  const floatBits = new Float32Array(1);
  const bitsOf = (x: number) => { floatBits[0] = x; return new Uint32Array(floatBits.buffer)[0]; };
  // Copy vec3s (a Float32Array of xyz triples) into texels from `at`.
  const vec3s = (src: Float32Array): number => {
    const first = at;
    for (let k = 0; k < src.length / 3; k++) {
      data[4 * at] = src[3 * k];
      data[4 * at + 1] = src[3 * k + 1];
      data[4 * at + 2] = src[3 * k + 2];
      at++;
    }
    return first;
  };
  const packSet = (e: TubeExpansion, setIndex: number): boolean => {
    const P = e.points;
    strandStart[setIndex] = strandAt;
    points[setIndex] = P;
    // Pieces: (n, first ring texel, first axis texel); their ring strands and axes follow.
    const oPieces = at;
    at += e.pieceCount;
    const ringFirst = vec3s(e.ringStrands);
    const axisFirst = vec3s(e.axis);
    for (let k = 0; k < e.pieceCount; k++) {
      data[4 * (oPieces + k)] = e.pieces[3 * k];
      data[4 * (oPieces + k) + 1] = ringFirst + e.pieces[3 * k + 1] / 3;
      data[4 * (oPieces + k) + 2] = axisFirst + e.pieces[3 * k + 2] / 3;
    }
    // Ramp tables over t: (width, pull profile, frizz profile).
    const oTables = at;
    for (let j = 0; j <= EXPANSION_TABLE_STEPS; j++, at++) {
      data[4 * at] = e.width[j] ?? 0;
      data[4 * at + 1] = e.profiles[2 * j] ?? 0;
      data[4 * at + 2] = e.profiles[2 * j + 1] ?? 0;
    }
    const oCentres = vec3s(e.centres);
    // Frame: N_i, B_i; per point: (sin, cos) of the three harmonics and the frizz scale.
    const oFrame = at;
    for (let i = 0; i < P; i++) {
      for (let c = 0; c < 3; c++) {
        data[4 * (oFrame + 2 * i) + c] = e.frame[6 * i + c] ?? 0;
        data[4 * (oFrame + 2 * i + 1) + c] = e.frame[6 * i + 3 + c] ?? 0;
      }
    }
    at += 2 * P;
    const oPerPoint = at;
    for (let i = 0; i < P; i++) {
      const row = 4 * (oPerPoint + 2 * i);
      for (let c = 0; c < 6; c++) data[row + c] = e.waves[6 * i + c] ?? 0;
      data[row + 6] = e.frizzScale[i] ?? 0;
    }
    at += 2 * P;
    // Explicit strands: (x, y, z, t) per point.
    const oExplicit = at;
    for (let k = 0; k < e.explicitStrands.length * P; k++, at++) {
      data[4 * at] = e.explicitPositions[3 * k];
      data[4 * at + 1] = e.explicitPositions[3 * k + 1];
      data[4 * at + 2] = e.explicitPositions[3 * k + 2];
      data[4 * at + 3] = e.explicitT[k];
    }
    // Records, with the explicit index in the group word of explicit strands (as gpuExpand.ts).
    records.set(e.records, strandAt * EXPANSION_RECORD_WORDS);
    e.explicitStrands.forEach((s, k) => { records[(strandAt + s) * EXPANSION_RECORD_WORDS + 3] = k; });
    const h = headers.subarray(setIndex * HEADER_TEXELS * 4, (setIndex + 1) * HEADER_TEXELS * 4);
    h.set([
      P, (e.periodic ? 1 : 0) | (e.pull ? 2 : 0) | (e.frizz ? 4 : 0), bitsOf(e.strength), strandAt,
      bitsOf(e.fade[0]), bitsOf(e.fade[1]), bitsOf(e.fade[2]), oPieces,
      oTables, oCentres, oFrame, oPerPoint,
      oExplicit, 0, 0, 0,
    ]);
    strandAt += e.strands;
    return true;
  };
  for (let setIndex = 0; setIndex < sets.length; setIndex++) {
    packSet(sets[setIndex], setIndex);
    yield;
  }
  strandStart[sets.length] = strandAt;
  return { data, dataRows, records, recordRows, headers, headerRows, strandStart, points, bytes: data.byteLength + records.byteLength + headers.byteLength };
}

/** The shown strands' vertices for the shader and the lines (gatherDisplayVertices). */
export interface DisplayVertices {
  /** Per vertex: its set (| REF_SUM_T) and its point in the set (strand · P + i). */
  refs: Uint32Array;
  /** Per vertex: the buffers' t. */
  t: Float32Array;
  /** Segment index in rank order, and per rank k the index count covering the first k strands. */
  index: Uint32Array;
  ends: Uint32Array;
  /** Per vertex, its point in the buffers (for reading the CPU points back in the same order). */
  point: Uint32Array;
  strands: number;
}

/** The most ranked strands whose segments fit in `indexCount` index entries (`ends`: DisplayVertices.ends). */
export function strandsWithin(ends: Uint32Array, indexCount: number): number {
  let lo = 0, hi = ends.length - 1;  // ends[lo] ≤ indexCount (ends[0] = 0), the answer in [lo, hi]
  if (!(indexCount >= 0)) return 0;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (ends[mid] <= indexCount) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

/**
 * The first `strands` ranked strands (order: rank → strand) as shader vertices, in rank order, with their segment
 * index (closing segments of closed strands included). `sumT(s)`: whether strand s's t must be summed again.
 */
export function gatherDisplayVertices(
  offsets: Uint32Array, order: Uint32Array, strands: number, strandStart: Uint32Array, t: Float32Array,
  closes: (s: number) => boolean, sumT: (s: number) => boolean,
): DisplayVertices {
  return runSteps(gatherDisplayVerticesSteps(offsets, order, strands, strandStart, t, closes, sumT));
}

/** Strands per step of gatherDisplayVerticesSteps (a few ms). */
const GATHER_STEP = 4096;

/** gatherDisplayVertices as steps (a yield every GATHER_STEP strands), for gathering between frames. */
export function* gatherDisplayVerticesSteps(
  offsets: Uint32Array, order: Uint32Array, strands: number, strandStart: Uint32Array, t: Float32Array,
  closes: (s: number) => boolean, sumT: (s: number) => boolean,
): Generator<void, DisplayVertices, void> {
  let points = 0, segments = 0;
  for (let rank = 0; rank < strands; rank++) {
    const s = order[rank], n = offsets[s + 1] - offsets[s];
    points += n;
    segments += Math.max(0, n - 1) + (n > 2 && closes(s) ? 1 : 0);
  }
  const refs = new Uint32Array(points * 2), tOut = new Float32Array(points), point = new Uint32Array(points);
  const index = new Uint32Array(segments * 2), ends = new Uint32Array(strands + 1);
  const sets = strandStart.length - 1;
  let at = 0, k = 0;
  for (let rank = 0; rank < strands; rank++) {
    const s = order[rank], from = offsets[s], n = offsets[s + 1] - from;
    // The set holding strand s: the last whose start is ≤ s.
    let lo = 0, hi = sets - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (strandStart[mid] <= s) lo = mid;
      else hi = mid - 1;
    }
    const setWord = (lo | (sumT(s) ? REF_SUM_T : 0)) >>> 0;
    const first = (s - strandStart[lo]) * n;
    for (let i = 0; i < n; i++) {
      refs[2 * (at + i)] = setWord;
      refs[2 * (at + i) + 1] = first + i;
      tOut[at + i] = t[from + i];
      point[at + i] = from + i;
    }
    for (let p = at; p + 1 < at + n; p++) { index[k++] = p; index[k++] = p + 1; }
    if (n > 2 && closes(s)) { index[k++] = at + n - 1; index[k++] = at; }
    at += n;
    ends[rank + 1] = k;
    if ((rank + 1) % GATHER_STEP === 0) yield;
  }
  return { refs, t: tOut, index, ends, point, strands };
}

/**
 * Give gathered vertices the t and sum-t flags of other buffers of the same layout (a restyle's: the same strands,
 * rank order and sets): the index and refs stay, so a restyle after the first does not gather again.
 */
export function retimeDisplayVertices(
  vertices: DisplayVertices, offsets: Uint32Array, order: Uint32Array, t: Float32Array, sumT: (s: number) => boolean,
): void {
  let at = 0;
  for (let rank = 0; rank < vertices.strands; rank++) {
    const s = order[rank], from = offsets[s], n = offsets[s + 1] - from;
    vertices.t.set(t.subarray(from, from + n), at);
    const flag = sumT(s);
    if (((vertices.refs[2 * at] & REF_SUM_T) !== 0) !== flag) {
      for (let i = 0; i < n; i++) vertices.refs[2 * (at + i)] = (vertices.refs[2 * (at + i)] ^ REF_SUM_T) >>> 0;
    }
    at += n;
  }
}

const VERTEX = `#version 300 es
precision highp float;
precision highp int;
precision highp sampler2D;
precision highp usampler2D;

uniform sampler2D data;
uniform usampler2D records;
uniform usampler2D headers;

in uvec2 ref;
in float tIn;
out vec3 outPosition;
out float outT;

const int W = ${GPU_TEXTURE_WIDTH};
const int STEPS = ${EXPANSION_TABLE_STEPS};

vec4 tx(int i) { return texelFetch(data, ivec2(i % W, i / W), 0); }
uvec4 rec(int i) { return texelFetch(records, ivec2(i % W, i / W), 0); }
uvec4 hdr(int i) { return texelFetch(headers, ivec2(i % W, i / W), 0); }

// The ramp tables at t, linear between nodes: (width, pull profile, frizz profile).
vec3 tables(int first, float t) {
  float x = clamp(t * float(STEPS), 0.0, float(STEPS));
  int j = min(int(x), STEPS - 1);
  float f = x - float(j);
  vec3 a = tx(first + j).xyz;
  return a + f * (tx(first + j + 1).xyz - a);
}

// Base point k of a strand: ring strand j0 itself, or the blend c + r·((1 − f)·O_j0 + f·O_j1 − c).
vec3 basePoint(int source, int ring, int axis, int j0, int j1, float f, float r, int P, int k) {
  if (source >= 0) return tx(ring + j0 * P + k).xyz;
  vec3 c = tx(axis + k).xyz;
  return c + r * (((1.0 - f) * tx(ring + j0 * P + k).xyz + f * tx(ring + j1 * P + k).xyz) - c);
}

// One frizz noise from its 64 draw bits (lo, hi): per harmonic (a_k, b_k).
void noise(uint lo, uint hi, vec3 fade, out vec3 a, out vec3 b) {
  vec3 w;
  for (int k = 0; k < 3; ++k) w[k] = fade[k] * (0.5 + float((lo >> uint(8 * k)) & 255u) / 256.0) / float(k + 1);
  float norm = 0.70710678 / (w.x + w.y + w.z);
  for (int k = 0; k < 3; ++k) {
    vec2 cs = tx(int((hi >> uint(22 - 10 * k)) & 1023u)).xy;
    a[k] = norm * w[k] * cs.x;
    b[k] = norm * w[k] * cs.y;
  }
}

void main() {
  int set = int(ref.x & 0x7FFFFFFFu);
  uvec4 h0 = hdr(4 * set), h1 = hdr(4 * set + 1), h2 = hdr(4 * set + 2), h3 = hdr(4 * set + 3);
  int P = int(h0.x);
  int local = int(ref.y);
  int s = local / P, i = local - s * P;
  int rs = int(h0.w) + s;
  uvec4 r0 = rec(2 * rs), r1 = rec(2 * rs + 1);
  if (r0.z == ${SOURCE_EXPLICIT >>> 0}u) {
    vec4 e = tx(int(h3.x) + int(r0.w) * P + i);
    outPosition = e.xyz;
    outT = e.w;
    return;
  }
  int source = r0.z < 0x80000000u ? int(r0.z) : -1;
  vec4 piece = tx(int(h1.w) + int(r0.w >> 24u));
  int n = int(piece.x), ring = int(piece.y), axis = int(piece.z);
  int j0 = source, j1 = source;
  float f = 0.0;
  float r = uintBitsToFloat(r0.x);
  if (source < 0) {
    float a = uintBitsToFloat(r0.y) * (float(n) / 6.2831853);
    float fl = floor(a);
    f = a - fl;
    j0 = ((int(fl) % n) + n) % n;
    j1 = (j0 + 1) % n;
  }
  vec3 p = basePoint(source, ring, axis, j0, j1, f, r, P, i);
  bool periodic = (h0.y & 1u) != 0u;
  float t = tIn;
  if ((ref.x & 0x80000000u) != 0u) {
    // The buffers hold a stray's t for this strand: the plain one is the arc length of its base points.
    float len = 0.0, lenHere = 0.0;
    vec3 first = vec3(0.0), prev = vec3(0.0);
    for (int k = 0; k < P; ++k) {
      vec3 q = basePoint(source, ring, axis, j0, j1, f, r, P, k);
      if (k == 0) first = q; else len += length(q - prev);
      if (k == i) lenHere = len;
      prev = q;
    }
    if (periodic && P > 1) len += length(first - prev);
    t = P == 1 ? 0.0 : (len > 0.0 ? min(1.0, lenHere / len) : float(i) / float(P - 1));
    if (periodic) t = min(t, 0.99999994); else if (i == P - 1 && P > 1) t = 1.0;
  }
  vec3 ramp = tables(int(h2.x), t);
  if ((h0.y & 2u) != 0u) {
    float w = min(1.0, uintBitsToFloat(h0.z) * ramp.y);
    p += w * (tx(int(h2.y) + int(r0.w & 0xFFFFFFu) * P + i).xyz - p);
  }
  if ((h0.y & 4u) != 0u) {
    vec3 fade = vec3(uintBitsToFloat(h1.x), uintBitsToFloat(h1.y), uintBitsToFloat(h1.z));
    vec3 a1, b1, a2, b2;
    noise(r1.x, r1.y, fade, a1, b1);
    noise(r1.z, r1.w, fade, a2, b2);
    vec4 w01 = tx(int(h2.w) + 2 * i), w2 = tx(int(h2.w) + 2 * i + 1);
    float g = w2.z * ramp.z;
    float n1 = a1[0] * w01.x + b1[0] * w01.y + a1[1] * w01.z + b1[1] * w01.w + a1[2] * w2.x + b1[2] * w2.y;
    float n2 = a2[0] * w01.x + b2[0] * w01.y + a2[1] * w01.z + b2[1] * w01.w + a2[2] * w2.x + b2[2] * w2.y;
    p += g * n1 * tx(int(h2.z) + 2 * i).xyz + g * n2 * tx(int(h2.z) + 2 * i + 1).xyz;
  }
  outPosition = p;
  outT = t;
}`;

const FRAGMENT = `#version 300 es
precision highp float;
out vec4 color;
void main() { color = vec4(0.0); }`;

/** GL buffers the shown strands are expanded into (and drawn from): xyz and t per vertex. */
export interface DisplayTargets {
  positions: WebGLBuffer;
  t: WebGLBuffer;
  vertices: number;
}

/**
 * The expander on a given WebGL2 context (the viewer's renderer's: the lines draw from its output buffers). It
 * leaves the context's bindings changed: a three.js caller resets its state afterwards (renderer.resetState()).
 */
export class GpuDisplayExpander {
  private readonly program: WebGLProgram;
  private readonly feedback: WebGLTransformFeedback;
  private readonly vao: WebGLVertexArrayObject;
  private readonly textures: { data: WebGLTexture; records: WebGLTexture; headers: WebGLTexture };
  private readonly inputs: { refs: WebGLBuffer; t: WebGLBuffer };
  private readonly locations: { ref: number; tIn: number };
  private vertices: DisplayVertices | null = null;
  /** Whether an expansion was checked for GL errors yet. */
  private checked = false;

  constructor(private readonly gl: WebGL2RenderingContext) {
    const program = gl.createProgram();
    const vao = gl.createVertexArray();
    const feedback = gl.createTransformFeedback();
    const data = gl.createTexture(), records = gl.createTexture(), headers = gl.createTexture();
    const refs = gl.createBuffer(), t = gl.createBuffer();
    if (!program || !vao || !feedback || !data || !records || !headers || !refs || !t) throw new Error('gpuStrands: WebGL2 objects could not be created');
    for (const [type, source] of [[gl.VERTEX_SHADER, VERTEX], [gl.FRAGMENT_SHADER, FRAGMENT]] as const) {
      const shader = gl.createShader(type);
      if (!shader) throw new Error('gpuStrands: no shader');
      gl.shaderSource(shader, source);
      gl.compileShader(shader);
      if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) throw new Error(`gpuStrands: shader: ${gl.getShaderInfoLog(shader) ?? ''}`);
      gl.attachShader(program, shader);
      gl.deleteShader(shader);
    }
    gl.transformFeedbackVaryings(program, ['outPosition', 'outT'], gl.SEPARATE_ATTRIBS);
    gl.linkProgram(program);
    if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error(`gpuStrands: link: ${gl.getProgramInfoLog(program) ?? ''}`);
    this.program = program;
    this.vao = vao;
    this.feedback = feedback;
    this.textures = { data, records, headers };
    this.inputs = { refs, t };
    this.locations = { ref: gl.getAttribLocation(program, 'ref'), tIn: gl.getAttribLocation(program, 'tIn') };
  }

  /** The vertices to expand from now on (uploaded once; kept while the layout and the shown strands are). */
  setVertices(vertices: DisplayVertices): void {
    const gl = this.gl;
    this.vertices = vertices;
    gl.bindVertexArray(this.vao);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.inputs.refs);
    gl.bufferData(gl.ARRAY_BUFFER, vertices.refs, gl.STATIC_DRAW);
    gl.enableVertexAttribArray(this.locations.ref);
    gl.vertexAttribIPointer(this.locations.ref, 2, gl.UNSIGNED_INT, 0, 0);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.inputs.t);
    gl.bufferData(gl.ARRAY_BUFFER, vertices.t, gl.STATIC_DRAW);
    gl.enableVertexAttribArray(this.locations.tIn);
    gl.vertexAttribPointer(this.locations.tIn, 1, gl.FLOAT, false, 0, 0);
    gl.bindVertexArray(null);
    gl.bindBuffer(gl.ARRAY_BUFFER, null);
  }

  /** Output buffers for the current vertices (the caller owns them: deleteTargets). */
  createTargets(): DisplayTargets {
    const gl = this.gl;
    const vertices = this.vertices?.t.length ?? 0;
    const positions = gl.createBuffer(), t = gl.createBuffer();
    if (!positions || !t) throw new Error('gpuStrands: no buffer');
    for (const [buffer, bytes] of [[positions, vertices * 12], [t, vertices * 4]] as const) {
      gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
      gl.bufferData(gl.ARRAY_BUFFER, Math.max(4, bytes), gl.DYNAMIC_COPY);
    }
    gl.bindBuffer(gl.ARRAY_BUFFER, null);
    return { positions, t, vertices };
  }

  deleteTargets(targets: DisplayTargets): void {
    this.gl.deleteBuffer(targets.positions);
    this.gl.deleteBuffer(targets.t);
  }

  /** Upload the groom's descriptions and expand every current vertex into `targets`. */
  expand(pack: DisplayPack, targets: DisplayTargets): void {
    const gl = this.gl;
    const count = Math.min(targets.vertices, this.vertices?.t.length ?? 0);
    gl.useProgram(this.program);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
    gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
    gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, false);
    gl.bindBuffer(gl.PIXEL_UNPACK_BUFFER, null);
    const upload = (unit: number, texture: WebGLTexture, name: string, format: 'f' | 'u', rows: number, array: Float32Array | Uint32Array) => {
      gl.activeTexture(gl.TEXTURE0 + unit);
      gl.bindTexture(gl.TEXTURE_2D, texture);
      if (format === 'f') gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA32F, GPU_TEXTURE_WIDTH, rows, 0, gl.RGBA, gl.FLOAT, array);
      else gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA32UI, GPU_TEXTURE_WIDTH, rows, 0, gl.RGBA_INTEGER, gl.UNSIGNED_INT, array);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
      gl.uniform1i(gl.getUniformLocation(this.program, name), unit);
    };
    upload(0, this.textures.data, 'data', 'f', pack.dataRows, pack.data);
    upload(1, this.textures.records, 'records', 'u', pack.recordRows, pack.records);
    upload(2, this.textures.headers, 'headers', 'u', pack.headerRows, pack.headers);
    if (count > 0) {
      gl.bindVertexArray(this.vao);
      gl.bindTransformFeedback(gl.TRANSFORM_FEEDBACK, this.feedback);
      gl.bindBufferBase(gl.TRANSFORM_FEEDBACK_BUFFER, 0, targets.positions);
      gl.bindBufferBase(gl.TRANSFORM_FEEDBACK_BUFFER, 1, targets.t);
      gl.enable(gl.RASTERIZER_DISCARD);
      gl.beginTransformFeedback(gl.POINTS);
      gl.drawArrays(gl.POINTS, 0, count);
      gl.endTransformFeedback();
      gl.disable(gl.RASTERIZER_DISCARD);
      gl.bindBufferBase(gl.TRANSFORM_FEEDBACK_BUFFER, 0, null);
      gl.bindBufferBase(gl.TRANSFORM_FEEDBACK_BUFFER, 1, null);
      gl.bindTransformFeedback(gl.TRANSFORM_FEEDBACK, null);
      gl.bindVertexArray(null);
    }
    // getError waits for the GPU process (92 ms once in a profile): asked on the first expansion only, where a
    // context that cannot run this shader shows (the caller then falls back to the CPU), and on read-backs.
    if (!this.checked) {
      this.checked = true;
      const error = gl.getError();
      if (error !== gl.NO_ERROR) throw new Error(`gpuStrands: WebGL error 0x${error.toString(16)}`);
    }
  }

  /** Read the expanded points back (the display check only; the display never reads back). */
  readBack(targets: DisplayTargets): { positions: Float32Array; t: Float32Array } {
    const gl = this.gl;
    const positions = new Float32Array(targets.vertices * 3), t = new Float32Array(targets.vertices);
    for (const [buffer, out] of [[targets.positions, positions], [targets.t, t]] as const) {
      gl.bindBuffer(gl.COPY_READ_BUFFER, buffer);
      gl.getBufferSubData(gl.COPY_READ_BUFFER, 0, out);
    }
    gl.bindBuffer(gl.COPY_READ_BUFFER, null);
    const error = gl.getError();
    if (error !== gl.NO_ERROR) throw new Error(`gpuStrands: WebGL error 0x${error.toString(16)}`);
    return { positions, t };
  }

  /** Whether the context can hold a pack this big (its textures' rows). */
  fits(pack: DisplayPack): boolean {
    const max = this.gl.getParameter(this.gl.MAX_TEXTURE_SIZE) as number;
    return pack.dataRows <= max && pack.recordRows <= max && pack.headerRows <= max;
  }

  dispose(): void {
    const gl = this.gl;
    gl.deleteProgram(this.program);
    for (const texture of Object.values(this.textures)) gl.deleteTexture(texture);
    gl.deleteBuffer(this.inputs.refs);
    gl.deleteBuffer(this.inputs.t);
    gl.deleteTransformFeedback(this.feedback);
    gl.deleteVertexArray(this.vao);
  }
}
