// The ramp editor: a canvas curve over [0, 1] — the density ramp over the cross-section radius r (0 = medial axis,
// 1 = tube surface) by default, or any other ramp (style profiles over t) with its own axis labels and presets —
// drawn from rampModel.evaluate (the core's formula). Drag a key; double-click (or click on the curve) to add one;
// right-click a key, or select it and press Delete/Backspace, to remove it. The end keys are pinned in x.
// Built with DOM APIs only; labels use textContent.
import {
  addKey, addKeyOnCurve, evaluate, moveKey, preset, removeKey, setInterp,
  type Interp, type PresetName, PRESETS, type Ramp,
} from './rampModel';

export interface RampWidgetOptions {
  title?: string;
  /** Labels under the curve: left end, middle, right end (default: the density ramp's radius axis). */
  axis?: readonly [string, string, string];
  /** Short names of x and y in the selected key's readout (default 'r', 'ρ'). */
  xName?: string;
  yName?: string;
  /** Preset buttons (default: the density presets). */
  presets?: Readonly<Record<string, Ramp>>;
  /** Called on every edit while dragging (coalesce downstream). */
  onInput: (ramp: Ramp) => void;
  /** Called when an edit is finished (pointer up, add, remove, preset, interp). */
  onCommit?: (ramp: Ramp) => void;
}

const HEIGHT = 120;
const PAD = 8;
const HIT = 8; // px

export class RampWidget {
  readonly dom: HTMLDivElement;
  private canvas: HTMLCanvasElement;
  private interpSelect: HTMLSelectElement;
  private ramp: Ramp;
  private selected = -1;
  private dragging = -1;
  private hover = -1;
  private resizeObserver: ResizeObserver | null = null;

  constructor(initial: Ramp, private options: RampWidgetOptions) {
    this.ramp = initial;
    this.dom = document.createElement('div');
    this.dom.className = 'ramp-widget';

    const header = document.createElement('div');
    header.className = 'ramp-header';
    const title = document.createElement('span');
    title.className = 'ramp-title';
    title.textContent = options.title ?? 'density over radius';
    header.append(title);

    this.interpSelect = document.createElement('select');
    this.interpSelect.title = 'Interpolation between keys';
    for (const value of ['linear', 'smooth'] as Interp[]) {
      const option = document.createElement('option');
      option.value = value;
      option.textContent = value === 'smooth' ? 'smooth (monotone)' : 'linear';
      this.interpSelect.append(option);
    }
    this.interpSelect.addEventListener('change', () => {
      this.commit(setInterp(this.ramp, this.interpSelect.value as Interp));
    });
    header.append(this.interpSelect);
    this.dom.append(header);

    this.canvas = document.createElement('canvas');
    this.canvas.className = 'ramp-canvas';
    this.canvas.tabIndex = 0;
    this.canvas.height = HEIGHT;
    this.canvas.setAttribute('role', 'img');
    this.canvas.setAttribute('aria-label', `${options.title ?? 'Density ramp'}: drag keys, double-click to add, right-click or Delete to remove`);
    this.dom.append(this.canvas);

    const axis = document.createElement('div');
    axis.className = 'ramp-axis';
    for (const text of options.axis ?? ['axis (r=0)', 'radius', 'surface (r=1)']) {
      const span = document.createElement('span');
      span.textContent = text;
      axis.append(span);
    }
    this.dom.append(axis);

    const presets = document.createElement('div');
    presets.className = 'ramp-presets';
    const presetRamps: Readonly<Record<string, Ramp>> = options.presets ?? PRESETS;
    for (const name of Object.keys(presetRamps)) {
      const button = document.createElement('button');
      button.type = 'button';
      button.textContent = name;
      button.addEventListener('click', () => {
        this.selected = -1;
        const chosen = options.presets ? presetRamps[name] : preset(name as PresetName);
        this.commit({ keys: chosen.keys.map((k) => ({ ...k })), interp: chosen.interp });
      });
      presets.append(button);
    }
    this.dom.append(presets);

    this.bindEvents();
    this.set(initial);
    if (typeof ResizeObserver !== 'undefined') {
      this.resizeObserver = new ResizeObserver(() => this.draw());
      this.resizeObserver.observe(this.canvas);
    }
  }

  /** Replace the displayed ramp (from state) without notifying. */
  set(ramp: Ramp): void {
    this.ramp = ramp;
    this.interpSelect.value = ramp.interp;
    if (this.selected >= ramp.keys.length) this.selected = -1;
    this.draw();
  }

  get value(): Ramp {
    return this.ramp;
  }

  dispose(): void {
    this.resizeObserver?.disconnect();
    this.dom.remove();
  }

  // --- geometry ---------------------------------------------------------------------------------------------------

  private size(): { w: number; h: number } {
    const w = Math.max(40, this.canvas.clientWidth || 240);
    return { w, h: HEIGHT };
  }

  private toPx(x: number, y: number): [number, number] {
    const { w, h } = this.size();
    return [PAD + x * (w - 2 * PAD), h - PAD - y * (h - 2 * PAD)];
  }

  private fromPx(px: number, py: number): [number, number] {
    const { w, h } = this.size();
    return [(px - PAD) / (w - 2 * PAD), (h - PAD - py) / (h - 2 * PAD)];
  }

  private eventPos(event: MouseEvent): [number, number] {
    const rect = this.canvas.getBoundingClientRect();
    return [event.clientX - rect.left, event.clientY - rect.top];
  }

  private keyAt(px: number, py: number): number {
    let best = -1, bestD = HIT * HIT;
    this.ramp.keys.forEach((k, i) => {
      const [kx, ky] = this.toPx(k.x, k.y);
      const d = (kx - px) ** 2 + (ky - py) ** 2;
      if (d <= bestD) { bestD = d; best = i; }
    });
    return best;
  }

  private nearCurve(px: number, py: number): boolean {
    const [x] = this.fromPx(px, py);
    if (x < 0 || x > 1) return false;
    const [, cy] = this.toPx(x, evaluate(this.ramp, x));
    return Math.abs(cy - py) <= HIT * 0.75;
  }

  // --- events -------------------------------------------------------------------------------------------------------

  private bindEvents(): void {
    const c = this.canvas;
    c.addEventListener('pointerdown', (event) => {
      if (event.button !== 0) return;
      const [px, py] = this.eventPos(event);
      let index = this.keyAt(px, py);
      if (index < 0 && this.nearCurve(px, py)) {
        const [x] = this.fromPx(px, py);
        const added = addKeyOnCurve(this.ramp, x);
        if (added.index >= 0) {
          this.ramp = added.ramp;
          index = added.index;
          this.options.onInput(this.ramp);
        }
      }
      this.selected = index;
      if (index >= 0) {
        this.dragging = index;
        c.setPointerCapture(event.pointerId);
      }
      c.focus();
      this.draw();
      event.preventDefault();
    });
    c.addEventListener('pointermove', (event) => {
      const [px, py] = this.eventPos(event);
      if (this.dragging >= 0) {
        const [x, y] = this.fromPx(px, py);
        this.ramp = moveKey(this.ramp, this.dragging, x, y);
        this.options.onInput(this.ramp);
        this.draw();
        return;
      }
      const hover = this.keyAt(px, py);
      const cursor = hover >= 0 ? 'grab' : this.nearCurve(px, py) ? 'copy' : 'crosshair';
      if (hover !== this.hover || c.style.cursor !== cursor) {
        this.hover = hover;
        c.style.cursor = cursor;
        this.draw();
      }
    });
    const end = (event: PointerEvent): void => {
      if (this.dragging < 0) return;
      this.dragging = -1;
      if (c.hasPointerCapture(event.pointerId)) c.releasePointerCapture(event.pointerId);
      this.commit(this.ramp);
    };
    c.addEventListener('pointerup', end);
    c.addEventListener('pointercancel', end);
    c.addEventListener('dblclick', (event) => {
      const [px, py] = this.eventPos(event);
      if (this.keyAt(px, py) >= 0) return;
      const [x, y] = this.fromPx(px, py);
      const added = addKey(this.ramp, x, y);
      if (added.index < 0) return;
      this.selected = added.index;
      this.commit(added.ramp);
    });
    c.addEventListener('contextmenu', (event) => {
      event.preventDefault();
      const [px, py] = this.eventPos(event);
      const index = this.keyAt(px, py);
      if (index >= 0) this.remove(index);
    });
    c.addEventListener('keydown', (event) => {
      if ((event.key === 'Delete' || event.key === 'Backspace') && this.selected >= 0) {
        event.preventDefault();
        this.remove(this.selected);
      } else if (this.selected >= 0 && event.key.startsWith('Arrow')) {
        event.preventDefault();
        const k = this.ramp.keys[this.selected];
        const step = event.shiftKey ? 0.1 : 0.01;
        const dx = event.key === 'ArrowLeft' ? -step : event.key === 'ArrowRight' ? step : 0;
        const dy = event.key === 'ArrowDown' ? -step : event.key === 'ArrowUp' ? step : 0;
        this.commit(moveKey(this.ramp, this.selected, k.x + dx, k.y + dy));
      }
    });
  }

  private remove(index: number): void {
    const next = removeKey(this.ramp, index);
    if (next === this.ramp) return; // pinned end key
    this.selected = -1;
    this.commit(next);
  }

  private commit(ramp: Ramp): void {
    this.ramp = ramp;
    this.interpSelect.value = ramp.interp;
    this.draw();
    this.options.onInput(ramp);
    this.options.onCommit?.(ramp);
  }

  // --- drawing ------------------------------------------------------------------------------------------------------

  draw(): void {
    const c = this.canvas;
    const { w, h } = this.size();
    const dpr = typeof window !== 'undefined' ? window.devicePixelRatio || 1 : 1;
    if (c.width !== Math.round(w * dpr)) c.width = Math.round(w * dpr);
    if (c.height !== Math.round(h * dpr)) c.height = Math.round(h * dpr);
    const g = c.getContext('2d');
    if (!g) return;
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, w, h);
    g.fillStyle = '#16181c';
    g.fillRect(0, 0, w, h);

    // grid
    g.strokeStyle = '#2a2e35';
    g.lineWidth = 1;
    g.beginPath();
    for (let i = 0; i <= 4; i++) {
      const [x0, y0] = this.toPx(i / 4, 0);
      const [, y1] = this.toPx(i / 4, 1);
      g.moveTo(x0 + 0.5, y0); g.lineTo(x0 + 0.5, y1);
      const [gx0, gy] = this.toPx(0, i / 4);
      const [gx1] = this.toPx(1, i / 4);
      g.moveTo(gx0, gy + 0.5); g.lineTo(gx1, gy + 0.5);
    }
    g.stroke();

    // curve: one sample per pixel column, the core's evaluation
    const steps = Math.max(32, Math.round(w - 2 * PAD));
    g.beginPath();
    for (let i = 0; i <= steps; i++) {
      const x = i / steps;
      const [px, py] = this.toPx(x, evaluate(this.ramp, x));
      if (i === 0) g.moveTo(px, py); else g.lineTo(px, py);
    }
    const [ex, ey] = this.toPx(1, 0);
    const [sx] = this.toPx(0, 0);
    g.save();
    g.lineTo(ex, ey); g.lineTo(sx, ey); g.closePath();
    g.fillStyle = 'rgba(224, 170, 110, 0.16)';
    g.fill();
    g.restore();
    g.beginPath();
    for (let i = 0; i <= steps; i++) {
      const x = i / steps;
      const [px, py] = this.toPx(x, evaluate(this.ramp, x));
      if (i === 0) g.moveTo(px, py); else g.lineTo(px, py);
    }
    g.strokeStyle = '#e0aa6e';
    g.lineWidth = 2;
    g.stroke();

    // keys
    this.ramp.keys.forEach((k, i) => {
      const [px, py] = this.toPx(k.x, k.y);
      g.beginPath();
      const pinned = i === 0 || i === this.ramp.keys.length - 1;
      if (pinned) g.rect(px - 4, py - 4, 8, 8); else g.arc(px, py, 4.5, 0, Math.PI * 2);
      g.fillStyle = i === this.selected ? '#ffffff' : i === this.hover ? '#ffd9a8' : '#e0aa6e';
      g.fill();
      g.strokeStyle = '#16181c';
      g.lineWidth = 1.5;
      g.stroke();
    });
    if (this.selected >= 0 && this.selected < this.ramp.keys.length) {
      const k = this.ramp.keys[this.selected];
      g.fillStyle = '#c8ccd4';
      g.font = '10px system-ui, sans-serif';
      g.fillText(`${this.options.xName ?? 'r'} ${k.x.toFixed(2)}  ${this.options.yName ?? 'ρ'} ${k.y.toFixed(2)}`, PAD + 2, PAD + 10);
    }
  }
}
