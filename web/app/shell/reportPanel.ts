// The validation report of the loaded mesh (ValidationReport from the core) plus the per-tube errors of the last
// groom: what was cleaned, the face kinds, boundary loops, warnings (the file's own, then each tube's), every tube
// that was skipped and why, and the tube classes (the groom's, once there is one).
import type { ValidationReport, TubeStats } from '../../core/session';
import { clear, el, fmtCount, row } from './dom';

export interface FaceKinds { tri: number; quad: number; ngon: number }

export function faceKinds(report: ValidationReport): FaceKinds {
  const out = { tri: 0, quad: 0, ngon: 0 };
  for (const tube of report.tubes) {
    for (const [size, count] of Object.entries(tube.faceSizes)) {
      const n = Number(size);
      if (n === 3) out.tri += count; else if (n === 4) out.quad += count; else out.ngon += count;
    }
  }
  return out;
}

/**
 * The report with each groomed tube's class from its stats: the load-time report only guesses from topology (one
 * boundary loop is "unknown": a card or a closed tip), the groom's field decides it.
 */
export function withGroomClasses(report: ValidationReport, tubeStats: readonly TubeStats[]): ValidationReport {
  if (tubeStats.length === 0) return report;
  const decided = new Map(tubeStats.map((t) => [t.id, t.class]));
  return { ...report, tubes: report.tubes.map((t) => ({ ...t, class: decided.get(t.id) ?? t.class })) };
}

export class ReportPanel {
  readonly dom = el('section', 'report-panel');
  private body = el('div', 'report-body');
  private title = el('button', 'panel-title', 'Validation report');
  private open = false;

  constructor() {
    this.title.type = 'button';
    this.title.setAttribute('aria-expanded', 'false');
    this.title.addEventListener('click', () => this.setOpen(!this.open));
    this.dom.append(this.title, this.body);
    this.setOpen(false);
  }

  setOpen(open: boolean): void {
    this.open = open;
    this.body.hidden = !open;
    this.title.setAttribute('aria-expanded', String(open));
    this.dom.classList.toggle('open', open);
  }

  show(name: string, report: ValidationReport | null, tubeStats: TubeStats[] = []): void {
    clear(this.body);
    if (!report) {
      this.body.append(el('p', 'muted', 'No mesh loaded.'));
      return;
    }
    const vertices = report.tubes.reduce((a, t) => a + t.vertices, 0);
    const faces = report.tubes.reduce((a, t) => a + t.faces, 0);
    const kinds = faceKinds(report);
    const loops = report.tubes.reduce((a, t) => a + t.boundaryLoops.length, 0);
    const failed = tubeStats.filter((t) => t.status !== 'ok');
    const warned = report.tubes.filter((t) => t.warnings.length > 0);
    // The reader's, for the whole file (ignored lines, dropped UVs): no tube to list them under.
    const meshWarnings = report.warnings ?? [];
    this.title.textContent = `Validation report — ${name}` + (failed.length ? ` (${failed.length} skipped)` : '');
    this.dom.classList.toggle('has-errors', failed.length > 0);

    const summary = el('div', 'report-summary');
    summary.append(
      row('tubes', fmtCount(report.tubes.length)),
      row('vertices', fmtCount(vertices)),
      row('faces', fmtCount(faces)),
      row('triangles / quads / n-gons', `${fmtCount(kinds.tri)} / ${fmtCount(kinds.quad)} / ${fmtCount(kinds.ngon)}`),
      row('boundary loops', fmtCount(loops)),
    );
    const c = report.clean;
    const cleaned: Array<[string, number]> = [
      ['input vertices', c.inputVertices], ['input faces', c.inputFaces], ['welded vertices', c.weldedVertices],
      ['repeated corners removed', c.repeatedCornersRemoved], ['collapsed faces dropped', c.collapsedFacesDropped],
      ['degenerate faces dropped', c.degenerateFacesDropped], ['unreferenced vertices dropped', c.unreferencedVerticesDropped],
      ['non-finite vertices', c.nonFiniteVertices],
    ];
    const cleanBox = el('details', 'report-clean');
    cleanBox.append(el('summary', undefined, 'cleaning'));
    for (const [label, value] of cleaned) cleanBox.append(row(label, fmtCount(value)));
    this.body.append(summary, cleanBox);

    if (failed.length > 0) {
      const box = el('div', 'report-errors');
      box.append(el('h4', undefined, `Skipped tubes (${failed.length})`));
      const list = el('ul');
      for (const t of failed) {
        const item = el('li');
        item.append(el('strong', undefined, `tube ${t.id}`), el('span', 'code', ` ${t.status} `), el('span', undefined, t.message ?? ''));
        list.append(item);
      }
      box.append(list);
      this.body.append(box);
    }
    if (warned.length > 0 || meshWarnings.length > 0) {
      const box = el('details', 'report-warnings');
      const count = meshWarnings.length + warned.reduce((a, t) => a + t.warnings.length, 0);
      box.append(el('summary', undefined, `Warnings (${count})`));
      const list = el('ul');
      for (const w of meshWarnings) list.append(el('li', 'mesh-warning', `file: ${w}`));
      for (const t of warned) for (const w of t.warnings) list.append(el('li', undefined, `tube ${t.id}: ${w}`));
      box.append(list);
      if (warned.length + (meshWarnings.length > 0 ? 1 : 0) <= 3) box.open = true;
      this.body.append(box);
    }
    const classes = new Map<string, number>();
    for (const t of withGroomClasses(report, tubeStats).tubes) classes.set(t.class, (classes.get(t.class) ?? 0) + 1);
    this.body.append(row('classes', [...classes].map(([k, v]) => `${k} ${v}`).join(', ')));
  }
}
