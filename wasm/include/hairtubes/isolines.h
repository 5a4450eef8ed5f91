// Level sets of a per-vertex field on a polygon mesh (docs/method.md §4).
//
// Each polygon is split into a fan around its vertex average (carrying the averaged value), so n-gons and
// saddles are handled exactly like triangles. Vertex values equal to the isovalue are treated as above it
// (symbolic perturbation), so every crossing lies strictly inside an edge or a spoke.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hairtubes/mesh.h"

namespace hairtubes {

// A point on the surface: inside fan triangle (centre of `face`, corner `corner`, corner `corner+1` mod n)
// with barycentric weights (1 − b1 − b2, b1, b2). Enough to recover position, UV and colour exactly.
struct SurfacePoint {
  uint32_t face = 0;
  uint32_t corner = 0;
  double b1 = 0, b2 = 0;
};

// Position of a surface point on `mesh`.
Vec3 surfacePosition(const PolyMesh& mesh, const SurfacePoint& p);
// Weights of the face's corners (size = face size) that reproduce p: centre weight spread evenly.
std::vector<double> cornerWeights(const PolyMesh& mesh, const SurfacePoint& p);

struct Isoline {
  double value = 0;
  bool closed = false;
  std::vector<Vec3> points;          // for a closed loop the first point is not repeated
  std::vector<SurfacePoint> where;   // parallel to points
  double length() const;             // includes the closing segment when closed
};

// All connected level-set curves of `field` at `value`, in a deterministic order (by their first face).
// Each point's SurfacePoint is in the fan triangle of the segment leaving it (for the last point of an open
// curve, the segment arriving), so points[i] → points[i+1] lies in where[i]'s triangle.
std::vector<Isoline> traceIsolines(const PolyMesh& mesh, const Eigen::VectorXd& field, double value);

// Per-face minimum and maximum of a field (#F each). Tracing many values of one field with them skips the
// faces a value misses without reading their corners: same result as the overload above, faster.
struct FaceRanges {
  std::vector<double> min, max;
  // Optional (indexFaceRanges): bucket k lists, in increasing order, the faces whose [min, max] meets value
  // bucket k, so a trace tests one bucket's faces instead of all. Empty: every face is tested.
  double bucketLo = 0, bucketScale = 0;
  std::vector<uint32_t> bucketStart, bucketFaces;
};
FaceRanges faceRanges(const PolyMesh& mesh, const Eigen::VectorXd& field);
// Builds the bucket index of `ranges` (call it after any change to min/max): same curves, fewer tests.
void indexFaceRanges(FaceRanges& ranges);
std::vector<Isoline> traceIsolines(const PolyMesh& mesh, const Eigen::VectorXd& field, double value,
                                   const FaceRanges& ranges);

// Level sets of a periodic field (period 1, values in [0, 1): a ring's θ, docs/method.md §3) at `value`: the field is
// re-centred to frac(field − value + ½) and traced at ½, skipping the faces that straddle its seam (a corner
// range above ½), where the raw values jump from ~1 back to ~0. Isoline::value is `value`.
std::vector<Isoline> tracePeriodicIsolines(const PolyMesh& mesh, const Eigen::VectorXd& field, double value);

}  // namespace hairtubes
