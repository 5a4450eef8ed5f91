// What the viewer displays and how: its settings and the data its layers draw from. The viewer owns these types;
// the app's state (app/state) holds values of them and the link schema (app/link) validates them.
import type { LoadResult, TubeResult } from '../core/groomService';
import type { StrandBuffers } from '../core/session';

export type DisplayMode = 'fast' | 'shaded';
export type MeshDisplay = 'hidden' | 'wireframe' | 'translucent';
/**
 * Where each strand's colour comes from (strandColors.ts has the formulas): the root → tip gradient alone;
 * the mesh's vertex colours or a dropped texture at the root, shaded by the gradient's brightness; or a palette
 * over clump ids (shows fracture cells and clumps on any renderer).
 */
export type ColorSource = 'gradient' | 'mesh' | 'texture' | 'clump';

export interface DisplaySettings {
  mode: DisplayMode;
  /** Percentage of strands shown (a stable subset, see displaySubset.ts). */
  percent: number;
  rootColor: string;
  tipColor: string;
  colorSource: ColorSource;
  /** Width multiplier over the core's per-point width (shaded mode); fast mode draws 1-pixel lines. */
  width: number;
  /** Minimum ribbon width in pixels (shaded mode). */
  minPixels: number;
  mesh: MeshDisplay;
  fieldColors: boolean;
  isolines: boolean;
  rings: boolean;
  medialAxes: boolean;
  rootTipMarkers: boolean;
  /** Fracture: each cell's outline on the cross-section that defines the pattern (only there when fracture is on). */
  fracturePattern: boolean;
  /** Fracture: every sub-tube's rings, coloured by cell. */
  subTubes: boolean;
}

/**
 * Where a preview's t comes from (docs/method.md §12d): 'kept', the hair on screen's (a restyle keeps the strands);
 * 'strays', the same but summed again from the description for the strands that were strays changing length on
 * screen; 'all', summed for every strand (new strands of the same layout: a density or seed change).
 */
export type PreviewTimes = 'kept' | 'strays' | 'all';

/** The education mode's steps: Figure 2 (a)–(f), Figure 3, Figure 5 of the paper, then the segmentation of branching
 * tubes (beyond the paper, docs/method.md §3b). */
export const EDUCATION_STEPS = ['off', 'a', 'b', 'c', 'd', 'e', 'f', 'fig3', 'fig5', 'seg'] as const;
export type EducationStep = (typeof EDUCATION_STEPS)[number];

export type MeshData = LoadResult['mesh'];
export type TubeDebug = NonNullable<TubeResult['debug']>;
export interface TubeLayers { tube: number; debug: TubeDebug }

/** What the education layers draw from (app/education/educationData.ts implements it). */
export interface EducationSource {
  readonly mesh: MeshData | null;
  readonly buffers: StrandBuffers | null;
  /** Bumped whenever anything changes. */
  readonly version: number;
  /** The layers of one tube (tube ≥ 0) or of every tube (−1). */
  tubes(selected: number): TubeLayers[];
  field(): Float32Array | null;
  geodesic(): Float32Array | null;
  /** Per clean vertex: its segment of a branching tube, NaN elsewhere; null without a mesh. */
  segment(): Float32Array | null;
}
