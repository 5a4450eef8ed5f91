// The export kinds shared by the app (File → Export) and the CLI (-o, --guides, --subtubes): each kind's file
// suffix and MIME type, the guide curves and sub-tube rings gathered from per-tube debug layers, and the parts of
// each file. Both front ends call exportParts, so the same groom gives the same bytes in either.
import type { GroomFrame } from '../core/frame';
import type { DebugLayers, GroomStats, StrandBuffers } from '../core/session';
import { exportHair } from './exportHair';
import { generateJsonChunks } from './exportJson';
import { generateObjChunks } from './exportObj';
import { generateGuidesObjChunks, generateSubTubesObjChunks, type SubTubeRings } from './exportObjExtras';
import { exportStyleJson } from './exportStyle';
import { generateUsdChunks } from './exportUsd';
import type { ProgressCallback } from './chunks';

export type ExportKind = 'obj' | 'json' | 'usda' | 'hair' | 'guides' | 'subtubes' | 'style';
/** The kinds made of the strand buffers alone (the CLI's -o picks one by extension). */
export type StrandsKind = 'obj' | 'json' | 'usda' | 'hair';

export interface ExportFormat {
  /** The file name's tail after the mesh name: `<mesh>-<suffix>`. */
  suffix: string;
  mime: string;
}

export const EXPORT_KINDS: Readonly<Record<ExportKind, ExportFormat>> = {
  obj: { suffix: 'strands.obj', mime: 'text/plain' },
  json: { suffix: 'strands.json', mime: 'application/json' },
  usda: { suffix: 'strands.usda', mime: 'text/plain' },
  hair: { suffix: 'strands.hair', mime: 'application/octet-stream' },
  guides: { suffix: 'guides.obj', mime: 'text/plain' },
  subtubes: { suffix: 'subtubes.obj', mime: 'text/plain' },
  style: { suffix: 'style.json', mime: 'application/json' },
};

export const EXPORT_KIND_NAMES = Object.keys(EXPORT_KINDS) as ExportKind[];
const STRANDS_KINDS: readonly StrandsKind[] = ['obj', 'json', 'usda', 'hair'];

export function isExportKind(value: string): value is ExportKind {
  return Object.hasOwn(EXPORT_KINDS, value);
}

/** The strands kind whose extension `path` ends with ('.obj', '.json', '.usda', '.hair'), or null. */
export function strandsKindOfPath(path: string): StrandsKind | null {
  const ext = /\.([^./\\]+)$/.exec(path)?.[1]?.toLowerCase() ?? '';
  return STRANDS_KINDS.find((kind) => EXPORT_KINDS[kind].suffix === `strands.${ext}`) ?? null;
}

/** `<mesh name without extension>-<suffix>`, e.g. "sample_groom-strands.usda". */
export function exportFileName(meshName: string, kind: ExportKind): string {
  return `${meshName.replace(/\.[^.]+$/, '') || 'hairtubes'}-${EXPORT_KINDS[kind].suffix}`;
}

// --- guides and sub-tubes from per-tube debug layers --------------------------------------------------------------

export type GuideLayers = Pick<DebugLayers, 'medialPoints' | 'medialOffsets' | 'subTubeRingPoints' | 'subTubeRingOffsets' | 'subTubeInfo'>;

/** One tube's layers (a TubeResult fits: its debug holds only that tube's polylines and sub-tubes). */
export interface TubeGuideSource {
  tube: number;
  stats: { status: string };
  debug?: GuideLayers;
}

export interface Guides {
  points: Float32Array;
  offsets: Uint32Array;
  /** Tube id per polyline. */
  tube: Uint32Array;
}

/** Every groomed tube's medial axis as guide polylines (tube id per polyline), for the guides OBJ and USD guides. */
export function guidesOf(tubes: readonly TubeGuideSource[]): Guides {
  const points: number[] = [];
  const offsets = [0];
  const ids: number[] = [];
  for (const t of tubes) {
    const d = t.debug;
    if (!d || t.stats.status !== 'ok') continue;
    for (let i = 0; i + 1 < d.medialOffsets.length; i++) {
      for (let p = d.medialOffsets[i]; p < d.medialOffsets[i + 1]; p++) points.push(d.medialPoints[3 * p], d.medialPoints[3 * p + 1], d.medialPoints[3 * p + 2]);
      offsets.push(points.length / 3);
      ids.push(t.tube);
    }
  }
  return { points: new Float32Array(points), offsets: new Uint32Array(offsets), tube: new Uint32Array(ids) };
}

/** The fracture sub-tubes of every groomed tube, merged (ring indices rebased), for the sub-tubes OBJ. */
export function subTubesOf(tubes: readonly TubeGuideSource[]): SubTubeRings {
  const points: number[] = [];
  const offsets = [0];
  const info: number[] = [];
  for (const t of tubes) {
    const d = t.debug;
    if (!d || t.stats.status !== 'ok') continue;
    const ringBase = offsets.length - 1;
    for (let r = 0; r + 1 < d.subTubeRingOffsets.length; r++) {
      for (let p = d.subTubeRingOffsets[r]; p < d.subTubeRingOffsets[r + 1]; p++) points.push(d.subTubeRingPoints[3 * p], d.subTubeRingPoints[3 * p + 1], d.subTubeRingPoints[3 * p + 2]);
      offsets.push(points.length / 3);
    }
    for (let k = 0; k + 3 < d.subTubeInfo.length; k += 4) info.push(d.subTubeInfo[k], d.subTubeInfo[k + 1], d.subTubeInfo[k + 2] + ringBase, d.subTubeInfo[k + 3]);
  }
  return { ringPoints: new Float32Array(points), ringOffsets: new Uint32Array(offsets), info: new Uint32Array(info) };
}

/**
 * One run over every tube (the CLI) as per-tube sources: the core writes one medial polyline per groomed tube, in
 * tube order (pipeline.cpp), and each sub-tube names its tube.
 */
export function tubeSourcesOfRun(stats: GroomStats, debug: GuideLayers): TubeGuideSource[] {
  const groomed = stats.tubes.filter((t) => t.status === 'ok');
  if (groomed.length !== debug.medialOffsets.length - 1) {
    throw new RangeError(`guides: ${debug.medialOffsets.length - 1} medial polylines for ${groomed.length} groomed tubes`);
  }
  return groomed.map((t, k) => {
    const lo = debug.medialOffsets[k], hi = debug.medialOffsets[k + 1];
    const subPoints: number[] = [];
    const subOffsets = [0];
    const subInfo: number[] = [];
    for (let j = 0; j + 3 < debug.subTubeInfo.length; j += 4) {
      if (debug.subTubeInfo[j] !== t.id) continue;
      const first = debug.subTubeInfo[j + 2], count = debug.subTubeInfo[j + 3];
      subInfo.push(t.id, debug.subTubeInfo[j + 1], subOffsets.length - 1, count);
      for (let r = first; r < first + count; r++) {
        const a = debug.subTubeRingOffsets[r], b = debug.subTubeRingOffsets[r + 1];
        subPoints.push(...debug.subTubeRingPoints.subarray(3 * a, 3 * b));
        subOffsets.push(subPoints.length / 3);
      }
    }
    return {
      tube: t.id,
      stats: t,
      debug: {
        medialPoints: debug.medialPoints.slice(3 * lo, 3 * hi),
        medialOffsets: Uint32Array.of(0, hi - lo),
        subTubeRingPoints: new Float32Array(subPoints),
        subTubeRingOffsets: new Uint32Array(subOffsets),
        subTubeInfo: new Uint32Array(subInfo),
      },
    };
  });
}

// --- the parts of each file ---------------------------------------------------------------------------------------

export interface ExportInput {
  /** The strands (every kind but guides, subtubes and style). */
  buffers?: StrandBuffers;
  /** Per-tube layers: the guides and sub-tubes, and the USD's guide curves when given. */
  tubes?: readonly TubeGuideSource[];
  /** The style document's params and its `app` stamp. */
  params?: object;
  app?: string;
  /** The groom's frame (stats.frame): exports are in world coordinates; absent = the identity. */
  frame?: GroomFrame;
}

/** A text file as chunks to concatenate in order (drain it in slices in a page), or a binary file's bytes. */
export type ExportParts = { text: Iterable<string> } | { bytes: Uint8Array };

export interface ExportPartsOptions {
  onProgress?: ProgressCallback;
}

/** The file of `kind` made of `input`; throws a RangeError naming what is missing or malformed. */
export function exportParts(kind: ExportKind, input: ExportInput, options: ExportPartsOptions = {}): ExportParts {
  const need = <T>(value: T | undefined, what: string): T => {
    if (value === undefined) throw new RangeError(`export ${kind}: needs ${what}`);
    return value;
  };
  switch (kind) {
    case 'obj': return { text: generateObjChunks(need(input.buffers, 'strand buffers'), input.frame) };
    case 'json': return { text: generateJsonChunks(need(input.buffers, 'strand buffers'), input.frame) };
    case 'hair': return { bytes: exportHair(need(input.buffers, 'strand buffers'), { frame: input.frame }) };
    case 'usda': return {
      text: generateUsdChunks(need(input.buffers, 'strand buffers'), {
        onProgress: options.onProgress,
        frame: input.frame,
        ...(input.tubes ? { guides: guidesOf(input.tubes) } : {}),
      }),
    };
    case 'guides': {
      const g = guidesOf(need(input.tubes, 'per-tube layers'));
      return { text: generateGuidesObjChunks(g.points, g.offsets, g.tube, input.frame) };
    }
    case 'subtubes': return { text: generateSubTubesObjChunks(subTubesOf(need(input.tubes, 'per-tube layers')), input.frame) };
    case 'style': return { text: [exportStyleJson(need(input.params, 'params'), input.app === undefined ? {} : { app: input.app })] };
  }
}
