// Shown while a groom runs: tubes done / total, the current stage, and a Cancel button.
import type { GroomProgress } from '../../core/groomService';
import { el } from './dom';

export class ProgressBar {
  readonly dom = el('div', 'groom-progress');
  private label = el('span', 'progress-label', 'grooming…');
  private bar = el('progress', 'progress-bar');
  readonly cancelButton = el('button', 'cancel-button', 'Cancel');
  private showTimer = 0;

  constructor(onCancel: () => void) {
    this.cancelButton.type = 'button';
    this.cancelButton.addEventListener('click', onCancel);
    this.bar.max = 1;
    this.bar.value = 0;
    this.dom.append(this.label, this.bar, this.cancelButton);
    this.dom.hidden = true;
  }

  /** Shown only when a groom takes more than a moment, so slider drags don't flash it. */
  start(): void {
    this.label.textContent = 'grooming…';
    this.bar.removeAttribute('value');
    window.clearTimeout(this.showTimer);
    this.showTimer = window.setTimeout(() => { this.dom.hidden = false; }, 250);
  }

  update(p: GroomProgress): void {
    const stage = p.stage ? ` · ${p.stage}${p.tube !== undefined ? ` (tube ${p.tube})` : ''}` : '';
    this.label.textContent = `${p.done} / ${p.total} tubes${stage}`;
    this.bar.max = Math.max(1, p.total);
    this.bar.value = p.done;
  }

  stop(): void {
    window.clearTimeout(this.showTimer);
    this.dom.hidden = true;
  }
}
