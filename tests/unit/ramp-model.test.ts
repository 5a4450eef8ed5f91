// The density ramp model: editing rules, presets, evaluation identical to the core (wasm/src/strands/ramp.cpp's tests),
// serialization to the params form.
import { describe, expect, it } from 'vitest';
import {
  addKey, addKeyOnCurve, createRamp, evaluate, fromParams, MAX_KEYS, moveKey, normalize, preset, PRESETS,
  removeKey, sampleCurve, setInterp, toParams, type PresetName,
} from '../../web/app/panel/rampModel';

describe('ramp model: editing', () => {
  it('normalizes: sorts, clamps y to [0,1], pins the ends at x = 0 and 1', () => {
    const r = normalize({ keys: [{ x: 0.7, y: 2 }, { x: 0.2, y: -1 }, { x: 0.5, y: 0.5 }], interp: 'linear' });
    expect(r.keys).toEqual([{ x: 0, y: 0 }, { x: 0.5, y: 0.5 }, { x: 1, y: 1 }]);
    expect(normalize({ keys: [], interp: 'linear' }).keys).toEqual([{ x: 0, y: 1 }, { x: 1, y: 1 }]);
    expect(normalize({ keys: [{ x: 0.3, y: 0.4 }], interp: 'smooth' }).keys).toEqual([{ x: 0, y: 0.4 }, { x: 1, y: 0.4 }]);
  });

  it('adds keys in sorted position and returns their index', () => {
    const { ramp, index } = addKey(createRamp(), 0.4, 0.2);
    expect(index).toBe(1);
    expect(ramp.keys.map((k) => k.x)).toEqual([0, 0.4, 1]);
    const second = addKey(ramp, 0.1, 0.9);
    expect(second.index).toBe(1);
    expect(second.ramp.keys.map((k) => k.x)).toEqual([0, 0.1, 0.4, 1]);
  });

  it('adds a key on the curve at the current value', () => {
    const r = createRamp([[0, 0], [1, 1]]);
    const { ramp, index } = addKeyOnCurve(r, 0.25);
    expect(ramp.keys[index]).toEqual({ x: 0.25, y: 0.25 });
    expect(evaluate(ramp, 0.6)).toBeCloseTo(0.6, 12);
  });

  it('moves keys: ends stay pinned in x, interior keys stay between neighbours, y clamped', () => {
    let r = createRamp([[0, 1], [0.5, 0.5], [1, 0]]);
    r = moveKey(r, 0, 0.3, 1.7);
    expect(r.keys[0]).toEqual({ x: 0, y: 1 });
    r = moveKey(r, 2, 0.2, -3);
    expect(r.keys[2]).toEqual({ x: 1, y: 0 });
    r = moveKey(r, 1, 5, 0.25);
    expect(r.keys[1].x).toBeLessThan(1);
    expect(r.keys[1].x).toBeGreaterThan(0.99);
    r = moveKey(r, 1, -5, 0.25);
    expect(r.keys[1].x).toBeGreaterThan(0);
    expect(r.keys[1].x).toBeLessThan(0.01);
    expect(r.keys.map((k) => k.x)).toEqual([...r.keys.map((k) => k.x)].sort((a, b) => a - b));
  });

  it('removes interior keys but never the pinned ends (so never below 2 keys)', () => {
    const r = createRamp([[0, 1], [0.5, 0.5], [1, 0]]);
    const removed = removeKey(r, 1);
    expect(removed.keys).toHaveLength(2);
    expect(removeKey(removed, 0)).toBe(removed);
    expect(removeKey(removed, 1)).toBe(removed);
    expect(removeKey(r, 7)).toBe(r);
  });

  it('stops adding at the core limit of 64 keys', () => {
    let r = createRamp();
    for (let i = 0; i < 80; i++) r = addKey(r, (i + 0.5) / 81, 0.5).ramp;
    expect(r.keys.length).toBe(MAX_KEYS);
    expect(addKey(r, 0.5, 0.5).index).toBe(-1);
  });

  it('does not mutate its input', () => {
    const r = createRamp([[0, 1], [0.5, 0.5], [1, 0]]);
    const copy = JSON.stringify(r);
    addKey(r, 0.3, 0.3); moveKey(r, 1, 0.2, 0.9); removeKey(r, 1); setInterp(r, 'smooth');
    expect(JSON.stringify(r)).toBe(copy);
  });
});

describe('ramp model: evaluation matches the core', () => {
  it('linear at keys and between (ramp_test LinearAtKeysAndBetween)', () => {
    const r = createRamp([[0, 0], [0.5, 1], [1, 0.5]], 'linear');
    expect(evaluate(r, 0)).toBe(0);
    expect(evaluate(r, 0.5)).toBe(1);
    expect(evaluate(r, 1)).toBe(0.5);
    expect(evaluate(r, 0.25)).toBeCloseTo(0.5, 15);
    expect(evaluate(r, 0.75)).toBeCloseTo(0.75, 15);
    expect(evaluate(r, 0.1)).toBeCloseTo(0.2, 15);
  });

  it('clamps outside the keys, NaN gives the first key', () => {
    for (const interp of ['linear', 'smooth'] as const) {
      const r = { keys: [{ x: 0.2, y: 0.3 }, { x: 0.8, y: 0.9 }], interp };
      expect(evaluate(r, -5)).toBe(0.3);
      expect(evaluate(r, 0.1)).toBe(0.3);
      expect(evaluate(r, 0.9)).toBe(0.9);
      expect(evaluate(r, NaN)).toBe(0.3);
    }
  });

  it('smooth known values (ramp_test SmoothAtKeysAndKnownValues)', () => {
    const line = createRamp([[0, 0], [0.5, 0.5], [1, 1]], 'smooth');
    for (let x = 0; x <= 1; x += 0.05) expect(evaluate(line, x)).toBeCloseTo(x, 14);
    const r = createRamp([[0, 0], [0.5, 1], [1, 1]], 'smooth');
    expect(evaluate(r, 0.25)).toBe(0.625);
    for (let x = 0.5; x <= 1; x += 0.01) expect(evaluate(r, x)).toBeCloseTo(1, 15);
  });

  it('smooth is monotone without overshoot (Fritsch–Carlson limiter)', () => {
    const keys = [{ x: 0, y: 0 }, { x: 0.3, y: 0.02 }, { x: 0.4, y: 1 }, { x: 0.7, y: 1.05 }, { x: 1, y: 3 }];
    const r = { keys, interp: 'smooth' as const };
    let prev = evaluate(r, 0);
    for (let i = 1; i <= 2000; i++) {
      const y = evaluate(r, i / 2000);
      expect(y).toBeGreaterThanOrEqual(prev - 1e-15);
      prev = y;
    }
    const bump = createRamp([[0, 0], [0.5, 1], [1, 0]], 'smooth');
    for (let x = 0; x <= 1; x += 0.001) expect(evaluate(bump, x)).toBeLessThanOrEqual(1);
    // the limiter engages: tangent at key 1 of (0,0),(0.1,1),(1,1.1)... check against a hand computation
    const lim = createRamp([[0, 0], [0.1, 0.9], [1, 1]], 'smooth');
    // dl = 9, dr = 0.1/0.9; m = mean = 4.5555…, lim = 3·min = 0.3333…; tangent = 0.3333…
    const dr = 0.1 / 0.9, m1 = 3 * dr, h = 0.9, s = 0.5;
    const expected = (2 * s ** 3 - 3 * s ** 2 + 1) * 0.9 + (s ** 3 - 2 * s ** 2 + s) * h * m1 + (-2 * s ** 3 + 3 * s ** 2) * 1 + (s ** 3 - s ** 2) * h * dr;
    expect(evaluate(lim, 0.55)).toBeCloseTo(expected, 14);
  });

  it('samples the curve for drawing', () => {
    const s = sampleCurve(createRamp([[0, 0], [1, 1]]), 4);
    expect([...s]).toEqual([0, 0.25, 0.5, 0.75, 1]);
  });
});

describe('ramp model: presets and params', () => {
  it('presets have pinned ends and the intended shape', () => {
    for (const name of Object.keys(PRESETS) as PresetName[]) {
      const r = preset(name);
      expect(r.keys[0].x).toBe(0);
      expect(r.keys[r.keys.length - 1].x).toBe(1);
      for (const k of r.keys) { expect(k.y).toBeGreaterThanOrEqual(0); expect(k.y).toBeLessThanOrEqual(1); }
    }
    const uniform = preset('uniform');
    for (let x = 0; x <= 1; x += 0.1) expect(evaluate(uniform, x)).toBe(1);
    const core = preset('dense core');
    expect(evaluate(core, 0)).toBeGreaterThan(evaluate(core, 0.5));
    expect(evaluate(core, 0.5)).toBeGreaterThan(evaluate(core, 1));
    const shell = preset('hollow shell');
    expect(evaluate(shell, 0.3)).toBeLessThan(0.1);
    expect(evaluate(shell, 0.95)).toBe(1);
    const soft = preset('soft edge');
    expect(evaluate(soft, 0.5)).toBe(1);
    expect(evaluate(soft, 1)).toBeLessThan(0.5);
    // a preset is a copy: editing it never changes the table
    preset('uniform').keys[0].y = 0;
    expect(PRESETS.uniform.keys[0].y).toBe(1);
  });

  it('serializes to {keys: [[x, y]], interp} and back', () => {
    const r = createRamp([[0, 0.2], [0.4, 0.9], [1, 0.1]], 'smooth');
    const p = toParams(r);
    expect(p).toEqual({ keys: [[0, 0.2], [0.4, 0.9], [1, 0.1]], interp: 'smooth' });
    expect(JSON.parse(JSON.stringify(p))).toEqual(p);
    expect(fromParams(p)).toEqual(r);
    expect(fromParams(undefined)).toEqual(preset('uniform'));
    expect(fromParams({ keys: [[1, 0.5], [0, 0.25]], interp: 'linear' }).keys).toEqual([{ x: 0, y: 0.25 }, { x: 1, y: 0.5 }]);
  });
});
