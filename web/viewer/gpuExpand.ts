// Strands expanded on the GPU (docs/method.md §12c, issue 13): a WebGL2 vertex shader computes every point of a
// strand set from its description (web/core/expansion.ts) by the formula of expansion.h, and transform feedback
// captures the points. window.hairtubes.gpuCheck() compares them with the core's strands; the display path will
// draw from the same shader.
//
// Data layout: every float section of the description goes into one R32F texture (FLOAT_TEXTURE_WIDTH texels a
// row, the phase table first), the records into an RGBA32UI texture (two texels a strand). A point is
// gl_VertexID = s·P + i of the draw of its set. The arc length for t is summed over the strand's base points
// in the shader itself (P steps a vertex): a check computes it once; the display path will keep the points.
import { EXPANSION_TABLE_STEPS, SOURCE_EXPLICIT, phaseTable, type TubeExpansion } from '../core/expansion';

export const FLOAT_TEXTURE_WIDTH = 4096;
const PHASES_AT = 0; // 2048 floats: (cos, sin) of 2π·j/1024

const VERTEX = `#version 300 es
precision highp float;
precision highp int;
precision highp sampler2D;
precision highp usampler2D;

uniform sampler2D data;
uniform usampler2D records;
uniform int P, periodic, pull, frizz;
uniform int oPieces, oRing, oAxis, oWidth, oProfiles, oCentres, oFrame, oScale, oWaves, oExplicit, oExplicitT, oExplicitW;
uniform float strength;
uniform vec3 fade;

out vec3 outPosition;
out float outT;
out float outWidth;

const int W = ${FLOAT_TEXTURE_WIDTH};
const int STEPS = ${EXPANSION_TABLE_STEPS};

float at(int i) { return texelFetch(data, ivec2(i % W, i / W), 0).r; }
vec3 at3(int i) { return vec3(at(i), at(i + 1), at(i + 2)); }

float table(int first, int stride, float t) {
  float x = clamp(t * float(STEPS), 0.0, float(STEPS));
  int j = min(int(x), STEPS - 1);
  float f = x - float(j);
  float a = at(first + j * stride);
  return a + f * (at(first + (j + 1) * stride) - a);
}

// One frizz noise from its 64 draw bits (lo, hi): per harmonic (a_k, b_k).
void noise(uint lo, uint hi, out vec3 a, out vec3 b) {
  vec3 w;
  for (int k = 0; k < 3; ++k) {
    w[k] = fade[k] * (0.5 + float((lo >> uint(8 * k)) & 255u) / 256.0) / float(k + 1);
  }
  float norm = 0.70710678 / (w.x + w.y + w.z);
  for (int k = 0; k < 3; ++k) {
    int ph = int((hi >> uint(22 - 10 * k)) & 1023u);
    a[k] = norm * w[k] * at(${PHASES_AT} + 2 * ph);
    b[k] = norm * w[k] * at(${PHASES_AT} + 2 * ph + 1);
  }
}

void main() {
  int s = gl_VertexID / P, i = gl_VertexID - s * P;
  uvec4 r0 = texelFetch(records, ivec2((2 * s) % W, (2 * s) / W), 0);
  uvec4 r1 = texelFetch(records, ivec2((2 * s + 1) % W, (2 * s + 1) / W), 0);
  // The source word as int32 (ring strand j ≥ 0, −1 blended, −3 explicit), compared as bits.
  bool isExplicit = r0.z == ${(SOURCE_EXPLICIT >>> 0)}u;
  int source = r0.z < 0x80000000u ? int(r0.z) : -1;
  if (isExplicit) {
    int k = int(r0.w);  // the upload puts the explicit index in the group word
    outPosition = at3(oExplicit + (k * P + i) * 3);
    outT = at(oExplicitT + k * P + i);
    outWidth = at(oExplicitW + k * P + i);
    return;
  }
  float r = uintBitsToFloat(r0.x);
  // The strand's piece (a fractured tube's cell): its n and where its ring strands and axis start.
  int piece = oPieces + 3 * int(r0.w >> 24u);
  int n = int(at(piece));
  int ring = oRing + int(at(piece + 1)), axis = oAxis + int(at(piece + 2));
  int j0 = source, j1 = source;
  float f = 0.0;
  if (source < 0) {
    float a = uintBitsToFloat(r0.y) * (float(n) / 6.2831853);
    float fl = floor(a);
    f = a - fl;
    j0 = ((int(fl) % n) + n) % n;
    j1 = (j0 + 1) % n;
  }
  // Base points: c + r·((1 − f)·O_j0 + f·O_j1 − c), or the ring strand itself; arc length over the whole strand.
  float len = 0.0, lenHere = 0.0;
  vec3 here = vec3(0.0), first = vec3(0.0), prev = vec3(0.0);
  for (int k = 0; k < P; ++k) {
    vec3 p;
    if (source >= 0) {
      p = at3(ring + (j0 * P + k) * 3);
    } else {
      vec3 c = at3(axis + k * 3);
      p = c + r * (((1.0 - f) * at3(ring + (j0 * P + k) * 3) + f * at3(ring + (j1 * P + k) * 3)) - c);
    }
    if (k == 0) first = p; else len += length(p - prev);
    if (k == i) { here = p; lenHere = len; }
    prev = p;
  }
  if (periodic != 0 && P > 1) len += length(first - prev);
  float t = P == 1 ? 0.0 : (len > 0.0 ? min(1.0, lenHere / len) : float(i) / float(P - 1));
  if (periodic != 0) t = min(t, 0.99999994); else if (i == P - 1 && P > 1) t = 1.0;
  outT = t;
  outWidth = table(oWidth, 1, t);
  vec3 p = here;
  if (pull != 0) {
    float w = min(1.0, strength * table(oProfiles, 2, t));
    p += w * (at3(oCentres + (int(r0.w & 0xFFFFFFu) * P + i) * 3) - p);
  }
  if (frizz != 0) {
    vec3 a1, b1, a2, b2;
    noise(r1.x, r1.y, a1, b1);
    noise(r1.z, r1.w, a2, b2);
    float g = at(oScale + i) * table(oProfiles + 1, 2, t);
    float n1 = 0.0, n2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      float sk = at(oWaves + i * 6 + 2 * k), ck = at(oWaves + i * 6 + 2 * k + 1);
      n1 += a1[k] * sk + b1[k] * ck;
      n2 += a2[k] * sk + b2[k] * ck;
    }
    p += g * n1 * at3(oFrame + i * 6) + g * n2 * at3(oFrame + i * 6 + 3);
  }
  outPosition = p;
}`;

const FRAGMENT = `#version 300 es
precision highp float;
out vec4 color;
void main() { color = vec4(0.0); }`;

const OFFSET_NAMES = ['oPieces', 'oRing', 'oAxis', 'oWidth', 'oProfiles', 'oCentres', 'oFrame', 'oScale', 'oWaves', 'oExplicit', 'oExplicitT', 'oExplicitW'] as const;

export interface ExpandedSet {
  positions: Float32Array;
  t: Float32Array;
  width: Float32Array;
}

/** A transform-feedback expander on its own WebGL2 context (the check must not disturb the viewer's state). */
export class GpuExpander {
  private readonly program: WebGLProgram;
  private readonly uniforms = new Map<string, WebGLUniformLocation | null>();
  private readonly dataTexture: WebGLTexture;
  private readonly recordTexture: WebGLTexture;
  private readonly feedback: WebGLTransformFeedback;
  private readonly vao: WebGLVertexArrayObject;
  private readonly phases = phaseTable();

  constructor(private readonly gl: WebGL2RenderingContext) {
    const program = gl.createProgram();
    const vao = gl.createVertexArray();
    const feedback = gl.createTransformFeedback();
    const dataTexture = gl.createTexture();
    const recordTexture = gl.createTexture();
    if (!program || !vao || !feedback || !dataTexture || !recordTexture) throw new Error('gpuExpand: WebGL2 objects could not be created');
    for (const [type, source] of [[gl.VERTEX_SHADER, VERTEX], [gl.FRAGMENT_SHADER, FRAGMENT]] as const) {
      const shader = gl.createShader(type);
      if (!shader) throw new Error('gpuExpand: no shader');
      gl.shaderSource(shader, source);
      gl.compileShader(shader);
      if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) throw new Error(`gpuExpand: shader: ${gl.getShaderInfoLog(shader) ?? ''}`);
      gl.attachShader(program, shader);
    }
    gl.transformFeedbackVaryings(program, ['outPosition', 'outT', 'outWidth'], gl.SEPARATE_ATTRIBS);
    gl.linkProgram(program);
    if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error(`gpuExpand: link: ${gl.getProgramInfoLog(program) ?? ''}`);
    this.program = program;
    this.vao = vao;
    this.feedback = feedback;
    this.dataTexture = dataTexture;
    this.recordTexture = recordTexture;
    for (const name of ['data', 'records', 'P', 'periodic', 'pull', 'frizz', 'strength', 'fade', ...OFFSET_NAMES]) {
      this.uniforms.set(name, gl.getUniformLocation(program, name));
    }
  }

  /** Every point of one strand set, from its description alone. */
  expand(e: TubeExpansion): ExpandedSet {
    const gl = this.gl;
    const P = e.points;
    const count = e.strands * P;
    const out: ExpandedSet = { positions: new Float32Array(count * 3), t: new Float32Array(count), width: new Float32Array(count) };
    if (count === 0) return out;
    // The float sections after the phase table, each at its offset.
    const sections = [e.pieces, e.ringStrands, e.axis, e.width, e.profiles, e.centres, e.frame, e.frizzScale, e.waves, e.explicitPositions, e.explicitT, e.explicitWidth];
    const offsets: number[] = [];
    let total = PHASES_AT + this.phases.length;
    for (const s of sections) {
      offsets.push(total);
      total += s.length;
    }
    const rows = Math.max(1, Math.ceil(total / FLOAT_TEXTURE_WIDTH));
    const floats = new Float32Array(rows * FLOAT_TEXTURE_WIDTH);
    floats.set(this.phases, PHASES_AT);
    sections.forEach((s, k) => floats.set(s, offsets[k]));
    // Records, with the explicit index in the group word of explicit strands.
    const recordRows = Math.max(1, Math.ceil((2 * e.strands) / FLOAT_TEXTURE_WIDTH));
    const words = new Uint32Array(recordRows * FLOAT_TEXTURE_WIDTH * 4);
    words.set(e.records);
    e.explicitStrands.forEach((s, k) => { words[s * 8 + 3] = k; });

    gl.useProgram(this.program);
    gl.bindVertexArray(this.vao);
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_2D, this.dataTexture);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.R32F, FLOAT_TEXTURE_WIDTH, rows, 0, gl.RED, gl.FLOAT, floats);
    nearest(gl);
    gl.activeTexture(gl.TEXTURE1);
    gl.bindTexture(gl.TEXTURE_2D, this.recordTexture);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA32UI, FLOAT_TEXTURE_WIDTH, recordRows, 0, gl.RGBA_INTEGER, gl.UNSIGNED_INT, words);
    nearest(gl);
    const u = (name: string) => this.uniforms.get(name) ?? null;
    gl.uniform1i(u('data'), 0);
    gl.uniform1i(u('records'), 1);
    gl.uniform1i(u('P'), P);
    gl.uniform1i(u('periodic'), e.periodic ? 1 : 0);
    gl.uniform1i(u('pull'), e.pull ? 1 : 0);
    gl.uniform1i(u('frizz'), e.frizz ? 1 : 0);
    gl.uniform1f(u('strength'), e.strength);
    gl.uniform3f(u('fade'), e.fade[0], e.fade[1], e.fade[2]);
    OFFSET_NAMES.forEach((name, k) => gl.uniform1i(u(name), offsets[k]));

    const targets = [out.positions, out.t, out.width].map((array, k) => {
      const buffer = gl.createBuffer();
      gl.bindBuffer(gl.TRANSFORM_FEEDBACK_BUFFER, buffer);
      gl.bufferData(gl.TRANSFORM_FEEDBACK_BUFFER, array.byteLength, gl.STREAM_READ);
      return { buffer, array, k };
    });
    gl.bindTransformFeedback(gl.TRANSFORM_FEEDBACK, this.feedback);
    for (const { buffer, k } of targets) gl.bindBufferBase(gl.TRANSFORM_FEEDBACK_BUFFER, k, buffer);
    gl.enable(gl.RASTERIZER_DISCARD);
    gl.beginTransformFeedback(gl.POINTS);
    gl.drawArrays(gl.POINTS, 0, count);
    gl.endTransformFeedback();
    gl.disable(gl.RASTERIZER_DISCARD);
    for (const { k } of targets) gl.bindBufferBase(gl.TRANSFORM_FEEDBACK_BUFFER, k, null);
    gl.bindTransformFeedback(gl.TRANSFORM_FEEDBACK, null);
    for (const { buffer, array } of targets) {
      gl.bindBuffer(gl.TRANSFORM_FEEDBACK_BUFFER, buffer);
      gl.getBufferSubData(gl.TRANSFORM_FEEDBACK_BUFFER, 0, array);
      gl.deleteBuffer(buffer);
    }
    gl.bindBuffer(gl.TRANSFORM_FEEDBACK_BUFFER, null);
    const error = gl.getError();
    if (error !== gl.NO_ERROR) throw new Error(`gpuExpand: WebGL error 0x${error.toString(16)}`);
    return out;
  }

  dispose(): void {
    const gl = this.gl;
    gl.deleteProgram(this.program);
    gl.deleteTexture(this.dataTexture);
    gl.deleteTexture(this.recordTexture);
    gl.deleteTransformFeedback(this.feedback);
    gl.deleteVertexArray(this.vao);
    gl.getExtension('WEBGL_lose_context')?.loseContext();
  }
}

function nearest(gl: WebGL2RenderingContext): void {
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
}

/** An expander on a fresh offscreen WebGL2 context; null when the page has no WebGL2. */
export function createGpuExpander(): GpuExpander | null {
  if (typeof document === 'undefined') return null;
  const gl = document.createElement('canvas').getContext('webgl2');
  return gl ? new GpuExpander(gl) : null;
}
