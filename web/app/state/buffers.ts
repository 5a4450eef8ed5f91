// Helpers over groom results used by the app shell: the hair of the tubes streamed so far (progressive display)
// and the automation stats record. Concatenation itself is the core's (core/strandBuffers.ts).
import { frameOf, type GroomFrame } from '../../core/frame';
import type { GroomResult } from '../../core/groomService';
import type { StrandBuffers } from '../../core/session';
import { allocateBuffer, expectedLength, STRAND_BUFFER_NAMES } from '../../core/strandBuffers';

/**
 * The hair of the tubes streamed so far, appended as they arrive into buffers that grow by doubling, so showing
 * it again after each tube costs nothing but views (concatenating every tube again per partial frame was
 * quadratic: 34 s of main thread over a 1,000-tube groom). In arrival order: the complete result replaces it.
 */
export class StreamedHair {
  private arrays = {} as Record<keyof StrandBuffers, Float32Array | Uint32Array>;
  private strands = 0;
  private pointCount = 0;
  private strandCapacity = 0;
  private pointCapacity = 0;

  constructor() {
    this.clear();
  }

  clear(): void {
    this.strands = this.pointCount = 0;
    this.grow(0, 0);
  }

  get points(): number {
    return this.pointCount;
  }

  append(b: StrandBuffers): void {
    const S = Math.max(0, b.offsets.length - 1);
    const P = b.positions.length / 3;
    if (this.strands + S > this.strandCapacity || this.pointCount + P > this.pointCapacity) {
      this.grow(Math.max(2 * this.strandCapacity, this.strands + S), Math.max(2 * this.pointCapacity, this.pointCount + P));
    }
    for (const name of STRAND_BUFFER_NAMES) {
      if (name === 'offsets') continue;
      this.arrays[name].set(b[name].subarray(0, expectedLength(name, S, P)), expectedLength(name, this.strands, this.pointCount));
    }
    const offsets = this.arrays.offsets;
    const first = b.offsets.length > 0 ? b.offsets[0] : 0;
    for (let k = 1; k < b.offsets.length; k++) offsets[this.strands + k] = this.pointCount + b.offsets[k] - first;
    this.strands += S;
    this.pointCount += P;
  }

  /** The hair so far, as views (valid until the next append or clear). */
  view(): StrandBuffers {
    const out = {} as Record<keyof StrandBuffers, Float32Array | Uint32Array>;
    for (const name of STRAND_BUFFER_NAMES) out[name] = this.arrays[name].subarray(0, expectedLength(name, this.strands, this.pointCount));
    return out as unknown as StrandBuffers;
  }

  private grow(strands: number, points: number): void {
    const old = this.arrays;
    for (const name of STRAND_BUFFER_NAMES) {
      const next = allocateBuffer(name, expectedLength(name, strands, points));
      if (old[name]) next.set(old[name].subarray(0, expectedLength(name, this.strands, this.pointCount)));
      this.arrays[name] = next;
    }
    this.strandCapacity = strands;
    this.pointCapacity = points;
  }
}

/** window.hairtubes.stats (see automation.ts). */
export interface AutomationStats {
  tubes: number;
  groomedTubes: number;
  strands: number;
  points: number;
  errors: Array<{ tube: number; code: string; message: string }>;
  ms: { operators: number; field: number; rings: number; strands: number; buffers: number; wall: number };
  checksum: string;
  /** world = origin + scale · (positions, widths); the identity for every ordinary mesh (core/frame.ts). */
  frame: GroomFrame;
  /**
   * How this groom's hair reached the screen: 'gpu' when it was first drawn from its descriptions expanded by the
   * shader while the exact strands were made (a restyle: docs/method.md §12d), 'cpu' otherwise; `preview` says
   * how a preview went, wherever it was expanded (on a software rasterizer: the CPU, preview.on 'cpu').
   * transferBytes: what the workers posted for the groom, descriptions included. The exact strands replace the
   * preview on screen when they arrive; `checksum` is always theirs.
   */
  display: { path: 'gpu' | 'cpu'; transferBytes: number; preview: DisplayPreview | null };
}

/** A groom's GPU preview as it was shown (AutomationStats.display.preview). */
export interface DisplayPreview {
  /** From the groom's start to the preview on screen. */
  ms: number;
  /** From the groom's start to every tube's descriptions at the page (the workers' part of `ms`). */
  describedMs: number;
  /** Bytes the workers posted for the descriptions. */
  transferBytes: number;
  /** Strands and points expanded (the shown strands). */
  strands: number;
  points: number;
  /** Bytes uploaded to the GPU (the packed descriptions). */
  uploadBytes: number;
  /** Main-thread milliseconds of packing, upload and the expansion call (on the CPU: the whole expansion). */
  gpuMs: number;
  /** Where the points were computed: a vertex shader, or the CPU (a software rasterizer: HairView.expandOnCpu). */
  on: 'gpu' | 'cpu';
  /**
   * The strands on screen at `ms`: all of `strands` but for a CPU expansion of more lines than a software frame
   * draws, which puts up that frame's strands first and the rest between frames (HairView.firstFrameSegments).
   */
  firstStrands: number;
}

export function automationStats(result: GroomResult, wallMs: number, preview: DisplayPreview | null = null): AutomationStats {
  const { stats } = result;
  const sum = { operators: 0, field: 0, rings: 0, strands: 0 };
  const errors: AutomationStats['errors'] = [];
  for (const t of stats.tubes) {
    sum.operators += t.ms?.operators ?? 0;
    sum.field += t.ms?.field ?? 0;
    sum.rings += t.ms?.rings ?? 0;
    sum.strands += t.ms?.strands ?? 0;
    if (t.status !== 'ok') errors.push({ tube: t.id, code: t.status, message: t.message ?? t.status });
  }
  for (const crash of result.crashes) {
    if (!errors.some((e) => e.tube === crash.tube)) errors.push({ tube: crash.tube, code: 'worker-crash', message: crash.message });
  }
  errors.sort((a, b) => a.tube - b.tube);
  return {
    tubes: stats.totals.tubes,
    groomedTubes: stats.totals.groomed,
    strands: stats.totals.strands,
    points: stats.totals.points,
    errors,
    ms: { ...sum, buffers: stats.totals.ms.buffers ?? 0, wall: wallMs },
    checksum: stats.checksum,
    frame: frameOf(stats),
    display: { path: preview?.on === 'gpu' ? 'gpu' : 'cpu', transferBytes: result.transferBytes ?? 0, preview },
  };
}
