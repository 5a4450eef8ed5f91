// Choosing the field along a tube, classifying the tube and choosing its root (docs/method.md §3).
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "hairtubes/laplacian.h"
#include "hairtubes/mesh.h"
#include "hairtubes/spectral.h"

namespace hairtubes {

enum class FieldMode { Auto, Harmonic, Fiedler };  // Auto: harmonic for open tubes, Fiedler otherwise
const char* toString(FieldMode m);

enum class TubeClass { OpenBoth, ClosedTip, Closed, Card, Ring, Branching, NonManifold, Unknown };
const char* toString(TubeClass c);

struct FieldParams {
  double lambda = 1.5;
  FieldMode mode = FieldMode::Auto;
  int nev = 5;
  // Not a parameter: the fields ("harmonic", "fiedler x2", "harmonic card", …, TubeField::source) left out of the
  // choice because their rings failed at a level the 15-level test does not sample (the pipeline's field
  // fallback, docs/method.md §5). Empty for every first choice.
  std::vector<std::string> excluded;
};

// The chosen field of one tube, normalized to [0,1], before the root is chosen (value 0 is the
// "first" end in a canonical orientation; the root choice may flip it, see orientField).
struct TubeField {
  TubeClass tubeClass = TubeClass::Unknown;
  Eigen::VectorXd values;             // #V in [0,1]
  std::vector<double> eigenvalues;    // the nev smallest μ (empty when no eigen solve was needed)
  int chosen = -1;                    // -1 harmonic, k ≥ 1 eigenvector x_k
  std::string source;                 // "harmonic", "fiedler x1", ...
  std::vector<std::string> tried;     // fields tested and why they failed (diagnostics)
  double endWidth[2] = {0, 0};        // length of the level set at 0.1 and 0.9 (end widths)
  Vec3 endCenter[2];                  // centroids of those level sets
  int openEnd = -1;                   // closed-tip tubes: which end (0/1) is the open one, else -1
  std::vector<uint32_t> endLoop[2];   // boundary loop at each end (open ends), else empty
  bool flipped = false;               // set by orientField: values were replaced by 1 − values
  // Ring (genus 1): values are periodic, θ/2π in [0, 1) (value 1 is value 0 again). ringLevelCenter[i] is the
  // centroid of the level set at i/K (K = its size), for orientField's seam choice.
  std::vector<Vec3> ringLevelCenter;
  // > 0: buildRings drops closed loops shorter than this fraction of their level's longest (1 for the segments of
  // a branching tube, segments.h: there any other loop is a bump's, or the noise of a distance field).
  double smallLoops = 0;
  std::vector<std::string> warnings;  // into the tube's stats (a needle's shortened operator, §2)
};

// A ring's validity test: at 15 values i/15 the periodic level set (tracePeriodicIsolines) is exactly one
// closed loop. Empty when it passes, else the reason; `centers` (optional) gets each level set's centroid.
std::string periodicFieldValidity(const PolyMesh& mesh, const Eigen::VectorXd& values,
                                  std::vector<Vec3>* centers = nullptr);

// docs/method.md §3's validity test: at 15 values evenly spread over [0.1, 0.9], each level set is exactly one closed
// loop (card: exactly one open arc). Returns an empty string when it passes, else the reason.
std::string fieldValidity(const PolyMesh& mesh, const Eigen::VectorXd& values, bool card);

// Classify, solve (eigen and/or harmonic), test, choose. Fails with UnsupportedTopology / NoValidField /
// SolverFailed naming the tube; never guesses.
Result<TubeField> computeField(const Tube& tube, const Topology& topo, const Operators& ops,
                               const FieldParams& params);

// Root choice: the root is value 0. Ring: the seam (value 0) moves to the level set of ringLevelCenter
// nearest `tieHint` (lowest i on a tie) and `flip` reverses the direction of θ. Closed-tip: the open end. Otherwise the wider end; if the widths are
// within 10 %, the end nearer `tieHint` (the pipeline passes the groom's bounding-box centre: unlike the spec's
// "centroid of the roots already decided" it does not depend on tube order or on how tubes are shared among
// workers), then lexicographic order of the end centres. `flip` (per tube or global override) always wins:
// it reverses the automatic choice. Returns the oriented field (flipped = true if values were reversed).
TubeField orientField(TubeField field, const Vec3& tieHint, bool flip);

// Is the automatic choice a tie (widths within 10 %)? Closed-tip tubes never tie (their root is the open end).
bool rootIsTie(const TubeField& field);

}  // namespace hairtubes
