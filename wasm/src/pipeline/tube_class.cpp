// One job: the class a tube is reported as (report and stats alike) — decided by its field when one was
// computed for the current parameters, else guessed from topology.
#include "pipeline_state.h"

namespace hairtubes {
namespace {

// A guess from topology alone, before any field is computed (the report is available without a run).
TubeClass topologyClass(const Tube& tube, const Topology& topo) {
  if (tube.hasNonFinite) return TubeClass::Unknown;
  if (!topo.manifold()) return TubeClass::NonManifold;
  const size_t loops = topo.boundaryLoops.size();
  if (loops > 2) return TubeClass::Branching;
  if (loops == 2) return TubeClass::OpenBoth;
  if (loops == 0) return topo.genus == 1 ? TubeClass::Ring : TubeClass::Closed;
  return TubeClass::Unknown;  // one loop: closed tip or card, decided by the isolines
}

}  // namespace

TubeClass Pipeline::Impl::TubeState::reportedClass() const {
  if (branching && tree.ok()) return TubeClass::Branching;
  if (fieldFallback && !branching) return oriented.tubeClass;  // the field the rings came from
  return fieldDecided() ? rawField.value.tubeClass : topologyClass(tube, topo);
}

}  // namespace hairtubes
