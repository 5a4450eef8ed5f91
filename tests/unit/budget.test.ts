// The page's strand memory check before a groom (web/core/budget.ts): the core's arithmetic and words, scaled from
// the last groom's tubes, and AppState refusing a patch over it with the params left as they were.
import { existsSync, readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { bytesText, planStrands, strandBudgetRefusal, type TubeShape } from '../../web/core/budget';
import { coreDefaults } from '../../web/core/coreSchema';
import { loadCoreNode } from '../../web/core/loadCoreNode';
import type { GroomParams } from '../../web/core/params';
import { CoreSession } from '../../web/core/session';
import { HairtubesError } from '../../web/core/errors';
import { AppState } from '../../web/app/state/state';

const here = (p: string) => fileURLToPath(new URL(p, import.meta.url));
const hasWasm = existsSync(here('../../build/wasm/hairtubes.mjs'));
const fixtures = here('../../build/fixtures/');

function params(patch: Partial<GroomParams> = {}): GroomParams {
  return { ...coreDefaults(), ...patch } as GroomParams;
}

const tube = (id: number, extra: Partial<TubeShape> = {}): TubeShape =>
  ({ id, status: 'ok', class: 'open-both', rings: 32, strands: 4000, points: 128000, ...extra });

describe('planStrands', () => {
  it('is the core\'s sum: strands × (points × 40 B + 80 B) over the groomed tubes', () => {
    const tubes = Array.from({ length: 60 }, (_, k) => tube(k));
    const plan = planStrands(params({ hairsPerTube: 200000 }), params(), tubes);
    expect(plan).toEqual({ bytes: 60 * 200000 * (32 * 40 + 80), tubes: 60, strands: 12e6, minPoints: 32, maxPoints: 32 });
    expect(strandBudgetRefusal(params({ hairsPerTube: 200000 }), params(), tubes)).toBe(
      'groom needs 16 GB of strand buffers (60 tubes × 200,000 hairs × 32 points); the limit is 1.5 GB ' +
      '(limits.strandMemory) — lower hairs per tube or isolines');
    expect(strandBudgetRefusal(params({ hairsPerTube: 4000 }), params(), tubes)).toBeNull();
  });

  it('follows isolines and upsampling; "auto" keeps each tube\'s ring count; a ring tube closes its loop', () => {
    const tubes = [tube(0, { rings: 20 }), tube(1, { class: 'ring', rings: 10 })];
    expect(planStrands(params({ isolines: 64, upsample: 2 }), params(), tubes)).toMatchObject({ minPoints: 127, maxPoints: 128 });
    expect(planStrands(params({ isolines: 'auto' }), params(), tubes)).toMatchObject({ minPoints: 10, maxPoints: 20 });
  });

  it('scales a branching tube\'s roots and path length; leaves failed and empty tubes out', () => {
    // 3 roots at 1000 hairs, paths of 41 points at upsample 2 (20 intervals).
    const branching = tube(0, { class: 'branching', strands: 3000, points: 3000 * 41 });
    const plan = planStrands(params({ hairsPerTube: 2000, upsample: 4 }), params({ hairsPerTube: 1000, upsample: 2 }),
      [branching, tube(1, { status: 'no-valid-field' }), tube(2, { strands: 0, points: 0 })]);
    expect(plan).toMatchObject({ tubes: 1, strands: 6000, minPoints: 81, maxPoints: 81 });
    expect(planStrands(params(), params(), [])).toMatchObject({ tubes: 0, bytes: 0 });
    expect(strandBudgetRefusal(params({ limits: { strandMemory: 0.001, tubeVertices: 1000 } }), params(), [])).toBeNull();
  });

  it('writes sizes as the core does', () => {
    expect([999, 1000, 9_449_999_999, 16.3e9, 544e6, 3.2e3].map(bytesText)).toEqual(['999 bytes', '1.0 kB', '9.4 GB', '16 GB', '544 MB', '3.2 kB']);
  });
});

describe.runIf(hasWasm && existsSync(`${fixtures}many_tubes.obj`))('the page refuses what the core would refuse, in its words', () => {
  it('a groom of the fixture, then hairs per tube over the limit: the same message from both', async () => {
    const session = new CoreSession(await loadCoreNode());
    try {
      session.loadMesh(new Uint8Array(readFileSync(`${fixtures}many_tubes.obj`)), 'obj');
      const small = params({ hairsPerTube: 50, isolines: 16 });
      session.setParams({ hairsPerTube: 50, isolines: 16 });
      const first = session.run().stats;
      expect(first.totals.failed).toBe(0);
      const big = params({ hairsPerTube: 200000, isolines: 24, limits: { strandMemory: 0.5, tubeVertices: 250000 } });
      const refusal = strandBudgetRefusal(big, small, first.tubes);
      expect(refusal).not.toBeNull();
      session.setParams({ hairsPerTube: 200000, isolines: 24, limits: { strandMemory: 0.5 } });
      let error: unknown;
      try { session.run(); } catch (e) { error = e; }
      expect(error).toBeInstanceOf(HairtubesError);
      expect((error as HairtubesError).message).toBe(refusal);
    } finally {
      session.dispose();
    }
  });
});

describe('AppState with a budget check', () => {
  it('refuses a patch over the budget like an out-of-range value, and keeps every param', () => {
    const state = new AppState();
    const before = structuredClone(state.params);
    let notified = 0;
    state.paramsChanged.add(() => { notified++; });
    state.budgetCheck = (p) => (p.hairsPerTube > 10000 ? 'groom needs too much' : null);
    expect(state.setParams({ hairsPerTube: 20000, frizz: { amplitude: 0.3 } })).toEqual({ ok: false, message: 'groom needs too much' });
    expect(state.params).toEqual(before);
    expect(notified).toBe(0);
    expect(state.setParams({ hairsPerTube: 5000 })).toEqual({ ok: true });
    expect(state.params.hairsPerTube).toBe(5000);
    // A link's restore is not refused here: its mesh is not loaded yet, and the core checks that groom.
    expect(state.restore({ ...structuredClone(state.params), hairsPerTube: 20000 }, structuredClone(state.display))).toEqual({ ok: true });
  });
});
