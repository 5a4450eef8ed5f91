// Cross-section rings of a tube, root to tip, and the medial axis (docs/method.md §4–6).
#pragma once
#include <vector>

#include "hairtubes/field.h"
#include "hairtubes/isolines.h"
#include "hairtubes/mesh.h"

namespace hairtubes {

enum class Spacing { Arclength, Isovalue };
const char* toString(Spacing s);

struct RingParams {
  int isolines = 32;          // N, the isolines per tube, each a ring (both end rings included, ≥ 3)
  bool autoIsolines = false;  // N "auto": from length / mean circumference, turning ≤ maxTurnDegrees per ring
  Spacing spacing = Spacing::Arclength;
  int pointsPerRing = 24;     // n (≥ 4)
  int denseValues = 64;       // arclength spacing: isovalues traced to measure the medial path
  double maxTurnDegrees = 15; // auto N: cap on the medial axis turning per ring
};

struct Ring {
  double value = 0;                  // field value of this cross-section
  bool flat = false;                 // a card arc resampled out and back (zero vector area)
  bool pole = false;                 // collapsed to a point (closed end)
  bool interpolated = false;         // filled in between the end loop and the last good level set (§5)
  std::vector<Vec3> points;          // n points, uniform in arc length, consistent winding and start
  std::vector<SurfacePoint> where;   // parallel to points
  Vec3 centroid = Vec3::Zero();      // mean of the resampled points
  // Flat rings: the traced arc itself, from point 0's end to the far end (point n/2), and the fan triangle
  // of each of its segments; inner card strands sit on it (docs/method.md §7). Empty otherwise.
  std::vector<Vec3> arc;
  std::vector<SurfacePoint> arcWhere;  // arc.size() − 1 entries
};

struct RingDiagnostics {
  double spacingCV = 0;              // coefficient of variation of centroid-to-centroid distances
  double maxTwistDegrees = 0;        // largest per-step rotation of the start point about the axis
  double seamResidualSamples = 0;    // periodic: twist (in ring samples) found at the seam, spread over the rings
  int droppedOpenIsolines = 0;       // open isolines near open ends replaced by interpolation (§5)
  int interpolatedRings = 0;
};

struct RingSet {
  std::vector<Ring> rings;                 // N rings, root (field 0) to tip (field 1); periodic: θ = k/N
  bool periodic = false;                   // a ring tube (genus 1): ring N−1 is followed by ring 0 again
  std::vector<Vec3> medialAxis;            // the ring centroids
  std::vector<Isoline> tracedIsolines;     // as traced, before cleanup (debug / education (b))
  std::vector<char> tracedKept;            // parallel: 1 when that level set became a ring, 0 when dropped (§5)
  RingDiagnostics diagnostics;
  std::vector<std::string> warnings;
};

// Build the N rings of one tube from its oriented field. Open ends use their boundary loops as end rings;
// closed ends end at the pole; cards use open arcs as flattened rings. Rings are resampled to n points,
// oriented by vector area along the medial tangent, aligned by the best cyclic shift refined to a
// fractional shift (§6). A ring tube (genus 1, periodic field): N level sets at θ = k/N (arclength spacing:
// k/N of the closed centroid path), no end rings; the alignment also matches ring 0 to ring N−1 and spreads
// the residual shift evenly over the rings (ring k's start moves back by k/N of it), so the seam has no jump.
Result<RingSet> buildRings(const PolyMesh& mesh, const TubeField& field, const RingParams& params);

// --- building blocks, exposed for tests ---

// n points uniform in arc length along a closed polyline, the first at arc length `startOffset`
// (a fraction of the total length in [0,1)).
std::vector<Vec3> resampleClosed(const std::vector<Vec3>& loop, int n, double startOffset = 0);
// The arc out and back: n points uniform along the doubled open polyline (a flat ring for cards).
std::vector<Vec3> resampleOpenAsFlat(const std::vector<Vec3>& arc, int n);
// Vector area ½ Σ pᵢ × pᵢ₊₁ of a closed polyline about its centroid.
Vec3 loopVectorArea(const std::vector<Vec3>& loop);
// Best start for `next` against `prev` (same n, same winding): the cyclic shift s (possibly fractional,
// in [0,n)) minimising Σ |next(i+s) − prev(i)|², where next(x) interpolates linearly between samples.
double bestCyclicShift(const std::vector<Vec3>& prev, const std::vector<Vec3>& next);

// N "auto": a ring count from the tube's length, circumference and turning (documented in the README).
int autoRingCount(const std::vector<Vec3>& densePath, double meanCircumference, double maxTurnDegrees);

}  // namespace hairtubes
