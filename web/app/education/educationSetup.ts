// Wires the education mode into the app: the "Learn" button at the top of the panel, the docked card, the 3D
// layers, ←/→ while a step is on, and window.hairtubes.education. main.ts creates the EducationMode (DOM-free state:
// a link drives it too, via setStep) and calls installEducation once; everything here listens to the controller,
// the state and EducationMode.changed. The params the mode sets refresh the panel like any other change.
import type { EducationAutomation } from '../shell/automation';
import type { GroomController } from '../state/controller';
import { EducationData } from './educationData';
import { type EducationMode, STEPS, type EducationStep } from './education';
import { EducationPanel } from './educationPanel';
import { stageReadout } from './educationStats';
import { crossSectionData } from './crossSectionPlot';
import { fieldDistanceData } from './fieldDistancePlot';
import type { Panel } from '../panel/panel';
import type { AppState } from '../state/state';
import { stepShowsHair, type Fig3Source } from '../../viewer/educationLayers';
import type { Viewer } from '../../viewer/viewer';

export interface EducationHost {
  mode: EducationMode;
  state: AppState;
  controller: GroomController;
  viewer: Viewer;
  panel: Panel;
  /** Where the card docks (main.ts's left dock, with the tube card and the report). */
  dock: HTMLElement;
}

const LEARN = 'Learn: step through the method';
const LEAVE = 'Leave the step-through';

function isTextEntry(target: EventTarget | null): boolean {
  const node = target as HTMLElement | null;
  return !!node && (node.tagName === 'INPUT' || node.tagName === 'SELECT' || node.tagName === 'TEXTAREA' || node.isContentEditable);
}

export function installEducation(host: EducationHost): { automation: EducationAutomation } {
  const { mode, state, controller, viewer, panel } = host;
  const data = new EducationData();
  let fig3Source: Fig3Source = 'field';
  /** Whether the card shows a plot now. */
  let plotted = false;

  const card = new EducationPanel({
    setStep: (step) => { void mode.setStep(step); },
    next: () => { void mode.next(); },
    previous: () => { void mode.previous(); },
    close: () => {
      void mode.setStep('off');
      learn.domElement.querySelector('button')?.focus(); // the card is gone: back to what opened it
    },
    toggleFig3Source: () => { fig3Source = fig3Source === 'field' ? 'geodesic' : 'field'; refresh(); },
  });
  host.dock.prepend(card.dom);

  const learn = panel.gui.add({
    learn: () => {
      if (mode.active) { void mode.setStep('off'); return; }
      void mode.setStep('a');
      card.focus(); // out of the panel: lil-gui swallows the keys pressed on its controls
    },
  }, 'learn').name(LEARN);
  panel.gui.$children.prepend(learn.domElement);

  function refresh(): void {
    const step = mode.step;
    learn.name(mode.active ? LEAVE : LEARN);
    if (step === 'off') {
      card.hide();
      viewer.education.show({ step, selected: -1, fig3Source, plotTube: -1 }, data);
      viewer.setEducationView(null);
      return;
    }
    const selected = state.selectedTube;
    const buffers = data.buffers;
    const geodesic = step === 'fig3' ? data.geodesic() : null;
    const mesh = data.mesh;
    const plotTube = step === 'fig3'
      ? data.plotTube(selected, (t) => !!geodesic && !!mesh && hasFinite(geodesic, mesh.vertexTube, t))
      : step === 'fig5' ? data.plotTube(selected, (t) => !!buffers && buffers.tube.includes(t)) : -1;
    viewer.education.show({ step, selected, fig3Source, plotTube }, data);
    viewer.setEducationView({ hair: stepShowsHair(step) });

    const stats = controller.last?.result.stats.tubes ?? [];
    const field = data.field();
    const fig3 = step === 'fig3' && plotTube >= 0 && geodesic && field && mesh ? fieldDistanceData(field, geodesic, mesh.vertexTube, plotTube) : null;
    const fig5 = step === 'fig5' && plotTube >= 0 && buffers ? crossSectionData(buffers, plotTube, state.params.density) : null;
    plotted = fig3 !== null || fig5 !== null;
    card.show({
      step,
      readout: stats.length ? stageReadout(step, stats, selected, step === 'e' && buffers ? outerCount(buffers, selected) : undefined) : null,
      fig3Source,
      fig3,
      fig5,
      note: noteFor(step, selected, plotTube, plotted),
    });
  }

  function noteFor(step: EducationStep, selected: number, plotTube: number, plotted: boolean): string {
    const busy = controller.running !== null;
    if (!controller.loaded) return 'Open a mesh or a sample to start.';
    if (selected >= 0 && !data.has(selected)) return `Tube ${selected} has no groom to show${busy ? ' yet' : ' (see the validation report)'}.`;
    if ((step === 'fig3' || step === 'fig5') && !plotted) {
      if (busy) return step === 'fig3' ? 'Computing the geodesic distance…' : 'Grooming…';
      return step === 'fig3' ? 'No tube has a geodesic distance to plot.' : 'No strands to plot.';
    }
    const keys = '← / → change the step.';
    if (step === 'seg' && !(controller.last?.result.stats.tubes ?? []).some((t) => t.segments && (selected < 0 || t.id === selected))) {
      return `${selected >= 0 ? `Tube ${selected} does not branch` : 'No tube of this groom branches'}: every simple tube is one segment. ${keys}`;
    }
    if (plotted) return selected >= 0 ? keys : `Plotting tube ${plotTube}: click a tube to plot another. ${keys}`;
    return selected >= 0 ? `Showing tube ${selected}; Escape shows every tube. ${keys}` : `Click a tube to focus on it. ${keys}`;
  }

  // The groom's data, kept whether the mode is on or not (the pool only resends layers that changed).
  if (controller.loaded) data.setMesh(controller.loaded.mesh);
  if (controller.last) data.groomDone(controller.last.tubes, controller.last.buffers);
  controller.loadedSignal.add((loaded) => { data.setMesh(loaded.mesh); if (mode.active) refresh(); });
  controller.tubeArrived.add((tube) => data.tubeArrived(tube));
  // A groom starting only changes the card's note while a plot waits for its data ("Computing…").
  controller.groomStarted.add(() => { if ((mode.step === 'fig3' || mode.step === 'fig5') && !plotted) refresh(); });
  controller.groomDone.add((done) => { data.groomDone(done.tubes, done.buffers); if (mode.active) refresh(); });
  state.selectionChanged.add(() => { if (mode.active) refresh(); });
  mode.changed.add(() => {
    if (!mode.active) fig3Source = 'field';
    refresh();
  });

  // Capture phase: lil-gui stops keydown from propagating out of its controls, and a step change from a focused
  // panel button is what a teacher expects. Text entry (inputs, selects) keeps its arrows.
  window.addEventListener('keydown', (e) => {
    if (!mode.active || e.altKey || e.ctrlKey || e.metaKey || isTextEntry(e.target)) return;
    if (e.key === 'ArrowRight') { e.preventDefault(); void mode.next(); }
    else if (e.key === 'ArrowLeft') { e.preventDefault(); void mode.previous(); }
  }, true);

  const automation: EducationAutomation = {
    get step() { return mode.step; },
    setStep: (step) => mode.setStep(step),
    steps: STEPS,
  };
  return { automation };
}

/** Outer strands (flags bit 0) of `tube`, or of every tube for −1. */
function outerCount(buffers: { tube: Uint32Array; flags: Uint32Array }, tube: number): number {
  let n = 0;
  for (let s = 0; s < buffers.flags.length; s++) if ((buffers.flags[s] & 1) && (tube < 0 || buffers.tube[s] === tube)) n++;
  return n;
}

function hasFinite(values: Float32Array, vertexTube: Uint32Array, tube: number): boolean {
  for (let v = 0; v < values.length; v++) if (vertexTube[v] === tube && Number.isFinite(values[v])) return true;
  return false;
}
