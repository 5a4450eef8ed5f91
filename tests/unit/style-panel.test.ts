// The style and fracture folders: every control edits the params path it names, within the brief's ranges, as a
// whole nested object, live while dragging and committed on release; the fracture extras (new pattern, per-tube
// cells, display toggles). lil-gui needs a DOM and the unit tests run in Node, so the folders are built against
// a fake folder with lil-gui's calling conventions (the real GUI is checked against the same interface at
// compile time: stylePanel.GuiIsFolderLike).
import { describe, expect, it } from 'vitest';
import type { GroomParams } from '../../web/core/session';
import { createRamp, type Ramp } from '../../web/app/panel/rampModel';
import { AppState, defaultDisplay, defaultParams, type ParamsChange } from '../../web/app/state/state';
import { isSlowKey } from '../../web/app/panel/paramControls';
import {
  allBindings, bindingPath, coerceNumber, FRACTURE_DISPLAY, nextPatternSeed, patchFor, STYLE_SECTIONS, tubeCellsFor,
  withTubeCells, type NumberBinding,
} from '../../web/app/panel/styleBindings';
import { installStylePanel, type ControllerLike, type FolderLike, type RampMountOptions, type SectionHost } from '../../web/app/panel/stylePanel';

/** lil-gui's controller protocol: setValue assigns and calls onChange when the value differs; release = onFinishChange. */
class FakeController implements ControllerLike {
  label = '';
  enabled = true;
  displayed = 0;
  private change?: (value: never) => void;
  private finish?: (value: never) => void;
  constructor(readonly object: Record<string, unknown>, readonly property: string, readonly range: unknown[]) {
    this.label = property;
  }
  name(name: string): this { this.label = name; return this; }
  onChange(callback: (value: never) => void): this { this.change = callback; return this; }
  onFinishChange(callback: (value: never) => void): this { this.finish = callback; return this; }
  enable(enabled = true): this { this.enabled = enabled; return this; }
  updateDisplay(): this { this.displayed++; return this; }
  get value(): unknown { return this.object[this.property]; }
  drag(value: unknown): void {
    if (this.object[this.property] === value) return;
    this.object[this.property] = value;
    this.change?.(value as never);
  }
  release(): void { this.finish?.(this.object[this.property] as never); }
  /** A boolean checkbox: setValue, then onFinishChange. */
  toggle(value: boolean): void { this.drag(value); this.release(); }
  /** A button: the function, then onChange (lil-gui's FunctionController). */
  click(): void {
    (this.object[this.property] as () => void).call(this.object);
    this.change?.(undefined as never);
  }
}

class FakeFolder implements FolderLike {
  readonly controllers: FakeController[] = [];
  readonly $children = {} as HTMLElement;
  open = true;
  constructor(readonly title: string) {}
  close(): this { this.open = false; return this; }
  add<T extends object>(object: T, property: keyof T & string, ...range: unknown[]): FakeController {
    const c = new FakeController(object as Record<string, unknown>, property, range);
    this.controllers.push(c);
    return c;
  }
}

interface FakeRamp { folder: string; options: RampMountOptions; shown: Ramp }

function setup(params: Partial<GroomParams> = {}) {
  const state = new AppState();
  Object.assign(state.params, params);
  const folders: FakeFolder[] = [];
  const refreshers: Array<() => void> = [];
  const host: SectionHost = {
    registerSection(title, build) { const f = new FakeFolder(title); folders.push(f); build(f); return f; },
    onRefresh(listener) { refreshers.push(listener); },
  };
  // As the real Panel does: every state change refreshes every control and the extensions' listeners.
  const refresh = (): void => {
    for (const f of folders) for (const c of f.controllers) c.updateDisplay();
    for (const r of refreshers) r();
  };
  state.paramsChanged.add(refresh);
  state.displayChanged.add(refresh);
  const ramps: FakeRamp[] = [];
  // The state stands in for the app's actions (the same setParams / setDisplay).
  const panel = installStylePanel(host, state, state, (folder, options) => {
    const ramp: FakeRamp = { folder: (folder as FakeFolder).title, options, shown: options.initial };
    ramps.push(ramp);
    return { set: (r) => { ramp.shown = r; } };
  });
  const changes: ParamsChange[] = [];
  state.paramsChanged.add((c) => changes.push(c));
  const displayChanges: unknown[] = [];
  state.displayChanged.add((k) => displayChanges.push(k));
  const byLabel = (folder: string, label: string): FakeController => {
    const c = folders.find((f) => f.title === folder)?.controllers.find((x) => x.label === label || x.label.startsWith(label));
    if (!c) throw new Error(`no control "${label}" in ${folder}`);
    return c;
  };
  return { state, folders, panel, ramps, changes, displayChanges, byLabel, refresh };
}

const sectionOf = (group: string): string => STYLE_SECTIONS.find((s) => s.group === group)!.title;

describe('style binding table', () => {
  it('has the four folders in panel order with groom-tool names', () => {
    expect(STYLE_SECTIONS.map((s) => s.title)).toEqual(['Clump', 'Frizz (scraggle)', 'Strays', 'Fracture']);
    expect(allBindings().map(bindingPath)).toEqual([
      'clump.count', 'clump.strength', 'clump.profile',
      'frizz.amplitude', 'frizz.frequency', 'frizz.profile',
      'strays.percent', 'strays.distribution', 'strays.amount', 'strays.noise', 'strays.length',
      'fracture.enabled', 'fracture.cells', 'fracture.seed', 'fracture.section', 'fracture.separation', 'fracture.taper',
    ]);
  });

  it('uses the UI ranges of the brief and the core ranges behind them (from the core schema)', () => {
    const ranges = Object.fromEntries(allBindings().filter((b): b is NumberBinding => b.kind === 'number')
      .map((b) => [bindingPath(b), [b.min, b.max, b.coreMax]]));
    // The core's maxima: frizz.frequency 64 and strays.amount 20 (the hand-written table said 32 and 5).
    expect(ranges).toMatchObject({
      'clump.count': [0, 64, 1024], 'clump.strength': [0, 1, 1],
      'frizz.amplitude': [0, 1, 4], 'frizz.frequency': [0, 32, 64],
      'strays.percent': [0, 20, 100], 'strays.amount': [0, 5, 20], 'strays.noise': [0, 1, 1], 'strays.length': [-0.9, 3, 3],
      'fracture.cells': [1, 32, 256], 'fracture.seed': [0, 99999, 2 ** 53 - 1], 'fracture.section': [0, 1, 1],
      'fracture.separation': [0, 0.95, 0.95], 'fracture.taper': [0, 1, 1],
    });
  });

  it('every path exists in the params with the kind its control edits', () => {
    const params = defaultParams() as unknown as Record<string, Record<string, unknown>>;
    for (const b of allBindings()) {
      const value = params[b.group][b.key];
      if (b.kind === 'number') expect(typeof value, bindingPath(b)).toBe('number');
      else if (b.kind === 'boolean') expect(typeof value, bindingPath(b)).toBe('boolean');
      else expect(Array.isArray((value as { keys: unknown }).keys), bindingPath(b)).toBe(true);
    }
  });

  it('none of them is a slow key (style and fracture never re-solve)', () => {
    for (const b of allBindings()) expect(isSlowKey(bindingPath(b)), bindingPath(b)).toBe(false);
  });

  it('patches replace the whole nested object, coerced to what the core takes', () => {
    const params = defaultParams();
    const count = allBindings().find((b) => bindingPath(b) === 'clump.count') as NumberBinding;
    const patch = patchFor(params, count, 2.6);
    expect(patch).toEqual({ clump: { ...params.clump, count: 3 } });
    expect(patch.clump).not.toBe(params.clump);
    expect(coerceNumber(count, 5000)).toBe(1024); // typed past the slider: the core's limit, not the slider's
    expect(coerceNumber(count, Number.NaN)).toBe(0);
    const length = allBindings().find((b) => bindingPath(b) === 'strays.length') as NumberBinding;
    expect(coerceNumber(length, -5)).toBe(-0.9);
    const profile = allBindings().find((b) => bindingPath(b) === 'frizz.profile')!;
    expect(patchFor(params, profile, createRamp([[0, 0.5], [1, 1]], 'smooth'))).toEqual({
      frizz: { ...params.frizz, profile: { keys: [[0, 0.5], [1, 1]], interp: 'smooth' } },
    });
  });

  it('new pattern bumps the seed; per-tube cells stay sorted and clamped', () => {
    expect(nextPatternSeed(1)).toBe(2);
    expect(nextPatternSeed(2 ** 32 - 1)).toBe(2 ** 32);  // the core takes seeds up to 2^53 − 1
    expect(nextPatternSeed(2 ** 53 - 1)).toBe(0);
    expect(withTubeCells([[7, 3]], 2, 40)).toEqual([[2, 40], [7, 3]]);
    expect(withTubeCells([[2, 40], [7, 3]], 2, 900)).toEqual([[2, 256], [7, 3]]);
    expect(withTubeCells([[2, 40], [7, 3]], 2, null)).toEqual([[7, 3]]);
    const fracture = { ...defaultParams().fracture, cells: 5, tubeCells: [[4, 9]] as Array<[number, number]> };
    expect(tubeCellsFor(fracture, 4)).toEqual({ cells: 9, override: true });
    expect(tubeCellsFor(fracture, 1)).toEqual({ cells: 5, override: false });
  });
});

describe('style panel (lil-gui protocol on a fake folder)', () => {
  it('registers the four folders through the panel seam', () => {
    const { folders } = setup();
    expect(folders.map((f) => f.title)).toEqual(['Clump', 'Frizz (scraggle)', 'Strays', 'Fracture']);
    expect(folders.map((f) => f.open)).toEqual([true, false, false, true]);
  });

  it('each slider and toggle edits exactly its path: live while dragging, committed on release', () => {
    for (const b of allBindings()) {
      if (b.kind === 'ramp') continue;
      const { state, changes, byLabel } = setup({ fracture: { ...defaultParams().fracture, enabled: true } });
      const before = structuredClone(state.params);
      const oldGroup = state.params[b.group];
      const c = byLabel(sectionOf(b.group), b.label);
      if (b.kind === 'number') expect(c.range.slice(0, 3), bindingPath(b)).toEqual([b.min, b.max, b.step]);
      const current = c.value;
      const target = b.kind === 'boolean' ? !(current as boolean)
        : b.integer ? ((current as number) + 1 <= b.max ? (current as number) + 1 : (current as number) - 1)
        : (b.min + b.max) / 2 + 0.001;
      c.drag(target);
      c.release();
      const after = state.params as unknown as Record<string, Record<string, unknown>>;
      expect(after[b.group][b.key], bindingPath(b)).toBe(target);
      expect(c.value, bindingPath(b)).toBe(target);
      // The nested object was replaced, not mutated (the old one still holds the old value).
      expect(state.params[b.group]).not.toBe(oldGroup);
      expect((oldGroup as unknown as Record<string, unknown>)[b.key]).toBe((before[b.group] as unknown as Record<string, unknown>)[b.key]);
      // Nothing else changed.
      const expected = structuredClone(before) as unknown as Record<string, Record<string, unknown>>;
      expected[b.group][b.key] = target;
      expect(state.params).toEqual(expected);
      expect(changes, bindingPath(b)).toEqual([{ keys: [b.group], live: true }, { keys: [b.group], live: false }]);
    }
  });

  it('controls read the state when it changes elsewhere (link, reset, automation)', () => {
    const { state, byLabel } = setup();
    const count = byLabel('Clump', 'count');
    state.setParams({ clump: { ...state.params.clump, count: 17 } });
    expect(count.value).toBe(17);
  });

  it('ramps: one editor per profile, live edits, commit on release, refresh pulls the state', () => {
    const { state, ramps, changes, refresh } = setup();
    expect(ramps.map((r) => [r.folder, r.options.axis])).toEqual([['Clump', 't'], ['Frizz (scraggle)', 't'], ['Strays', 'r']]);
    const strays = ramps[2];
    expect(strays.options.initial.keys.map((k) => [k.x, k.y])).toEqual(defaultParams().strays.distribution.keys);
    const edited = createRamp([[0, 0], [0.5, 0.2], [1, 1]], 'smooth');
    strays.options.onInput(edited);
    strays.options.onCommit(edited);
    expect(state.params.strays.distribution).toEqual({ keys: [[0, 0], [0.5, 0.2], [1, 1]], interp: 'smooth' });
    expect(changes).toEqual([{ keys: ['strays'], live: true }, { keys: ['strays'], live: false }]);
    state.setParams({ clump: { ...state.params.clump, profile: { keys: [[0, 1], [1, 0]], interp: 'linear' } } });
    refresh();
    expect(ramps[0].shown.keys.map((k) => [k.x, k.y])).toEqual([[0, 1], [1, 0]]);
  });

  it('new pattern bumps the fracture seed and shows it', () => {
    const { state, byLabel, changes } = setup();
    const seed = byLabel('Fracture', 'seed');
    const shown = seed.displayed;
    byLabel('Fracture', 'new pattern').click();
    expect(state.params.fracture.seed).toBe(defaultParams().fracture.seed + 1);
    expect(seed.value).toBe(state.params.fracture.seed);
    expect(seed.displayed).toBeGreaterThan(shown);
    expect(changes[0]).toEqual({ keys: ['fracture'], live: false });
  });

  it('pattern controls follow "enabled"', () => {
    const { byLabel } = setup();
    const cells = byLabel('Fracture', 'cells');
    expect(cells.enabled).toBe(false); // fracture is off by default
    byLabel('Fracture', 'enabled').toggle(true);
    expect(cells.enabled).toBe(true);
    expect(byLabel('Fracture', 'new pattern').enabled).toBe(true);
  });

  it('per-tube cells edit params.fracture.tubeCells for the selected tube', () => {
    const { state, panel } = setup({ fracture: { ...defaultParams().fracture, enabled: true, cells: 5 } });
    const perTube = panel.controllers.get('fracture.tubeCells') as FakeController;
    const clear = panel.controllers.get('fracture.clearTubeCells') as FakeController;
    expect(perTube.enabled).toBe(false);
    expect(perTube.label).toBe('cells, selected tube (none)');
    state.select(3);
    expect(perTube.enabled).toBe(true);
    expect(perTube.label).toBe('cells, tube 3');
    expect(perTube.value).toBe(5);
    perTube.drag(9);
    perTube.release();
    expect(state.params.fracture.tubeCells).toEqual([[3, 9]]);
    expect(perTube.label).toBe('cells, tube 3 (own)');
    expect(clear.enabled).toBe(true);
    state.select(1);
    expect(perTube.value).toBe(5);
    perTube.drag(2);
    expect(state.params.fracture.tubeCells).toEqual([[1, 2], [3, 9]]);
    clear.click();
    expect(state.params.fracture.tubeCells).toEqual([[3, 9]]);
    state.select(-1);
    perTube.drag(7); // no tube: ignored
    expect(state.params.fracture.tubeCells).toEqual([[3, 9]]);
  });

  it('show pattern / show sub-tubes are display settings (no regroom)', () => {
    const { state, byLabel, changes, displayChanges } = setup();
    expect(FRACTURE_DISPLAY.map((d) => d.key)).toEqual(['fracturePattern', 'subTubes']);
    expect(defaultDisplay()).toMatchObject({ fracturePattern: true, subTubes: false, colorSource: 'gradient' });
    byLabel('Fracture', 'show sub-tubes').toggle(true);
    byLabel('Fracture', 'show pattern').toggle(false);
    expect(state.display).toMatchObject({ subTubes: true, fracturePattern: false });
    expect(displayChanges).toEqual(['subTubes', 'fracturePattern']);
    expect(changes).toEqual([]);
  });
});
