// Outer and inner strands and their attributes (docs/method.md §6–8).
#pragma once
#include <cstdint>
#include <vector>

#include "hairtubes/mesh.h"
#include "hairtubes/ramp.h"
#include "hairtubes/rings.h"

namespace hairtubes {

struct StrandParams {
  int hairsPerTube = 4000;      // outer + inner strands (outer = points per ring)
  int smoothingIterations = 0;  // Laplacian smoothing along each outer strand (root and tip fixed)
  double smoothingStrength = 0.5;
  bool project = true;          // project smoothed outer strands back onto the surface
  Ramp density;                 // density over r ∈ [0,1] (0 = medial axis, 1 = surface)
  double jitter = 0.5;          // 0 = pure low-discrepancy pattern, 1 = a full cell of random offset
  uint64_t seed = 1;
  int upsample = 1;             // points per ring interval (1 = one point per ring)
  double rootWidth = 0.01;      // width at the root, in mesh units
  Ramp taper{{{0.0, 1.0}, {1.0, 0.2}}, Ramp::Interp::Linear};  // width multiplier over t
  // Not a parameter of the schema: false leaves StrandSet::width empty, as the pipeline's sets keep it (their width
  // is a function of t, made when read: strandWidths), so a groom holds 16 bytes a point, not 20.
  bool perPointWidth = true;
};

enum StrandFlag : uint32_t {
  kStrandOuter = 1u << 0,   // lies on the tube surface
  kStrandStray = 1u << 1,   // set by the style stage
  kStrandSubTube = 1u << 2, // grown in a voronoi-fracture sub-tube (fracture.h); kStrandOuter then means
                            // "on its sub-tube's surface"
  kStrandPeriodic = 1u << 3,  // a closed loop (a ring tube, genus 1): the last point connects to the first;
                              // t runs over [0, 1) along the loop, and point 0 lies on the seam ring
  kStrandBranch = 1u << 4,    // grown through a junction of a branching tube (segments.h): r, θ, root UV and
                              // colour are its root segment's
};

// How a set's strands were made, for whoever rebuilds them elsewhere (a GPU, expansion.h; docs/method.md §12):
// every strand is either the ring strand through one ring sample, or the blend c_i + r·(R_i(θ) − c_i) of two
// of them, or (projected points) only its own points. Linear algebra carries the blend through Catmull–Rom, so
// upsampled ring strands blend point by point like the ring points. A fractured tube's strands are blends in
// their own sub-tubes: one piece per cell. No pieces when the strands are not blends: cards (arcs).
struct StrandBlend {
  struct Piece {
    int ringSamples = 0;             // n
    std::vector<float> ringStrands;  // n × P × 3: ring strand j at every point index, upsampled, never projected
    std::vector<float> axis;         // P × 3: c, the mean of the ring strands (the piece's medial axis)
  };
  std::vector<Piece> pieces;       // empty = not blends
  std::vector<float> r, theta;     // per strand: the (r, θ) it was built at (a junction later re-maps the set's)
  std::vector<int32_t> source;     // per strand: j ≥ 0 = ring strand j exactly, kBlended, or kOwnPoints
  std::vector<uint32_t> piece;     // per strand: its piece
  static constexpr int32_t kBlended = -1;
  static constexpr int32_t kOwnPoints = -2;  // an outer strand whose inserted points were projected
};

// The sunflower pattern of a set's inner strands (§7) before the density ramp maps its area coordinates u to radii:
// what a density restyle keeps, mapping the same u again (the pattern is ~2/3 of the coordinates' cost). It holds
// for the count, jitter (as used: clamped to [0, 1], NaN → 0), seed and tube it was made for.
struct SunflowerPattern {
  int count = -1;
  double jitter = 0;
  uint64_t seed = 0;
  int tubeId = 0;
  std::vector<double> u, theta;  // per inner strand
};

// Strands of one tube; every strand of a tube has the same number of points.
struct StrandSet {
  int strands = 0;
  int pointsPerStrand = 0;
  std::vector<float> positions;   // strands × pointsPerStrand × 3
  std::vector<float> t;           // strands × pointsPerStrand, arc length fraction in [0,1] ([0,1) when periodic)
  std::vector<float> width;       // strands × pointsPerStrand
  std::vector<float> r, theta;    // per strand, cross-section coordinate (theta in [0, 2π))
  std::vector<uint32_t> flags;    // per strand, StrandFlag bits
  std::vector<float> rootUV;      // per strand × 2 (0,0 when the mesh has no UVs)
  std::vector<float> color;       // per strand × 3 (1,1,1 when the mesh has no colours)
  std::vector<uint32_t> clump;    // per strand: fracture cell (0 without fracture); the style stage refines it
  // The tube's medial axis at each point index (ring centroids, upsampled like the strands): P × 3, and the
  // mean distance of the outer strands from it, P. The style stage's frame ("away from the axis", radius scale).
  std::vector<float> axis;
  std::vector<float> axisRadius;
  StrandBlend blend;               // how the strands were made (cleared by resizeStrandSet)
  SunflowerPattern pattern;        // the inner strands' pattern, kept for the next build (innerCoordinates)
};

// A parametric angle θ on a ring of n samples (§7): position θ·n/2π along the ring, between samples j0 and
// j1 = j0 + 1 (mod n) at fraction f. The one split every strand, attribute and fracture pattern point uses.
struct RingPosition {
  int j0 = 0, j1 = 0;
  double f = 0;
};
RingPosition ringPosition(double theta, int n);

// Size every per-strand and per-point array of `out` for S strands of P points (capacity kept; clump ids 0;
// no blend); width left empty unless `width`.
void resizeStrandSet(StrandSet& out, int S, int P, bool width = true);

// The width of points with arc-length fractions t[0..n) as the strands stage writes it (§8): rootWidth·taper(t), or
// rootWidth·taper(0) all along a loop (`periodic`) and for a constant taper. Point by point, so a whole set's t
// gives its widths at once; bit for bit what buildStrands writes into StrandSet::width.
void strandWidths(const float* t, size_t n, bool periodic, double rootWidth, const Ramp& taper, float* out);

// Root UV and colour (docs/method.md §8).
struct RootAttribute {
  Vec2 uv = Vec2::Zero();
  Vec3 color = Vec3::Ones();
};
// Of the n outer strands, from ring 0's surface points (defaults when the mesh has no UVs / colours, or the
// ring has no surface points).
std::vector<RootAttribute> outerRootAttributes(const PolyMesh& mesh, const Ring& ring0);
// Of an inner strand at (r, θ): interpolated at parametric θ between outer strands, then toward their mean
// by r — the same blend as the positions.
RootAttribute innerRootAttribute(const std::vector<RootAttribute>& outer, double r, double theta);

// Outer strand j = (ring₀[j], …, ring_{N−1}[j]), optionally smoothed and projected (root/tip fixed);
// inner strands at (r, θ) from a seeded sunflower pattern with jitter and the density ramp, placed at
// c_k + r·(R_k(θ) − c_k) with R_k the ring at parametric angle θ.
// Strands are outer first (j order), then inner. hairsPerTube < n: only hairsPerTube outer strands, evenly
// spaced (j = ⌊s·n/hairsPerTube⌋). R_k and c_k are the final (smoothed, projected) outer points of ring k and
// their mean, i.e. exactly ring k and its centroid without smoothing. upsample > 1 inserts uniform Catmull–Rom
// points between rings (ring points kept; projected onto the surface for outer strands when `project`).
// Inconsistent rings (differing sizes) or hairsPerTube ≤ 0 give an empty set.
// Periodic rings (a ring tube): closed strands of N·upsample points (no repeated first point), flag
// kStrandPeriodic, smoothing and Catmull–Rom wrap around (nothing is fixed), t by arc length over the closed
// loop, and the width is rootWidth × taper(0) all along (a loop has no tip).
StrandSet buildStrands(const PolyMesh& mesh, const RingSet& rings, const StrandParams& params, int tubeId);
// The same, into `out`, reusing its vectors' capacity: a restyle of a big groom then writes ~200 MB without
// allocating, zero-filling and page-faulting it again (the pipeline's restyle path).
void buildStrandsInto(StrandSet& out, const PolyMesh& mesh, const RingSet& rings, const StrandParams& params,
                      int tubeId);

// One sub-tube's strands of a fractured tube (fracture.h), written straight into strands [base, base +
// hairsPerTube) of `out` — the values buildStrandsInto gives for these rings alone, without building them apart
// and copying them. `out` is sized by the caller (resizeStrandSet, the same points per strand); `inner` must be
// innerCoordinates(hairsPerTube − min(hairsPerTube, n), …) of these params. Its axis and axisRadius are left
// alone (a fractured tube's are its parent's); the sub-tube's ring strands and axis go to `piece`, and the per-
// strand blend (r, θ, source; not piece) into out.blend's arrays when they hold out.strands entries.
// described: the strands are blends (false for cards: `piece` then holds nothing). False, with `out` partly
// written, when the rings are inconsistent or the strands do not fit; std::bad_alloc propagates.
struct StrandSlice {
  size_t base = 0;
  const std::vector<std::pair<double, double>>* inner = nullptr;
  StrandBlend::Piece* piece = nullptr;
  bool described = false;
};
bool buildStrandSlice(StrandSet& out, const PolyMesh& mesh, const RingSet& rings, const StrandParams& params,
                      int tubeId, StrandSlice& slice);

// The inner-strand cross-section coordinates (r, θ) alone (deterministic for seed and tube). With `kept`: its
// pattern when it holds for these inputs (only the density's radius map is run again), else made and kept there;
// the same coordinates either way.
std::vector<std::pair<double, double>> innerCoordinates(int count, const Ramp& density, double jitter,
                                                        uint64_t seed, int tubeId, SunflowerPattern* kept = nullptr);

// --- building blocks, exposed for tests ---

// StrandSet::axis / axisRadius from per-ring centroids and radii (N each): the centroids upsampled by the
// strands' uniform Catmull–Rom (`upsample` points per ring interval, ends mirrored), the radii linearly; P × 3
// and P floats. buildStrands uses it with c_k and the outer strands' mean distance from c_k; a fractured tube
// (fracture.h) with its parent's.
// periodic: the centroids close (N·upsample points, Catmull–Rom wrapping, no mirrored ends).
void upsampleMedialAxis(const std::vector<Vec3>& centroid, const std::vector<double>& ringRadius, int upsample,
                        std::vector<float>& axis, std::vector<float>& axisRadius, bool periodic = false);

// The closest point to `p` on the mesh surface (each polygon as the fan of isolines.h), searched locally:
// from `startFace`, walking to neighbouring faces while the distance improves (projection.cpp, §6).
// found = false when startFace is out of range.
struct SurfaceHit {
  bool found = false;
  SurfacePoint where;
  Vec3 position = Vec3::Zero();
  double distance = 0;
};
SurfaceHit closestSurfacePointNear(const PolyMesh& mesh, const FaceAdjacency& adjacency, const Vec3& p,
                                   uint32_t startFace);

}  // namespace hairtubes
