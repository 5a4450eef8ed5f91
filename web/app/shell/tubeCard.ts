// The selected tube's diagnostics (class, field source, eigenvalues, rings, strands, warnings, ms per stage) and
// its "Flip root" button (toggles the id in params.flip; the core re-runs only rings and strands), and its style
// and fracture figures (strays, sub-tubes, which cell count applies: the Fracture folder edits it).
import type { TubeReport, TubeStats } from '../../core/session';
import { el, fmtCount, fmtMs, row } from './dom';

export class TubeCard {
  readonly dom = el('aside', 'tube-card');
  private body = el('div', 'tube-card-body');
  private titleText = el('h3', undefined, 'Tube');
  readonly flipButton = el('button', 'flip-button', 'Flip root');
  private closeButton = el('button', 'card-close', '×');

  constructor(onFlip: (tube: number) => void, onClose: () => void) {
    this.flipButton.type = 'button';
    this.closeButton.type = 'button';
    this.closeButton.setAttribute('aria-label', 'Deselect tube');
    this.flipButton.addEventListener('click', () => {
      const tube = Number(this.dom.dataset.tube);
      if (Number.isInteger(tube) && tube >= 0) onFlip(tube);
    });
    this.closeButton.addEventListener('click', onClose);
    const head = el('div', 'tube-card-head');
    head.append(this.titleText, this.closeButton);
    this.dom.append(head, this.body, this.flipButton);
    this.dom.hidden = true;
  }

  /** `fracture`: the cell count that applies to this tube and whether it is the tube's own override. */
  show(tube: number, stats: TubeStats | undefined, report: TubeReport | undefined, flipped: boolean,
    fracture?: { enabled: boolean; cells: number; override: boolean }): void {
    if (tube < 0) { this.dom.hidden = true; return; }
    this.dom.hidden = false;
    this.dom.dataset.tube = String(tube);
    this.titleText.textContent = `Tube ${tube}`;
    this.body.replaceChildren();
    const ok = stats?.status === 'ok';
    this.dom.classList.toggle('failed', !!stats && !ok);
    if (stats && !ok) this.body.append(el('p', 'tube-error', `${stats.status}: ${stats.message ?? ''}`));
    this.body.append(
      row('class', stats?.class ?? report?.class ?? '–'),
      row('vertices / faces', `${fmtCount(stats?.vertices ?? report?.vertices)} / ${fmtCount(stats?.faces ?? report?.faces)}`),
      row('boundary loops', report ? String(report.boundaryLoops.length) : '–'),
      row('field', stats?.field ?? 'none'),
      row('eigenvalues', stats && stats.eigenvalues.length ? stats.eigenvalues.map((v) => v.toPrecision(4)).join(', ') : '– (harmonic: no eigen solve)'),
      row('root', (stats?.flipped ?? false) ? 'flipped' : 'auto', 'kv'),
      row('rings', fmtCount(stats?.rings)),
      row('strands', fmtCount(stats?.strands)),
      row('points', fmtCount(stats?.points)),
      row('strays', fmtCount(stats?.strays)),
    );
    if (fracture?.enabled) {
      this.body.append(
        row('fracture cells', `${fracture.cells} (${fracture.override ? 'this tube' : 'groom'})`),
        row('sub-tubes', fmtCount(stats?.subTubes)),
      );
    }
    if (stats?.diagnostics) {
      const d = stats.diagnostics;
      this.body.append(
        row('ring spacing CV', d.spacingCV.toFixed(3)),
        row('max twist', `${d.maxTwistDegrees.toFixed(2)}°`),
        row('dropped open isolines', String(d.droppedOpenIsolines)),
        row('interpolated rings', String(d.interpolatedRings)),
      );
    }
    if (stats) {
      const ms = el('div', 'tube-ms');
      ms.append(
        row('operators', fmtMs(stats.ms.operators)), row('field', fmtMs(stats.ms.field)),
        row('rings', fmtMs(stats.ms.rings)), row('strands', fmtMs(stats.ms.strands)),
        row('style', fmtMs(stats.ms.style)),
      );
      this.body.append(el('h4', undefined, 'time per stage'), ms);
    }
    const warnings = [...(report?.warnings ?? []), ...(stats?.warnings ?? [])];
    if (warnings.length) {
      const list = el('ul', 'tube-warnings');
      for (const w of new Set(warnings)) list.append(el('li', undefined, w));
      this.body.append(el('h4', undefined, 'warnings'), list);
    }
    this.flipButton.textContent = flipped ? 'Unflip root (restore auto)' : 'Flip root';
    this.flipButton.disabled = false;
  }

  hide(): void {
    this.dom.hidden = true;
  }
}
