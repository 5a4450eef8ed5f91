// The education mode's card, docked with the tube card and the report: ◀ step ▶, the step list, the figure title
// and caption, the measured time of the stage, and the 2D plots of Figure 3 and Figure 5. Text only (textContent),
// every control a real button; it shows what it is given and calls back, the state lives in EducationMode.
import './education.css';
import { el, row } from '../shell/dom';
import { captionFor, STEP_CAPTIONS, type ShownStep } from './educationCaptions';
import { SHOWN_STEPS, type EducationStep } from './education';
import type { StageReadout } from './educationStats';
import { drawCrossSection, type CrossSectionData } from './crossSectionPlot';
import { drawFieldDistance, type FieldDistanceData } from './fieldDistancePlot';
import type { Fig3Source } from '../../viewer/educationLayers';

export interface EducationPanelActions {
  setStep(step: EducationStep): void;
  next(): void;
  previous(): void;
  close(): void;
  toggleFig3Source(): void;
}

export interface EducationPanelContent {
  step: EducationStep;
  readout: StageReadout | null;
  fig3Source: Fig3Source;
  fig3: FieldDistanceData | null;
  fig5: CrossSectionData | null;
  /** Why a plot is empty, or what to do next. */
  note: string;
}

const PLOT_W = 278;
const PLOT_H = 168;

/** "(a) field", "Fig. 3 …" for the step list. */
function stepLabel(step: ShownStep): string {
  const c = STEP_CAPTIONS[step];
  const tag = step.startsWith('fig') ? c.figure.replace('Figure ', 'Fig. ') : `(${step})`;
  return `${tag} ${c.short}`;
}

export class EducationPanel {
  readonly dom = el('section', 'edu-panel');
  private readonly position = el('span', 'edu-position');
  private readonly prev = el('button', 'edu-nav', '◀');
  private readonly next = el('button', 'edu-nav', '▶');
  private readonly list = el('ol', 'edu-steps');
  private readonly stepButtons = new Map<ShownStep, HTMLButtonElement>();
  private readonly figure = el('h4', 'edu-figure');
  private readonly caption = el('p', 'edu-caption');
  private readonly readout = el('div', 'edu-readout');
  private readonly toggle = el('button', 'edu-toggle');
  private readonly canvas = el('canvas', 'edu-plot');
  private readonly note = el('p', 'edu-note muted');

  constructor(actions: EducationPanelActions) {
    this.dom.hidden = true;
    this.dom.setAttribute('aria-label', 'Step through the method');
    const head = el('div', 'edu-head');
    const title = el('h3', undefined, 'Learn the method');
    const close = el('button', 'card-close', '×');
    close.type = 'button';
    close.setAttribute('aria-label', 'Close the step-through');
    close.addEventListener('click', () => actions.close());
    head.append(title, close);

    const nav = el('div', 'edu-navbar');
    for (const [button, label, act] of [[this.prev, 'Previous step', actions.previous], [this.next, 'Next step', actions.next]] as const) {
      button.type = 'button';
      button.setAttribute('aria-label', label);
      button.title = `${label} (${label.startsWith('Prev') ? '←' : '→'})`;
      button.addEventListener('click', () => act());
    }
    nav.append(this.prev, this.position, this.next);

    this.list.setAttribute('aria-label', 'Steps');
    for (const step of SHOWN_STEPS) {
      const item = el('li');
      const button = el('button', 'edu-step', stepLabel(step));
      button.type = 'button';
      button.addEventListener('click', () => actions.setStep(step));
      this.stepButtons.set(step, button);
      item.append(button);
      this.list.append(item);
    }

    const text = el('div', 'edu-text');
    text.setAttribute('aria-live', 'polite');
    text.append(this.figure, this.caption);
    this.toggle.type = 'button';
    this.toggle.addEventListener('click', () => actions.toggleFig3Source());
    this.canvas.width = PLOT_W;
    this.canvas.height = PLOT_H;
    this.canvas.setAttribute('role', 'img');
    this.dom.append(head, nav, this.list, text, this.readout, this.toggle, this.canvas, this.note);
  }

  show(content: EducationPanelContent): void {
    const caption = captionFor(content.step);
    if (!caption || content.step === 'off') { this.hide(); return; }
    const step = content.step;
    this.dom.hidden = false;
    this.dom.dataset.step = step;
    const index = SHOWN_STEPS.indexOf(step);
    this.position.textContent = `${stepLabel(step)} · ${index + 1} / ${SHOWN_STEPS.length}`;
    this.prev.disabled = index <= 0;
    this.next.disabled = index >= SHOWN_STEPS.length - 1;
    for (const [s, button] of this.stepButtons) {
      if (s === step) button.setAttribute('aria-current', 'step'); else button.removeAttribute('aria-current');
    }
    this.figure.textContent = `${caption.figure} — ${caption.title}`;
    this.caption.textContent = caption.caption;

    this.readout.replaceChildren();
    if (content.readout) {
      this.readout.append(el('div', 'edu-scope', `measured, ${content.readout.scope}`));
      for (const r of content.readout.rows) this.readout.append(row(r.label, r.value));
    }

    this.toggle.hidden = step !== 'fig3';
    if (step === 'fig3') {
      const geodesic = content.fig3Source === 'geodesic';
      this.toggle.textContent = geodesic ? 'Mesh shows: geodesic distance (B) — show Fiedler field' : 'Mesh shows: Fiedler field (A) — show geodesic distance';
      this.toggle.setAttribute('aria-pressed', String(geodesic));
    }
    this.drawPlot(content);
    this.note.textContent = content.note;
    this.note.hidden = content.note === '';
  }

  /** Move keyboard focus into the card (its first enabled arrow button). */
  focus(): void {
    (this.next.disabled ? this.prev : this.next).focus();
  }

  hide(): void {
    this.dom.hidden = true;
    delete this.dom.dataset.step;
  }

  private drawPlot(content: EducationPanelContent): void {
    const plot = content.step === 'fig3' ? content.fig3 : content.step === 'fig5' ? content.fig5 : null;
    this.canvas.hidden = !plot;
    if (!plot) return;
    // Backing store at the device's pixel ratio, drawn in CSS pixels.
    const dpr = Math.min(3, globalThis.devicePixelRatio || 1);
    if (this.canvas.width !== Math.round(PLOT_W * dpr)) {
      this.canvas.width = Math.round(PLOT_W * dpr);
      this.canvas.height = Math.round(PLOT_H * dpr);
    }
    const ctx = this.canvas.getContext('2d');
    if (!ctx) return;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    if ('spearman' in plot) {
      drawFieldDistance(ctx, plot, PLOT_W, PLOT_H);
      this.canvas.setAttribute('aria-label',
        `Tube ${plot.tube}: ${plot.x.length} vertices, field against normalized geodesic distance; Spearman rank correlation ${plot.spearman.toFixed(4)}.`);
    } else {
      drawCrossSection(ctx, plot, PLOT_W, PLOT_H);
      this.canvas.setAttribute('aria-label',
        `Tube ${plot.tube}: ${plot.strands} strands in the cross-section disc (${plot.outerCount} outer), the density ramp, and the radial histogram against the expected counts.`);
    }
  }
}
