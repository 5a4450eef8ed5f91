// The core parameters' controls as data: for each key of the core's schema that the main folders show, its
// folder, label and slider span. Everything else — the type (slider, dropdown, checkbox, ramp), the options, the
// range the core accepts and whether a drag regrooms live or on release — comes from the schema
// (web/core/coreSchema.ts). tests/unit/params-schema.test.ts keeps every span inside the core's range and every
// schema key owned by a control somewhere (here, styleBindings.ts, or CONTROLLED_ELSEWHERE).
import { CORE_SCHEMA } from '../../core/coreSchema';
import { isSlowStage, paramSpec, type ParamSpec } from '../../core/params';

export type ParamFolder = 'Parameterization' | 'Strands' | 'Distribution';

export interface ParamControl {
  key: string;
  folder: ParamFolder;
  label: string;
  /** The slider's [min, max, step] for number and integer keys (inside the core's range). */
  span?: readonly [number, number, number];
  /** Ramps: the editor's title and its x axis (t along the strand, r over the cross-section). */
  title?: string;
  axis?: 't' | 'r';
  /** Starts in the folder's "advanced" sub-folder (closed). */
  advanced?: boolean;
}

/** In panel order. Labels follow groom tools and the paper. */
export const PARAM_CONTROLS: readonly ParamControl[] = [
  { key: 'isolines', folder: 'Parameterization', label: 'isolines', span: [4, 128, 1] },
  { key: 'spacing', folder: 'Parameterization', label: 'spacing' },
  { key: 'lambda', folder: 'Parameterization', label: 'λ (polygon stiffness)', span: [0, 10, 0.05] },
  { key: 'field', folder: 'Parameterization', label: 'field' },
  { key: 'flipAll', folder: 'Parameterization', label: 'flip every root' },
  { key: 'nev', folder: 'Parameterization', label: 'eigenpairs solved', span: [2, 10, 1], advanced: true },
  { key: 'denseValues', folder: 'Parameterization', label: 'medial path samples', span: [16, 256, 1], advanced: true },
  { key: 'maxTurnDegrees', folder: 'Parameterization', label: 'auto isolines: max turn (°)', span: [1, 90, 1], advanced: true },
  { key: 'limits.tubeVertices', folder: 'Parameterization', label: 'limit: vertices per tube', span: [1000, 1000000, 1000], advanced: true },
  { key: 'hairsPerTube', folder: 'Strands', label: 'hairs per tube', span: [1, 20000, 1] },
  { key: 'pointsPerRing', folder: 'Strands', label: 'points per ring', span: [4, 64, 1] },
  { key: 'smoothing.iterations', folder: 'Strands', label: 'smoothing iterations', span: [0, 20, 1] },
  { key: 'smoothing.strength', folder: 'Strands', label: 'smoothing strength', span: [0, 1, 0.01] },
  { key: 'project', folder: 'Strands', label: 'project onto surface' },
  { key: 'seed', folder: 'Strands', label: 'seed', span: [0, 99999, 1] },
  { key: 'upsample', folder: 'Strands', label: 'upsample', span: [1, 8, 1] },
  { key: 'rootWidth', folder: 'Strands', label: 'root width (mesh units)', span: [0.0005, 0.1, 0.0005] },
  { key: 'limits.strandMemory', folder: 'Strands', label: 'limit: strand memory (GB)', span: [0.1, 2, 0.1], advanced: true },
  { key: 'taper', folder: 'Strands', label: 'taper', title: 'width along the strand (root → tip)', axis: 't' },
  { key: 'density', folder: 'Distribution', label: 'density', title: 'density over radius (axis → surface)', axis: 'r' },
  { key: 'jitter', folder: 'Distribution', label: 'jitter', span: [0, 1, 0.01] },
];

/** Schema keys without a slider of their own, and the control that owns each. */
export const CONTROLLED_ELSEWHERE: Readonly<Record<string, string>> = {
  flip: 'click a tube: the tube card\'s "flip root"',
  'fracture.tubeCells': 'the Fracture folder\'s "cells, selected tube" (and its "use the groom\'s cells")',
  'fracture.sites': 'the Fracture folder\'s "sites [[x, y], …]" text field',
  geodesic: 'the education mode turns it on for Figure 3 (it only adds a debug layer)',
};

export function specOf(control: ParamControl): ParamSpec {
  return paramSpec(CORE_SCHEMA, control.key);
}

/** A change of this key re-runs the parameterization (eigen solve, isolines): regroom on release, not mid-drag. */
export function isSlowKey(key: string): boolean {
  return isSlowStage(paramSpec(CORE_SCHEMA, key).stage);
}
