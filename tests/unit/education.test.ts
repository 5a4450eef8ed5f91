// The education mode without a DOM: every step has a title and a two-sentence caption, the measured figures come
// from the right stats (sums, the selected tube, harmonic vs Fiedler wording, μ of the chosen eigenvector), and the
// mode owns params.field / params.geodesic only while it is on (the user's values come back when it is left).
import { describe, expect, it } from 'vitest';
import type { TubeStats } from '../../web/core/session';
import { EducationMode, paramsForStep, SHOWN_STEPS, STEPS } from '../../web/app/education/education';
import { captionFor, STEP_CAPTIONS } from '../../web/app/education/educationCaptions';
import { chosenEigenvalue, stageReadout, tubesInScope } from '../../web/app/education/educationStats';
import { EDUCATION_STEPS } from '../../web/app/link/linkSchema';
import { AppState, type ParamsChange } from '../../web/app/state/state';

/** Sentences: a run of text ending in . ! or ? followed by whitespace or the end (decimals like 0.5 do not end one). */
const sentences = (text: string): string[] => text.split(/(?<=[.!?])\s+/).filter((s) => s.trim() !== '');

describe('captions', () => {
  it('every shown step has a figure, a title and exactly two sentences', () => {
    expect(Object.keys(STEP_CAPTIONS).sort()).toEqual(EDUCATION_STEPS.filter((s) => s !== 'off').sort());
    for (const step of SHOWN_STEPS) {
      const c = captionFor(step)!;
      expect(c.figure, step).toMatch(/^(Figure [235]( \([a-f]\))?|Beyond the paper \(§\d+b?\))$/);
      expect(c.title.length, step).toBeGreaterThan(5);
      const parts = sentences(c.caption);
      expect(parts, `${step}: ${c.caption}`).toHaveLength(2);
      for (const s of parts) expect(s, step).toMatch(/[.!?]$/);
      expect(c.caption, step).not.toMatch(/\s{2,}|\.\./);
    }
    expect(captionFor('off')).toBeUndefined();
  });

  it('figure 2 (a)…(f) in order, then figure 3 and figure 5; (a) says the mode shows the Fiedler vector', () => {
    expect(SHOWN_STEPS.map((s) => STEP_CAPTIONS[s].figure)).toEqual([
      'Figure 2 (a)', 'Figure 2 (b)', 'Figure 2 (c)', 'Figure 2 (d)', 'Figure 2 (e)', 'Figure 2 (f)', 'Figure 3', 'Figure 5',
      'Beyond the paper (§3b)',
    ]);
    expect(STEP_CAPTIONS.seg.caption).toMatch(/conserves strands/);
    expect(STEP_CAPTIONS.a.caption).toMatch(/Fiedler vector/);
    expect(STEP_CAPTIONS.a.caption).toMatch(/harmonic/);
    expect(STEP_CAPTIONS.c.caption).toMatch(/red/);
    expect(STEP_CAPTIONS.c.caption).toMatch(/green/);
    expect(STEP_CAPTIONS.c.caption).toMatch(/amber/);
    expect(STEP_CAPTIONS.fig3.caption).toMatch(/one minimum and one maximum/);
    expect(STEP_CAPTIONS.fig3.caption).toMatch(/without picking an end loop/);
    expect(STEP_CAPTIONS.fig5.caption).toMatch(/ρ\(r\)·2r \/ C\(1\)/);
  });
});

// --- stage figures -------------------------------------------------------------------------------------------------

function tube(id: number, over: Partial<TubeStats> = {}): TubeStats {
  return {
    id, status: 'ok', class: 'open-both', vertices: 100, faces: 90,
    eigenvalues: [1e-12, 0.25, 0.5, 0.9, 1.4], field: 'fiedler x1', chosenEigenvector: 1, flipped: false,
    rings: 10, strands: 200, points: 2000, warnings: [], strays: 2, subTubes: 0,
    ms: { operators: 1, field: 2, rings: 3, strands: 4, style: 0.5 },
    diagnostics: { spacingCV: 0.01, maxTwistDegrees: 1, droppedOpenIsolines: 2, interpolatedRings: 3 },
    ...over,
  };
}

const value = (rows: Array<{ label: string; value: string }>, label: string | RegExp): string | undefined =>
  rows.find((r) => (typeof label === 'string' ? r.label === label : label.test(r.label)))?.value;

describe('stage figures', () => {
  const all = [
    tube(0),
    tube(1, { ms: { operators: 10, field: 20, rings: 30, strands: 40, style: 1 }, chosenEigenvector: 2, field: 'fiedler x2', diagnostics: { spacingCV: 0, maxTwistDegrees: 0, droppedOpenIsolines: 5, interpolatedRings: 7 } }),
    tube(2, { ms: { operators: 100, field: 200, rings: 300, strands: 400, style: 1 }, geodesicMs: 12.5 }),
  ];

  it('sums every tube when none is selected, takes one when it is', () => {
    const sum = stageReadout('a', all, -1);
    expect(sum.scope).toBe('all 3 tubes');
    expect(value(sum.rows, 'operators (L, M)')).toBe('111 ms');
    expect(value(sum.rows, 'field')).toBe('222 ms');
    const one = stageReadout('a', all, 1);
    expect(one.scope).toBe('tube 1');
    expect(value(one.rows, 'operators (L, M)')).toBe('10.0 ms');
    expect(value(one.rows, 'field')).toBe('20.0 ms');
    // An id not in the groom: every tube.
    expect(tubesInScope(all, 9)).toHaveLength(3);
  });

  it('rings for (b)–(d), with the open-end counts in (c); strands for (e), (f), fig5', () => {
    for (const step of ['b', 'c', 'd'] as const) expect(value(stageReadout(step, all, -1).rows, 'rings stage'), step).toBe('333 ms');
    const c = stageReadout('c', all, -1).rows;
    expect(value(c, 'dropped open isolines')).toBe('9');
    expect(value(c, 'interpolated rings')).toBe('13');
    expect(value(stageReadout('c', all, 1).rows, 'dropped open isolines')).toBe('5');
    for (const step of ['e', 'f', 'fig5'] as const) expect(value(stageReadout(step, all, -1).rows, 'strands stage'), step).toBe('444 ms');
    expect(value(stageReadout('e', all, 0).rows, 'strands stage')).toBe('4.00 ms');
    const e = stageReadout('e', all, -1, 72).rows;
    expect([value(e, 'outer strands'), value(e, 'all strands')]).toEqual(['72', '600']);
    expect(value(stageReadout('e', all, -1).rows, 'outer strands')).toBeUndefined();
  });

  it('fig3: the heat-method time where it was measured, a dash before', () => {
    expect(value(stageReadout('fig3', all, -1).rows, 'geodesic (heat method)')).toBe('12.5 ms');
    expect(value(stageReadout('fig3', all, 0).rows, 'geodesic (heat method)')).toMatch(/^– /);
  });

  it('μ of the chosen eigenvector is eigenvalues[k] (eigenvalues[0] is the constant mode)', () => {
    expect(chosenEigenvalue(all[0])).toBe(0.25);
    expect(chosenEigenvalue(all[1])).toBe(0.5);
    expect(value(stageReadout('a', all, 0).rows, 'eigenvalue μ of x1')).toBe('0.2500');
    expect(value(stageReadout('a', all, 1).rows, 'eigenvalue μ of x2')).toBe('0.5000');
    const sum = stageReadout('a', all, -1).rows;
    expect(value(sum, /^eigenvalue μ \(3 tubes\)$/)).toBe('0.2500 … 0.5000');
    expect(value(sum, 'eigenvector')).toBe('x1 in 2, x2 in 1');
  });

  it('harmonic field: "no eigen solve", for one tube and for a groom of them; a mix says how many', () => {
    const harmonic = (id: number): TubeStats => tube(id, { chosenEigenvector: -1, eigenvalues: [], field: 'harmonic' });
    expect(value(stageReadout('a', [harmonic(0)], 0).rows, 'eigenvalue')).toBe('harmonic field — no eigen solve');
    expect(value(stageReadout('a', [harmonic(0), harmonic(1)], -1).rows, 'eigenvalue')).toBe('harmonic field — no eigen solve');
    const mixed = stageReadout('a', [harmonic(0), tube(1)], -1).rows;
    expect(value(mixed, /^eigenvalue μ \(1 tube\)$/)).toBe('0.2500');
    expect(value(mixed, 'harmonic field')).toBe('1 tube (no eigen solve)');
    expect(chosenEigenvalue(harmonic(0))).toBeNull();
  });

  it('failed tubes are counted, and a failed selected tube says why it has no μ', () => {
    const failed = tube(3, { status: 'no-valid-field', chosenEigenvector: 0, eigenvalues: [], field: null, diagnostics: null });
    const rows = stageReadout('a', [...all, failed], -1).rows;
    expect(value(rows, 'not groomed')).toBe('1 tube (see the report)');
    expect(value(stageReadout('a', [failed], 3).rows, 'eigenvalue')).toBe('no field (no-valid-field)');
    expect(value(stageReadout('c', [failed], 3).rows, 'dropped open isolines')).toBe('0');
  });
});

// --- the mode ------------------------------------------------------------------------------------------------------

/** An AppState whose params changes are recorded, and a ready() that counts its calls. */
function setup(field: 'auto' | 'harmonic' | 'fiedler' = 'auto', geodesic = false) {
  const state = new AppState();
  state.params.field = field;
  state.params.geodesic = geodesic;
  const changes: ParamsChange[] = [];
  state.paramsChanged.add((c) => changes.push(c));
  let readyCalls = 0;
  const mode = new EducationMode(state, () => { readyCalls++; return Promise.resolve(null); });
  const steps: string[] = [];
  mode.changed.add((s) => steps.push(s));
  return { state, mode, changes, steps, ready: () => readyCalls };
}

describe('EducationMode', () => {
  it('steps: off first, then the shown ones in the link schema\'s order', () => {
    expect(STEPS).toEqual(EDUCATION_STEPS);
    expect(SHOWN_STEPS).toEqual(['a', 'b', 'c', 'd', 'e', 'f', 'fig3', 'fig5', 'seg']);
    expect(paramsForStep('off')).toBeNull();
    expect(paramsForStep('b')).toEqual({ field: 'fiedler', geodesic: false });
    expect(paramsForStep('fig3')).toEqual({ field: 'fiedler', geodesic: true });
  });

  it('on: field = fiedler (geodesic for fig3 only); off: the user\'s field and geodesic are back', async () => {
    const { state, mode, changes, steps } = setup('harmonic', false);
    await mode.setStep('a');
    expect(mode.step).toBe('a');
    expect(mode.active).toBe(true);
    expect(state.params.field).toBe('fiedler');
    expect(state.params.geodesic).toBe(false);
    expect(changes.map((c) => c.keys)).toEqual([['field']]);
    await mode.setStep('fig3');
    expect(state.params.geodesic).toBe(true);
    await mode.setStep('fig5');
    expect([state.params.field, state.params.geodesic]).toEqual(['fiedler', false]);
    await mode.setStep('off');
    expect([state.params.field, state.params.geodesic]).toEqual(['harmonic', false]);
    expect(mode.active).toBe(false);
    expect(steps).toEqual(['a', 'fig3', 'fig5', 'off']);
  });

  it('leaving from fig3 restores both at once (one regroom); a user who had geodesic on keeps it', async () => {
    const { state, mode, changes } = setup('auto', true);
    await mode.setStep('fig3');
    expect(changes.map((c) => c.keys)).toEqual([['field']]); // geodesic was already on
    changes.length = 0;
    await mode.setStep('off');
    expect(changes.map((c) => c.keys)).toEqual([['field']]);
    expect([state.params.field, state.params.geodesic]).toEqual(['auto', true]);

    const b = setup('auto', false);
    await b.mode.setStep('fig3');
    b.changes.length = 0;
    await b.mode.setStep('off');
    expect(b.changes.map((c) => c.keys)).toEqual([['field', 'geodesic']]);
    expect([b.state.params.field, b.state.params.geodesic]).toEqual(['auto', false]);
  });

  it('a user whose field already is fiedler: no regroom on entering, still fiedler after', async () => {
    const { state, mode, changes } = setup('fiedler', false);
    await mode.setStep('c');
    await mode.setStep('off');
    expect(changes).toEqual([]);
    expect(state.params.field).toBe('fiedler');
  });

  it('an edit of field made while on is what leaving restores; the next step re-applies fiedler', async () => {
    const { state, mode } = setup('auto', false);
    await mode.setStep('a');
    state.setParams({ field: 'harmonic' }); // the user, in the panel
    expect(state.params.field).toBe('harmonic');
    await mode.setStep('b');
    expect(state.params.field).toBe('fiedler');
    expect(mode.withUserParams({ field: state.params.field, geodesic: state.params.geodesic, isolines: 32 }))
      .toEqual({ field: 'harmonic', geodesic: false, isolines: 32 });
    await mode.setStep('off');
    expect(state.params.field).toBe('harmonic');
    expect(mode.withUserParams({ field: 'fiedler' as const })).toEqual({ field: 'fiedler' });
  });

  it('next / previous walk the shown steps and stop at the ends; setStep resolves after ready()', async () => {
    const { mode, ready } = setup();
    await mode.next();
    expect(mode.step).toBe('a');
    await mode.previous();
    expect(mode.step).toBe('a');
    for (let i = 0; i < 20; i++) await mode.next();
    expect(mode.step).toBe('seg');
    await mode.previous();
    expect(mode.step).toBe('fig5');
    expect(ready()).toBe(23);
  });

  it('an unknown step rejects and changes nothing', async () => {
    const { state, mode, steps } = setup('auto');
    await expect(mode.setStep('g' as never)).rejects.toThrow(/unknown step "g"/);
    expect(mode.step).toBe('off');
    expect(state.params.field).toBe('auto');
    expect(steps).toEqual([]);
  });
});
