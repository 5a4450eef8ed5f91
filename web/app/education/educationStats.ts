// The education panel's measured figures: the time of the stage a step shows, from the last groom's per-tube
// stats, summed over every tube or taken from the selected one, plus the counts that step is about.
// Times are the core's last measurement of each stage (a cached stage keeps the time it took when it ran).
import { fmtCount, fmtMs } from '../shell/dom';
import type { ShownStep } from './educationCaptions';
import type { TubeStats } from '../../core/session';

export interface ReadoutRow { label: string; value: string }
export interface StageReadout {
  /** "tube 3" or "all 60 tubes". */
  scope: string;
  rows: ReadoutRow[];
}

/** The selected tube's stats when it is in the groom, else every tube's. */
export function tubesInScope(tubes: readonly TubeStats[], selected: number): readonly TubeStats[] {
  if (selected >= 0) {
    const one = tubes.find((t) => t.id === selected);
    if (one) return [one];
  }
  return tubes;
}

/**
 * μ of the chosen eigenvector x_k, or null (harmonic field: k = −1; no field: k = 0). The eigenvalues are the
 * smallest pairs in ascending order with eigenvalues[0] ≈ 0 the constant mode (spectral.h), and x_k is column k
 * (field.cpp), so μ_k = eigenvalues[k].
 */
export function chosenEigenvalue(stats: TubeStats): number | null {
  const k = stats.chosenEigenvector;
  if (!(k >= 1) || k >= stats.eigenvalues.length) return null;
  const mu = stats.eigenvalues[k];
  return Number.isFinite(mu) ? mu : null;
}

const sum = (tubes: readonly TubeStats[], pick: (t: TubeStats) => number | undefined): number =>
  tubes.reduce((a, t) => a + (pick(t) ?? 0), 0);

const mu = (v: number): string => v.toPrecision(4);
const tubesText = (n: number): string => `${fmtCount(n)} tube${n === 1 ? '' : 's'}`;

/** The field row of step (a): μ of the chosen eigenvector, or why there is none. */
export function fieldRows(tubes: readonly TubeStats[]): ReadoutRow[] {
  if (tubes.length === 1) {
    const t = tubes[0];
    const k = t.chosenEigenvector;
    const value = chosenEigenvalue(t);
    if (k === -1) return [{ label: 'eigenvalue', value: 'harmonic field — no eigen solve' }];
    if (value === null) return [{ label: 'eigenvalue', value: t.status === 'ok' ? '–' : `no field (${t.status})` }];
    return [{ label: `eigenvalue μ of x${k}`, value: mu(value) }];
  }
  const values: number[] = [];
  const vectors = new Map<number, number>();
  let harmonic = 0;
  for (const t of tubes) {
    if (t.chosenEigenvector === -1) { harmonic++; continue; }
    const v = chosenEigenvalue(t);
    if (v === null) continue;
    values.push(v);
    vectors.set(t.chosenEigenvector, (vectors.get(t.chosenEigenvector) ?? 0) + 1);
  }
  const rows: ReadoutRow[] = [];
  if (values.length === 0) {
    rows.push({ label: 'eigenvalue', value: harmonic > 0 ? 'harmonic field — no eigen solve' : '–' });
    return rows;
  }
  const lo = Math.min(...values), hi = Math.max(...values);
  rows.push({ label: `eigenvalue μ (${tubesText(values.length)})`, value: lo === hi ? mu(lo) : `${mu(lo)} … ${mu(hi)}` });
  rows.push({
    label: 'eigenvector',
    value: [...vectors].sort((a, b) => a[0] - b[0]).map(([k, n]) => `x${k} in ${n}`).join(', '),
  });
  if (harmonic > 0) rows.push({ label: 'harmonic field', value: `${tubesText(harmonic)} (no eigen solve)` });
  return rows;
}

/**
 * The figures a step shows, for the selected tube or summed over every tube. `outerStrands`: the outer strands in
 * the same scope, counted from the buffers (the stats do not carry it), shown at (e).
 */
export function stageReadout(step: ShownStep, all: readonly TubeStats[], selected: number, outerStrands?: number): StageReadout {
  const tubes = tubesInScope(all, selected);
  const scope = tubes.length === 1 ? `tube ${tubes[0].id}` : `all ${tubesText(tubes.length)}`;
  const ms = (pick: (t: TubeStats) => number | undefined): string => fmtMs(sum(tubes, pick));
  const diag = (pick: (d: NonNullable<TubeStats['diagnostics']>) => number): string =>
    fmtCount(sum(tubes, (t) => (t.diagnostics ? pick(t.diagnostics) : 0)));
  const rows: ReadoutRow[] = [];
  switch (step) {
    case 'a':
      rows.push(
        { label: 'operators (L, M)', value: ms((t) => t.ms.operators) },
        { label: 'field', value: ms((t) => t.ms.field) },
        ...fieldRows(tubes),
      );
      break;
    case 'b':
    case 'd':
      rows.push({ label: 'rings stage', value: ms((t) => t.ms.rings) }, { label: 'rings', value: fmtCount(sum(tubes, (t) => t.rings)) });
      break;
    case 'c':
      rows.push(
        { label: 'rings stage', value: ms((t) => t.ms.rings) },
        { label: 'dropped open isolines', value: diag((d) => d.droppedOpenIsolines) },
        { label: 'interpolated rings', value: diag((d) => d.interpolatedRings) },
      );
      break;
    case 'e':
      rows.push({ label: 'strands stage', value: ms((t) => t.ms.strands) });
      if (outerStrands !== undefined) rows.push({ label: 'outer strands', value: fmtCount(outerStrands) });
      rows.push({ label: 'all strands', value: fmtCount(sum(tubes, (t) => t.strands)) });
      break;
    case 'f':
    case 'fig5':
      rows.push({ label: 'strands stage', value: ms((t) => t.ms.strands) }, { label: 'strands', value: fmtCount(sum(tubes, (t) => t.strands)) });
      break;
    case 'seg': {
      const branching = tubes.filter((t) => t.segments);
      rows.push(
        { label: 'segmentation', value: ms((t) => t.ms.segments ?? 0) },
        { label: 'branching tubes', value: fmtCount(branching.length) },
        { label: 'segments', value: fmtCount(sum(branching, (t) => t.segments!.segments.length)) },
        { label: 'junctions', value: fmtCount(sum(branching, (t) => t.segments!.junctions.length)) },
      );
      break;
    }
    case 'fig3': {
      const measured = tubes.filter((t) => t.geodesicMs !== undefined);
      rows.push(
        { label: 'geodesic (heat method)', value: measured.length ? fmtMs(sum(measured, (t) => t.geodesicMs)) : '– (not computed yet)' },
        { label: 'field', value: ms((t) => t.ms.field) },
      );
      break;
    }
  }
  const failed = tubes.filter((t) => t.status !== 'ok').length;
  if (failed > 0) rows.push({ label: 'not groomed', value: `${tubesText(failed)} (see the report)` });
  return { scope, rows };
}
