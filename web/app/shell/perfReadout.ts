// The performance readout: ms per stage of the last groom (summed over tubes, so with several workers the sum
// exceeds the wall time), the groom's wall time, strands, points, the display path (a GPU preview's time, or the
// core's points) and the bytes the workers posted, and the viewport's frame rate.
import type { AutomationStats } from '../state/buffers';
import { el, fmtCount, fmtMs } from './dom';

export class PerfReadout {
  readonly dom = el('div', 'perf-readout');
  private stages = el('div', 'perf-stages');
  private totals = el('div', 'perf-totals');
  private fps = el('span', 'perf-fps', '– fps');
  private note = el('span', 'perf-note');

  constructor(workers: number) {
    this.dom.title = `Stage times are summed over tubes across ${workers} worker(s); wall is the time from request to hair.`;
    this.dom.append(this.totals, this.stages, this.fps, this.note);
    this.update(null);
  }

  update(stats: AutomationStats | null): void {
    if (!stats) {
      this.totals.textContent = 'no groom yet';
      this.stages.textContent = '';
      return;
    }
    // Which path drew the groom first (docs/method.md §12d): its descriptions on the GPU, or the core's points.
    const preview = stats.display.preview;
    const path = preview ? `gpu preview ${fmtMs(preview.ms)}` : 'cpu';
    this.totals.textContent = `${fmtCount(stats.strands)} strands · ${fmtCount(stats.points)} points · wall ${fmtMs(stats.ms.wall)} · ${path} · ${(stats.display.transferBytes / 1e6).toFixed(1)} MB posted`;
    const m = stats.ms;
    this.stages.textContent = `operators ${fmtMs(m.operators)} · field ${fmtMs(m.field)} · rings ${fmtMs(m.rings)} · strands ${fmtMs(m.strands)} · buffers ${fmtMs(m.buffers)}`;
  }

  /** A transient note (e.g. export progress); '' clears it. */
  setNote(text: string): void {
    this.note.textContent = text;
  }

  setFps(fps: number): void {
    this.fps.textContent = fps > 0 ? `${fps} fps` : 'idle (renders on change)';
  }
}
