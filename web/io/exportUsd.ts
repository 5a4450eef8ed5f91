// Strands as a USD ASCII layer (.usda): one linear BasisCurves prim per tube under a root Xform, with the
// attributes DCC tools and Unreal's USD groom importer read. Pure functions over the strand buffers, shared by the
// app and the CLI.
//
// Layout (4-space indentation, one line per attribute, arrays on one line split across chunks):
//   /hairtubes                 Xform, the defaultPrim; `apiSchemas = ["GroomAPI"]` when unrealGroom (Unreal only
//                              imports a prim carrying its GroomAPI as a groom; other tools ignore the name)
//   /hairtubes/tube_<id>       BasisCurves, type "linear", wrap "nonperiodic" — our strands are polylines; wrap
//                              "periodic" for a ring tube (its strands are closed loops, STRAND_PERIODIC: a tube's
//                              strands are all one kind, so its first curve decides)
//   /hairtubes/guides_<id>     BasisCurves of options.guides (e.g. medial axes), purpose "guide", groom_guide = 1
//
// Per tube prim:
//   int[] curveVertexCounts, point3f[] points (float32 values written shortest round-trip, so they read back bit
//   for bit), float[] widths (vertex) — the strand buffers' width is already the full width, and USD widths are
//   diameters, so it is written unchanged —, float3[] extent (bbox of the points grown by half the widest width,
//   as UsdGeomCurves::ComputeExtent does, rounded outward to float32), color3f[] primvars:displayColor (uniform:
//   options.colors or the root colour), texCoord2f[] primvars:st (uniform: root UV), texCoord2f[]
//   primvars:surface_uv_coordinate (uniform: root UV again, under the name Blender's hair curves keep it: its USD
//   importer makes every uniform primvar a curve-domain attribute of the same name).
// Unreal groom primvars (unrealGroom, default on; Unreal reads primvars named groom_*):
//   float2[] groom_root_uv (uniform), float[] groom_width (vertex, in centimetres: width × metersPerUnit / 0.01,
//   because Unreal scales `widths` to its unit but takes primvars as they are), float3[] groom_color (uniform;
//   float3, not color3f: Unreal dispatches on the scalar type and skips color3f), int[] groom_clumpid (uniform,
//   when the buffers carry clump ids), int[] groom_group_id = [tube id] and int[] groom_guide = [0 | 1]
//   (constant; arrays of one, since Unreal reads every primvar as an array).
//
// Points are written as they are: upAxis and metersPerUnit only declare the mesh's convention (default "Y" and
// 0.01, centimetres). Strands with fewer than two points are not curves and are left out.
import { type GroomFrame, isIdentityFrame } from '../core/frame';
import type { StrandBuffers } from '../core/session';
import {
  type AsyncChunkOptions,
  ChunkBuilder,
  collectChunksAsync,
  type ProgressCallback,
  ProgressMeter,
} from './chunks';
import { formatFloat32 } from './exportObj';
import {
  checkStrandBuffers,
  type CurveGroup,
  type ExportStrands,
  groupCurvesById,
  isPeriodicStrand,
  MIN_CURVE_POINTS,
} from './strandData';

/** Extra curves exported beside the strands, e.g. the medial axes (DebugLayers.medialPoints / medialOffsets). */
export interface UsdGuides {
  points: Float32Array; // × 3
  offsets: Uint32Array; // polylines + 1
  /** Tube id of each polyline (default: its index). Polylines of one id share a prim. */
  tube?: Uint32Array;
  /** Constant curve width (diameter) in mesh units; default the widest strand width, else 0.01. */
  width?: number;
}

export interface UsdExportOptions {
  upAxis?: 'Y' | 'Z';
  /** Stage metersPerUnit: the mesh unit in metres (default 0.01, centimetres — Unreal's unit). */
  metersPerUnit?: number;
  /** Per-strand colour S × 3 in place of buffers.color. */
  colors?: Float32Array;
  guides?: UsdGuides;
  /** GroomAPI on the root and the groom_* primvars (default true). */
  unrealGroom?: boolean;
  /**
   * The groom's frame: points and widths stay the buffers' float32 values, and the root prim gets the frame as
   * double-precision translate and scale ops (world = origin + scale · point), as a DCC stores a far-off asset.
   */
  frame?: GroomFrame;
  onProgress?: ProgressCallback;
}

export const USD_ROOT_PRIM = 'hairtubes';
/** Unreal's hair unit: groom_width is written in it. */
const UNREAL_METERS_PER_UNIT = 0.01;

type Interpolation = 'constant' | 'uniform' | 'vertex';

/** One array-valued attribute: `decl = [value(0), value(1), …]` with optional interpolation metadata. */
interface ArrayAttribute {
  decl: string;
  count: number;
  value: (i: number) => string;
  interpolation?: Interpolation;
}

interface PrimSpec {
  name: string;
  /** Non-array attribute lines (type, wrap, purpose). */
  lines: string[];
  arrays: ArrayAttribute[];
}

/** float32 as a USD number (the text format spells the non-finite values inf, -inf, nan). */
function usdFloat(value: number): string {
  if (Number.isNaN(value)) return 'nan';
  if (value === Infinity) return 'inf';
  if (value === -Infinity) return '-inf';
  return formatFloat32(value);
}

const f32Cell = new Float32Array(1);
const u32Cell = new Uint32Array(f32Cell.buffer);

/** The float32 next to finite f in direction dir (±1). */
function stepFloat32(f: number, dir: 1 | -1): number {
  if (f === 0) return dir * 1.401298464324817e-45;
  f32Cell[0] = f;
  if (f > 0 === dir > 0) u32Cell[0]++;
  else u32Cell[0]--;
  return f32Cell[0];
}

/** x rounded to a float32 on the given side, so a rounded extent still contains what it bounds. */
function roundFloat32(x: number, dir: 1 | -1): number {
  const f = Math.fround(x);
  if (!Number.isFinite(f)) return f;
  return (dir > 0 ? f >= x : f <= x) ? f : stepFloat32(f, dir);
}

/** Extent [min, max] of the points at `index(i)`, i < count, grown by `pad`; non-finite points are ignored. */
function extentOf(positions: Float32Array, count: number, index: (i: number) => number, pad: number): number[] {
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < count; i++) {
    const p = 3 * index(i);
    const x = positions[p], y = positions[p + 1], z = positions[p + 2];
    if (!Number.isFinite(x) || !Number.isFinite(y) || !Number.isFinite(z)) continue;
    if (x < lo[0]) lo[0] = x;
    if (y < lo[1]) lo[1] = y;
    if (z < lo[2]) lo[2] = z;
    if (x > hi[0]) hi[0] = x;
    if (y > hi[1]) hi[1] = y;
    if (z > hi[2]) hi[2] = z;
  }
  if (lo[0] > hi[0]) return [0, 0, 0, 0, 0, 0];
  const half = Number.isFinite(pad) && pad > 0 ? pad : 0;
  return [
    ...lo.map((v) => roundFloat32(v - half, -1)),
    ...hi.map((v) => roundFloat32(v + half, 1)),
  ];
}

function tuple(values: ArrayLike<number>, start: number, size: number): string {
  const parts = new Array<string>(size);
  for (let k = 0; k < size; k++) parts[k] = usdFloat(values[start + k]);
  return `(${parts.join(', ')})`;
}

/** Buffer point index of every vertex of the curves, in curve order. */
function vertexMap(offsets: Uint32Array, curves: Uint32Array, points: number): Uint32Array {
  const map = new Uint32Array(points);
  let k = 0;
  for (const c of curves) for (let p = offsets[c]; p < offsets[c + 1]; p++) map[k++] = p;
  return map;
}

function maxWidth(width: Float32Array, map: Uint32Array): number {
  let max = 0;
  for (const p of map) if (width[p] > max) max = width[p];
  return max;
}

function strandPrim(
  buffers: ExportStrands,
  group: CurveGroup,
  colors: Float32Array,
  groom: boolean,
  groomWidthScale: number,
): PrimSpec {
  const { offsets, positions, width, rootUV } = buffers;
  const curves = group.curves;
  const map = vertexMap(offsets, curves, group.points);
  const extent = extentOf(positions, map.length, (i) => map[i], maxWidth(width, map) / 2);
  const arrays: ArrayAttribute[] = [
    { decl: 'int[] curveVertexCounts', count: curves.length, value: (i) => String(offsets[curves[i] + 1] - offsets[curves[i]]) },
    { decl: 'point3f[] points', count: map.length, value: (i) => tuple(positions, 3 * map[i], 3) },
    { decl: 'float[] widths', count: map.length, value: (i) => usdFloat(width[map[i]]), interpolation: 'vertex' },
    { decl: 'float3[] extent', count: 2, value: (i) => tuple(extent, 3 * i, 3) },
    { decl: 'color3f[] primvars:displayColor', count: curves.length, value: (i) => tuple(colors, 3 * curves[i], 3), interpolation: 'uniform' },
    { decl: 'texCoord2f[] primvars:st', count: curves.length, value: (i) => tuple(rootUV, 2 * curves[i], 2), interpolation: 'uniform' },
    {
      decl: 'texCoord2f[] primvars:surface_uv_coordinate',
      count: curves.length,
      value: (i) => tuple(rootUV, 2 * curves[i], 2),
      interpolation: 'uniform',
    },
  ];
  if (groom) {
    const clump = buffers.clump;
    arrays.push(
      { decl: 'float2[] primvars:groom_root_uv', count: curves.length, value: (i) => tuple(rootUV, 2 * curves[i], 2), interpolation: 'uniform' },
      {
        decl: 'float[] primvars:groom_width',
        count: map.length,
        value: (i) => usdFloat(Math.fround(width[map[i]] * groomWidthScale)),
        interpolation: 'vertex',
      },
      { decl: 'float3[] primvars:groom_color', count: curves.length, value: (i) => tuple(colors, 3 * curves[i], 3), interpolation: 'uniform' },
    );
    if (clump) {
      arrays.push({ decl: 'int[] primvars:groom_clumpid', count: curves.length, value: (i) => String(clump[curves[i]]), interpolation: 'uniform' });
    }
    arrays.push(
      { decl: 'int[] primvars:groom_group_id', count: 1, value: () => String(group.id), interpolation: 'constant' },
      { decl: 'int[] primvars:groom_guide', count: 1, value: () => '0', interpolation: 'constant' },
    );
  }
  const wrap = curves.length > 0 && isPeriodicStrand(buffers.flags, curves[0]) ? 'periodic' : 'nonperiodic';
  return { name: `tube_${group.id}`, lines: ['uniform token type = "linear"', `uniform token wrap = "${wrap}"`], arrays };
}

function checkGuides(guides: UsdGuides): void {
  const { points, offsets, tube } = guides;
  const lines = offsets.length - 1;
  if (lines < 0 || points.length % 3 !== 0 || offsets[0] !== 0 || offsets[lines] !== points.length / 3) {
    throw new RangeError('guides: offsets must run from 0 to the point count (points × 3 values)');
  }
  for (let k = 0; k < lines; k++) if (offsets[k + 1] < offsets[k]) throw new RangeError(`guides: offsets decrease at ${k}`);
  if (tube && tube.length !== lines) throw new RangeError(`guides: tube has ${tube.length} values, expected ${lines}`);
  if (guides.width !== undefined && !(guides.width >= 0 && Number.isFinite(guides.width))) {
    throw new RangeError('guides: width must be a finite number ≥ 0');
  }
}

function guidePrims(guides: UsdGuides, width: number, groom: boolean): PrimSpec[] {
  const { points, offsets } = guides;
  return groupCurvesById(offsets, guides.tube).map((group) => {
    const curves = group.curves;
    const map = vertexMap(offsets, curves, group.points);
    const extent = extentOf(points, map.length, (i) => map[i], width / 2);
    const arrays: ArrayAttribute[] = [
      { decl: 'int[] curveVertexCounts', count: curves.length, value: (i) => String(offsets[curves[i] + 1] - offsets[curves[i]]) },
      { decl: 'point3f[] points', count: map.length, value: (i) => tuple(points, 3 * map[i], 3) },
      { decl: 'float[] widths', count: 1, value: () => usdFloat(Math.fround(width)), interpolation: 'constant' },
      { decl: 'float3[] extent', count: 2, value: (i) => tuple(extent, 3 * i, 3) },
    ];
    if (groom) {
      arrays.push(
        { decl: 'int[] primvars:groom_group_id', count: 1, value: () => String(group.id), interpolation: 'constant' },
        { decl: 'int[] primvars:groom_guide', count: 1, value: () => '1', interpolation: 'constant' },
      );
    }
    return {
      name: `guides_${group.id}`,
      lines: ['uniform token type = "linear"', 'uniform token wrap = "nonperiodic"', 'uniform token purpose = "guide"'],
      arrays,
    };
  });
}

function layerHeader(options: { upAxis: string; metersPerUnit: number; doc: string; groom: boolean; frame?: GroomFrame }): string {
  const f = options.frame;
  const frameOps = !f || isIdentityFrame(f) ? [] : [
    `    double3 xformOp:translate = (${f.origin.join(', ')})`,
    `    double3 xformOp:scale = (${f.scale}, ${f.scale}, ${f.scale})`,
    '    uniform token[] xformOpOrder = ["xformOp:translate", "xformOp:scale"]',
    '',
  ];
  return [
    '#usda 1.0',
    '(',
    `    defaultPrim = "${USD_ROOT_PRIM}"`,
    `    doc = "${options.doc}"`,
    `    metersPerUnit = ${options.metersPerUnit}`,
    `    upAxis = "${options.upAxis}"`,
    ')',
    '',
    `def Xform "${USD_ROOT_PRIM}"${options.groom ? ' (\n    prepend apiSchemas = ["GroomAPI"]\n)' : ''}`,
    '{',
    ...frameOps,
    '',
  ].join('\n');
}

function* primChunks(builder: ChunkBuilder, prim: PrimSpec, meter: ProgressMeter, done: { units: number }): Generator<string> {
  const indent = '        ';
  builder.push(`    def BasisCurves "${prim.name}"\n    {\n`);
  for (const line of prim.lines) builder.push(`${indent}${line}\n`);
  for (const attr of prim.arrays) {
    builder.push(`${indent}${attr.decl} = [`);
    for (let i = 0; i < attr.count; i++) {
      if (builder.push(i === 0 ? attr.value(i) : `, ${attr.value(i)}`)) {
        meter.report(done.units + i);
        yield builder.take();
      }
    }
    done.units += attr.count;
    builder.push(attr.interpolation ? `] (\n${indent}    interpolation = "${attr.interpolation}"\n${indent})\n` : ']\n');
  }
  builder.push('    }\n');
}

function* layerChunks(header: string, prims: PrimSpec[], onProgress?: ProgressCallback): Generator<string> {
  let total = 0;
  for (const prim of prims) for (const attr of prim.arrays) total += attr.count;
  const meter = new ProgressMeter(total, onProgress);
  const done = { units: 0 };
  const builder = new ChunkBuilder();
  builder.push(header);
  for (let k = 0; k < prims.length; k++) {
    if (k > 0) builder.push('\n');
    yield* primChunks(builder, prims[k], meter, done);
  }
  builder.push('}\n');
  yield builder.take();
  meter.finish();
}

/**
 * The .usda text as a generator of chunks of about CHUNK_CHARS characters (concatenate them in order). The buffers
 * are checked now, not at the first next(), so a bad call throws here.
 */
export function generateUsdChunks(buffers: ExportStrands, options: UsdExportOptions = {}): Generator<string> {
  const strands = buffers;
  checkStrandBuffers(strands, options.colors);
  const metersPerUnit = options.metersPerUnit ?? UNREAL_METERS_PER_UNIT;
  if (!(metersPerUnit > 0 && Number.isFinite(metersPerUnit))) throw new RangeError('metersPerUnit must be a finite number > 0');
  const upAxis = options.upAxis ?? 'Y';
  if (upAxis !== 'Y' && upAxis !== 'Z') throw new RangeError(`upAxis must be 'Y' or 'Z', got '${String(upAxis)}'`);
  if (options.guides) checkGuides(options.guides);
  const groom = options.unrealGroom ?? true;

  const groups = groupCurvesById(strands.offsets, strands.tube);
  const colors = options.colors ?? strands.color;
  // groom_width is a primvar: the root prim's scale does not reach it.
  const scale = (metersPerUnit / UNREAL_METERS_PER_UNIT) * (options.frame?.scale ?? 1);
  const prims = groups.map((group) => strandPrim(strands, group, colors, groom, scale));
  let widest = 0;
  for (const w of strands.width) if (w > widest) widest = w;
  if (options.guides) prims.push(...guidePrims(options.guides, options.guides.width ?? (widest > 0 ? widest : 0.01), groom));

  const curveCount = groups.reduce((n, g) => n + g.curves.length, 0);
  const pointCount = groups.reduce((n, g) => n + g.points, 0);
  const doc =
    `hairtubes strands: ${groups.length} tubes, ${curveCount} strands, ${pointCount} points` +
    `; widths are diameters in stage units (strands under ${MIN_CURVE_POINTS} points omitted)`;
  return layerChunks(layerHeader({ upAxis, metersPerUnit, doc, groom, frame: options.frame }), prims, options.onProgress);
}

/** The .usda text as chunks (concatenate them in order). */
export function exportUsdChunks(buffers: ExportStrands, options: UsdExportOptions = {}): string[] {
  return Array.from(generateUsdChunks(buffers, options));
}

/** exportUsdChunks without freezing the page: yields to the event loop every `yieldEvery` chunks. */
export function exportUsdChunksAsync(
  buffers: ExportStrands,
  options: UsdExportOptions & AsyncChunkOptions = {},
): Promise<string[]> {
  try {
    return collectChunksAsync(generateUsdChunks(buffers, options), options);
  } catch (error) {
    return Promise.reject(error);
  }
}

/** The whole .usda document as one string. */
export function exportUsd(buffers: ExportStrands, options: UsdExportOptions = {}): string {
  return exportUsdChunks(buffers, options).join('');
}
