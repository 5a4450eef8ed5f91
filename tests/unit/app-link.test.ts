// Saved grooms (links, autosave) are untrusted: only known keys of the right kind reach the app state.
import { describe, expect, it } from 'vitest';
import { assignKnown, decodeGroom, encodeGroom } from '../../web/app/link';
import { defaultDisplay, defaultParams } from '../../web/app/state';

describe('saved grooms', () => {
  it('round-trips through the link encoding', () => {
    const saved = { v: 1 as const, params: { hairsPerTube: 123, flip: [2] }, display: { percent: 40 }, sample: 'braid' };
    expect(decodeGroom(encodeGroom(saved))).toEqual(saved);
  });

  it('copies known keys of the right kind and refuses the rest', () => {
    const params = defaultParams();
    const refused = assignKnown(params, JSON.parse(
      '{"hairsPerTube": 77, "seed": "7", "lambda": null, "bogus": 1, "flip": [3, 4], "density": {"interp": "smooth", "evil": 1}, "__proto__": {"x": 1}}',
    ));
    expect(params.hairsPerTube).toBe(77);
    expect(params.seed).toBe(1);
    expect(params.lambda).toBe(1.5);
    expect(params.flip).toEqual([3, 4]);
    expect(params.density.interp).toBe('smooth');
    expect(params.density.keys).toEqual([[0, 1], [1, 1]]);
    expect(refused).toEqual(expect.arrayContaining(['seed', 'lambda', 'bogus', 'density.evil', '__proto__']));
    expect(({} as Record<string, unknown>).x).toBeUndefined();
    expect(Object.getPrototypeOf(params)).toBe(Object.prototype);
  });

  it('refuses non-finite numbers and wrong shapes for display settings', () => {
    const display = defaultDisplay();
    const before = { ...display };
    const refused = assignKnown(display, { percent: 1e999, mode: 3, rings: 'yes' });
    expect(display).toEqual(before);
    expect(refused.sort()).toEqual(['mode', 'percent', 'rings']);
    expect(assignKnown(display, 'not an object')).toEqual([]);
  });
});
