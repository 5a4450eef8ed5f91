// Pure helpers over groom results used by the app shell: the hair of the tubes streamed so far (progressive
// display) and the automation stats record. Concatenation itself is the core's (core/strandBuffers.ts).
import type { GroomResult, TubeResult } from '../../core/groomService';
import type { StrandBuffers } from '../../core/session';
import { concatBuffers } from '../../core/strandBuffers';

/** The buffers of these tube results, in tube order, skipping failed tubes. */
export function buffersOfTubes(tubes: TubeResult[]): StrandBuffers {
  return concatBuffers([...tubes].sort((a, b) => a.tube - b.tube).flatMap((t) => (t.buffers ? [t.buffers] : [])));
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
}

export function automationStats(result: GroomResult, wallMs: number): AutomationStats {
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
  };
}
