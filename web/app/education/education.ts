// The education mode's state: which step of the method is shown, and the two parameters the steps need.
// While a step is on, params.field is 'fiedler' (step (a) shows the paper's Fiedler vector, and every later step is
// built from it) and for Figure 3 params.geodesic is true (the heat-method distance beside it); leaving the mode
// restores the user's values. Params go through state.setParams, so they regroom like any edit (the core caches
// fields per mode, so switching back and forth is cheap after the first time).
// DOM-free: the panel (educationPanel.ts), the 3D layers (viewer/educationLayers.ts) and the wiring
// (educationSetup.ts) listen to `changed`.
import type { GroomParams, GroomParamsPatch } from '../../core/session';
import { EDUCATION_STEPS, type EducationStep } from '../link/linkSchema';
import { Signal } from '../state/signals';
import type { AppState } from '../state/state';

export type { EducationStep };

/** The steps in teaching order ('off' first: the mode is closed). */
export const STEPS: readonly EducationStep[] = EDUCATION_STEPS;
/** The steps the mode shows (everything but 'off'). */
export const SHOWN_STEPS = STEPS.filter((s) => s !== 'off') as ReadonlyArray<Exclude<EducationStep, 'off'>>;

type Owned = Pick<GroomParams, 'field' | 'geodesic'>;

export function isEducationStep(value: unknown): value is EducationStep {
  return typeof value === 'string' && (STEPS as readonly string[]).includes(value);
}

/** What a step needs of the two params it owns (null: the mode is off, the user's values apply). */
export function paramsForStep(step: EducationStep): Owned | null {
  if (step === 'off') return null;
  return { field: 'fiedler', geodesic: step === 'fig3' };
}

export class EducationMode {
  readonly changed = new Signal<EducationStep>();
  readonly steps = STEPS;
  private current: EducationStep = 'off';
  /** The user's field and geodesic while the mode is on (null when off). */
  private saved: Owned | null = null;
  private applying = false;

  /** `ready` resolves when the groom the last params change started is done (GroomController.ready). */
  constructor(private readonly state: AppState, private readonly ready: () => Promise<unknown>) {
    // An edit of field or geodesic made while the mode is on (panel, reset, a link) becomes what leaving the mode
    // restores: leaving never undoes the user's own choice. The next step change re-applies what that step needs.
    state.paramsChanged.add(({ keys }) => {
      if (this.applying || !this.saved) return;
      if (keys.includes('field')) this.saved.field = state.params.field;
      if (keys.includes('geodesic')) this.saved.geodesic = state.params.geodesic;
    });
  }

  get step(): EducationStep {
    return this.current;
  }

  get active(): boolean {
    return this.current !== 'off';
  }

  /**
   * Show a step ('off' leaves the mode). Resolves once the groom the step needs is done (at once when it needs
   * none); rejects for a value that is not a step.
   */
  setStep(step: EducationStep): Promise<void> {
    if (!isEducationStep(step)) {
      return Promise.reject(new Error(`education: unknown step ${JSON.stringify(step)} (steps: ${STEPS.join(', ')})`));
    }
    if (step !== 'off' && !this.saved) this.saved = { field: this.state.params.field, geodesic: this.state.params.geodesic };
    const target = paramsForStep(step) ?? this.saved;
    if (step === 'off') this.saved = null;
    if (target) this.apply(target);
    const changed = step !== this.current;
    this.current = step;
    if (changed) this.changed.dispatch(step);
    return this.ready().then(() => undefined);
  }

  /** The next step (from 'off': the first); stays on the last. */
  next(): Promise<void> {
    const i = SHOWN_STEPS.indexOf(this.current as never);
    return this.setStep(SHOWN_STEPS[Math.min(SHOWN_STEPS.length - 1, i + 1)]);
  }

  /** The previous step; stays on the first ('off' only through setStep('off') or close). */
  previous(): Promise<void> {
    const i = SHOWN_STEPS.indexOf(this.current as never);
    return this.setStep(SHOWN_STEPS[Math.max(0, i - 1)]);
  }

  /**
   * `params` with the user's own field and geodesic in place of the mode's (for a link or autosave written while
   * the mode is on: reloading it must not turn the user's field into the mode's 'fiedler').
   */
  withUserParams<T extends Partial<Owned>>(params: T): T {
    if (!this.saved) return params;
    const out = { ...params };
    if ('field' in out) out.field = this.saved.field;
    if ('geodesic' in out) out.geodesic = this.saved.geodesic;
    return out;
  }

  private apply(target: Owned): void {
    const p = this.state.params;
    const patch: GroomParamsPatch = {};
    if (p.field !== target.field) patch.field = target.field;
    if (p.geodesic !== target.geodesic) patch.geodesic = target.geodesic;
    if (Object.keys(patch).length === 0) return;
    this.applying = true;
    try {
      this.state.setParams(patch);
    } finally {
      this.applying = false;
    }
  }
}
