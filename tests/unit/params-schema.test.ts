// The parameter schema on the JavaScript side: the generated copy is the core's, the TypeScript type, the app's
// defaults, the link schema, the UI's ranges and the README's table all agree with it, and applyParamsPatch
// refuses exactly what the core refuses, with the core's message.
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import * as v from 'valibot';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { CORE_SCHEMA, coreDefaults } from '../../web/core/coreSchema';
import { loadCoreNode } from '../../web/core/loadCoreNode';
import { applyParamsPatch, getPath, type GroomParams, LAYOUT_KEEPING_KEYS, previewableChange, validateParams } from '../../web/core/params';
import { paramsMarkdownTable } from '../../web/core/paramsDoc';
import { HairtubesError } from '../../web/core/errors';
import { CoreSession } from '../../web/core/session';
import { ParamsSchema } from '../../web/app/link/linkSchema';
import { allBindings, type NumberBinding, bindingPath, TUBE_CELLS_RANGE } from '../../web/app/panel/styleBindings';
import { CONTROLLED_ELSEWHERE, isSlowKey, PARAM_CONTROLS } from '../../web/app/panel/paramControls';
import { APP_DEFAULTS, AppState, defaultParams } from '../../web/app/state/state';

const readme = readFileSync(fileURLToPath(new URL('../../README.md', import.meta.url)), 'utf8');

/** The leaf key paths of a params object ("frizz.amplitude"); ramps are leaves. */
function leafKeys(params: Record<string, unknown>): string[] {
  const out: string[] = [];
  for (const [key, value] of Object.entries(params)) {
    const nested = typeof value === 'object' && value !== null && !Array.isArray(value) && !('interp' in value);
    if (nested) for (const sub of Object.keys(value)) out.push(`${key}.${sub}`);
    else out.push(key);
  }
  return out.sort();
}

const schemaKeys = CORE_SCHEMA.params.map((p) => p.key).sort();

let session: CoreSession;
beforeAll(async () => { session = new CoreSession(await loadCoreNode()); });
afterAll(() => session?.dispose());

describe('the generated schema', () => {
  it('is what the wasm core serves (build/generated is current)', () => {
    expect(session.schema().params).toEqual(CORE_SCHEMA.params);
  });

  it('has the keys of the core\'s full params object, with its defaults', () => {
    const full = session.params() as unknown as Record<string, unknown>;
    expect(leafKeys(full)).toEqual(schemaKeys);
    expect(coreDefaults()).toEqual(full);
  });

  it('types every key: the TypeScript GroomParams and the app defaults have exactly the schema\'s keys', () => {
    expect(leafKeys(defaultParams() as unknown as Record<string, unknown>)).toEqual(schemaKeys);
    for (const spec of CORE_SCHEMA.params) {
      const value = getPath(defaultParams() as unknown as Record<string, unknown>, spec.key);
      const expected = { number: 'number', integer: 'number', boolean: 'boolean', enum: 'string', ramp: 'object' }[spec.type as string];
      if (expected) expect(typeof value, spec.key).toBe(expected);
      else expect(Array.isArray(value) || typeof value === 'number' || value === 'auto', spec.key).toBe(true);
    }
  });

  it('app defaults differ from the core\'s only where APP_DEFAULTS says, and are valid', () => {
    const app = defaultParams();
    expect(validateParams(CORE_SCHEMA, app)).toBeNull();
    const declared = new Set(leafKeys(APP_DEFAULTS as Record<string, unknown>));
    for (const key of schemaKeys) {
      const same = JSON.stringify(getPath(app as unknown as Record<string, unknown>, key)) === JSON.stringify(getPath(coreDefaults() as unknown as Record<string, unknown>, key));
      expect(same, key).toBe(!declared.has(key));
    }
    expect(app.hairsPerTube).toBe(1000);
  });
});

describe('applyParamsPatch', () => {
  const base = (): GroomParams => defaultParams();

  it('merges a nested partial patch key by key', () => {
    const r = applyParamsPatch(CORE_SCHEMA, base(), { fracture: { enabled: true, cells: 4 }, density: { interp: 'smooth' } });
    expect(r.ok).toBe(true);
    if (!r.ok) return;
    expect(r.params.fracture).toEqual({ ...base().fracture, enabled: true, cells: 4 });
    expect(r.params.density).toEqual({ ...base().density, interp: 'smooth' });
    expect(r.keys.sort()).toEqual(['density', 'fracture.cells', 'fracture.enabled']);
  });

  it('refuses a density of zeros, as the core does, and lets a taper of zeros through', () => {
    expect(CORE_SCHEMA.byKey.get('density')?.nonZero).toBe(true);
    const r = applyParamsPatch(CORE_SCHEMA, base(), { density: { keys: [[0, 0], [1, 0]] } });
    expect(r).toEqual({ ok: false, message: 'parameter "density.keys": are zero everywhere: some y must be above 0' });
    expect(applyParamsPatch(CORE_SCHEMA, base(), { taper: { keys: [[0, 0], [1, 0]] } }).ok).toBe(true);
    expect(applyParamsPatch(CORE_SCHEMA, base(), { density: { keys: [[0, 0], [1, 0.5]] } }).ok).toBe(true);
  });

  it('never modifies its input and refuses prototype keys', () => {
    const current = base();
    const before = JSON.stringify(current);
    const evil = JSON.parse('{"__proto__": {"polluted": 1}, "constructor": 1}') as Record<string, unknown>;
    const r = applyParamsPatch(CORE_SCHEMA, current, evil);
    expect(r).toEqual({ ok: false, message: 'parameter "__proto__": unknown parameter' });
    expect(JSON.stringify(current)).toBe(before);
    expect(({} as Record<string, unknown>).polluted).toBeUndefined();
  });

  // The same patch through the TypeScript check and the core's parser: same verdict, same message.
  const patches: Array<Record<string, unknown>> = [
    { frizz: { amplitude: 9 } }, { frizz: { amplitud: 1 } }, { hairs: 1 }, { isolines: 2 }, { isolines: 'many' },
    { isolines: 'auto' }, { field: 'x' }, { flip: [1, -2] }, { flip: [3, 1, 3] }, { fracture: { tubeCells: [[0, 300]] } },
    { fracture: { tubeCells: [[5, 3], [1, 2], [5, 4]] } }, { fracture: { sites: [[1, 1]] } }, { seed: 2 ** 53 },
    { seed: 2 ** 53 - 1 }, { clump: 3 }, { lambda: -1 }, { hairsPerTube: 2.5 }, { taper: { keys: [] } },
    { taper: { keys: [[0, 1], [1, 2e6]] } }, { strays: { distribution: { interp: 'cubic' } } }, { project: 'yes' },
    { fracture: { enabled: true, cells: 4 } }, { smoothing: { iterations: 3 } },
  ];
  it.each(patches.map((p) => [JSON.stringify(p), p] as const))('%s: the core\'s verdict and message', (_name, patch) => {
    const ours = applyParamsPatch(CORE_SCHEMA, coreDefaults(), patch);
    session.setParams(coreDefaults());
    let coreMessage: string | null = null;
    try {
      session.setParams(patch);
    } catch (error) {
      if (!(error instanceof HairtubesError)) throw error;
      coreMessage = error.message;
    }
    if (ours.ok) {
      expect(coreMessage).toBeNull();
      expect(ours.params).toEqual(session.params());  // the same merge
    } else {
      expect(coreMessage).not.toBeNull();
      expect(coreMessage).toContain(ours.message);
    }
  });
});

describe('previewableChange', () => {
  const base = coreDefaults();
  const changed = (patch: object) => {
    const r = applyParamsPatch(CORE_SCHEMA, base, patch);
    if (!r.ok) throw new Error(JSON.stringify(r));
    return r.params;
  };

  it('names a style-only change a restyle, new strands of the same layout "strands", anything else null', () => {
    expect(previewableChange(CORE_SCHEMA, base, base)).toBe('restyle');
    expect(previewableChange(CORE_SCHEMA, base, changed({ frizz: { amplitude: 0.3 }, clump: { count: 4 } }))).toBe('restyle');
    expect(previewableChange(CORE_SCHEMA, base, changed({ density: { keys: [[0, 0.2], [1, 1]] } }))).toBe('strands');
    expect(previewableChange(CORE_SCHEMA, base, changed({ seed: 9, frizz: { amplitude: 0.3 } }))).toBe('strands');
    expect(previewableChange(CORE_SCHEMA, base, changed({ fracture: { separation: 0.45 } }))).toBe('strands');
    for (const patch of [{ hairsPerTube: 123 }, { upsample: 2 }, { isolines: 12 }, { fracture: { cells: 7 } }, { density: { keys: [[0, 0.2], [1, 1]] }, hairsPerTube: 99 }]) {
      expect(previewableChange(CORE_SCHEMA, base, changed(patch)), JSON.stringify(patch)).toBeNull();
    }
    expect(previewableChange(CORE_SCHEMA, base, changed({ frizz: { amplitude: 0.3 } }))).toBe('restyle');
    expect(previewableChange(CORE_SCHEMA, base, changed({ jitter: 0.2 }))).toBe('strands');
  });

  it('its layout-keeping keys are the core\'s strand and fracture keys', () => {
    for (const key of LAYOUT_KEEPING_KEYS) {
      const spec = CORE_SCHEMA.byKey.get(key);
      expect(spec, key).toBeDefined();
      expect(['strands', 'fracture'], key).toContain(spec!.stage);
    }
  });
});

describe('AppState.setParams', () => {
  it('a nested partial patch merges into the current params and notifies once', () => {
    const state = new AppState();
    const seen: string[][] = [];
    state.paramsChanged.add((c) => seen.push(c.keys.map(String)));
    expect(state.setParams({ fracture: { enabled: true, cells: 4 } })).toEqual({ ok: true });
    expect(state.params.fracture).toEqual({ ...defaultParams().fracture, enabled: true, cells: 4 });
    expect(seen).toEqual([['fracture']]);
  });

  it('a refused patch leaves the state exactly as it was, says why, and does not notify', () => {
    const state = new AppState();
    const before = JSON.stringify(state.params);
    let notified = 0;
    state.paramsChanged.add(() => notified++);
    const r = state.setParams({ hairsPerTube: 10, fracture: { cells: 999 } });
    expect(r).toEqual({ ok: false, message: 'parameter "fracture.cells": must be an integer from 1 to 256' });
    expect(JSON.stringify(state.params)).toBe(before);
    expect(notified).toBe(0);
  });
});

describe('everything else derived from the schema', () => {
  it('the link schema accepts the defaults and refuses what the core refuses', () => {
    expect(v.safeParse(ParamsSchema, defaultParams()).success).toBe(true);
    const bad = { ...defaultParams(), frizz: { ...defaultParams().frizz, frequency: 65 } };
    expect(v.safeParse(ParamsSchema, bad).success).toBe(false);
    const ok = { ...defaultParams(), frizz: { ...defaultParams().frizz, frequency: 64 } };
    expect(v.safeParse(ParamsSchema, ok).success).toBe(true);  // the core's max, not the slider's
  });

  it('every slider span lies inside the core\'s range, and the core range is the schema\'s', () => {
    for (const b of allBindings().filter((x): x is NumberBinding => x.kind === 'number')) {
      const spec = CORE_SCHEMA.byKey.get(bindingPath(b))!;
      expect([b.coreMin, b.coreMax], bindingPath(b)).toEqual([spec.min, spec.max]);
      expect(b.min, bindingPath(b)).toBeGreaterThanOrEqual(spec.min!);
      expect(b.max, bindingPath(b)).toBeLessThanOrEqual(spec.max!);
    }
    expect(TUBE_CELLS_RANGE.coreMax).toBe(CORE_SCHEMA.byKey.get('fracture.tubeCells')!.max);
  });

  it('every parameter of the core has a control: a panel row, a style binding, or one named elsewhere', () => {
    const owned = [...PARAM_CONTROLS.map((c) => c.key), ...allBindings().map(bindingPath), ...Object.keys(CONTROLLED_ELSEWHERE)];
    expect([...new Set(owned)].sort()).toEqual(schemaKeys);
    expect(owned).toHaveLength(new Set(owned).size);  // and only one
  });

  it('every panel slider span lies inside the core\'s range, and its kind is the schema\'s', () => {
    for (const c of PARAM_CONTROLS) {
      const spec = CORE_SCHEMA.byKey.get(c.key)!;
      if (spec.type === 'number' || spec.type === 'integer' || spec.type === 'integerOrAuto') {
        expect(c.span, c.key).toBeDefined();
        const [min, max, step] = c.span!;
        expect(min, c.key).toBeGreaterThanOrEqual(spec.min!);
        expect(max, c.key).toBeLessThanOrEqual(spec.max!);
        if (spec.type !== 'number') expect(Number.isInteger(step), c.key).toBe(true);
      } else {
        expect(c.span, `${c.key} is a ${spec.type}: no slider span`).toBeUndefined();
      }
      if (spec.type === 'ramp') expect(c.axis, c.key).toBeDefined();
    }
  });

  it('slow keys are exactly those whose stage re-runs the parameterization', () => {
    const slow = schemaKeys.filter(isSlowKey);
    expect(slow).toEqual(['denseValues', 'field', 'isolines', 'lambda', 'maxTurnDegrees', 'nev', 'pointsPerRing', 'spacing']);
  });

  it('the README\'s parameter table is the schema\'s (npm run docs:params regenerates it)', () => {
    const begin = readme.indexOf('<!-- params:begin -->');
    const end = readme.indexOf('<!-- params:end -->');
    expect(begin, 'README has the params:begin marker').toBeGreaterThan(0);
    expect(end).toBeGreaterThan(begin);
    const table = readme.slice(readme.indexOf('\n', begin) + 1, end);
    expect(table).toBe(paramsMarkdownTable(CORE_SCHEMA));
  });
});
