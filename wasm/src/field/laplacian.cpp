// Polygon Laplace–Beltrami operator of de Goes, Butts & Desbrun 2020, "Discrete Differential Operators on
// Polygonal Meshes" (docs/method.md §2). L is PSD; mass is lumped.
//
// The local operator is written once as a template over the face size: fixed sizes for triangles and quads
// (no heap allocation per face, which keeps assembly of a 2,300-vertex tube well under a millisecond) and a
// bounded-dynamic size for small n-gons; only faces with more than kMaxStack corners allocate.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <vector>

#include "hairtubes/laplacian.h"

namespace hairtubes {
namespace {

constexpr int kMaxStack = 16;

// Needles (below, docs/method.md §2): a mesh whose area-weighted median face aspect exceeds kNeedleAspect has its
// faces shortened to kNeedleFaceAspect.
constexpr double kNeedleAspect = 1e5, kNeedleFaceAspect = 100;

// L_f for a face with n corners given by `x(i)` (a callable returning the i-th position). N is the fixed
// size (3, 4) or Eigen::Dynamic; MaxN bounds the storage of the dynamic case.
// `maxAspect` > 0 (a needle, below): a face whose aspect (longest edge² / area) exceeds it is first shortened
// along its longest edge until its aspect is maxAspect; `shortenedArea` (if given) gets its area then.
// `detectAbove` > 0: `*above` is set when the face's aspect (before any shortening) exceeds it.
template <int N, int MaxN, class Corner>
Eigen::Matrix<double, N, N, 0, MaxN, MaxN> local(int n, const Corner& x, double lambda, double maxAspect = 0,
                                                 double* shortenedArea = nullptr, double detectAbove = 0,
                                                 bool* above = nullptr) {
  using MatN = Eigen::Matrix<double, N, N, 0, MaxN, MaxN>;
  using Mat3N = Eigen::Matrix<double, 3, N, 0, 3, MaxN>;
  using MatN3 = Eigen::Matrix<double, N, 3, 0, MaxN, 3>;

  // Work relative to the corner average: the operator is translation invariant and this keeps the vector
  // area accurate for faces far from the origin.
  Vec3 c = Vec3::Zero();
  for (int i = 0; i < n; ++i) c += x(i);
  c /= double(n);
  MatN3 X(n, 3);
  for (int i = 0; i < n; ++i) X.row(i) = (x(i) - c).transpose();

  // E = D X: rows e_i = x_{i+1} − x_i; vector area a = ½ Σ x_i × x_{i+1}; l2 the longest edge².
  MatN3 E(n, 3);
  Vec3 a = Vec3::Zero();
  double l2 = 0;
  auto edgesAndArea = [&]() {
    a = Vec3::Zero();
    l2 = 0;
    for (int i = 0; i < n; ++i) {
      const int j = (i + 1) % n;
      E.row(i) = X.row(j) - X.row(i);
      a += Vec3(X.row(i)).cross(Vec3(X.row(j)));
      if (detectAbove > 0 || maxAspect > 0) l2 = std::max(l2, E.row(i).squaredNorm());
    }
    a *= 0.5;
  };
  edgesAndArea();
  double area = a.norm();
  if (detectAbove > 0 && l2 > detectAbove * area) *above = true;
  if (maxAspect > 0) {
    int longest = 0;
    for (int i = 1; i < n; ++i)
      if (E.row(i).squaredNorm() > E.row(longest).squaredNorm()) longest = i;
    if (l2 > maxAspect * area) {
      const Vec3 d = E.row(longest).transpose() / std::sqrt(l2);
      const double shrink = maxAspect * area / l2;  // the aspect scales with the length along d
      const Eigen::Matrix<double, N, 1, 0, MaxN, 1> along = X * d;
      X -= (1 - shrink) * along * d.transpose();
      edgesAndArea();
      area = a.norm();
    }
    if (shortenedArea) *shortenedArea = area;
  }
  const Vec3 nrm = a / area;

  // G = −(1/A_f)[n]ₓ Eᵀ A; column i is n × (x_{i−1} − x_{i+1}) / (2 A_f) (de Goes et al. 2020, eq. 5).
  Mat3N G(3, n);
  for (int i = 0; i < n; ++i) {
    const int prev = (i + n - 1) % n, next = (i + 1) % n;
    const Vec3 d = Vec3(X.row(prev)) - Vec3(X.row(next));
    G.col(i) = nrm.cross(d) / (2.0 * area);
  }

  // P = D − E G: what a linear function cannot explain along the edges (vanishes on triangles).
  MatN P(n, n);
  P.noalias() = -E * G;
  for (int i = 0; i < n; ++i) {
    P(i, i) -= 1.0;
    P(i, (i + 1) % n) += 1.0;
  }
  MatN Lf(n, n);
  Lf.noalias() = area * (G.transpose() * G);
  Lf.noalias() += lambda * (P.transpose() * P);
  return Lf;
}

template <class Corner>
Eigen::MatrixXd localAny(int n, const Corner& x, double lambda) {
  if (n == 3) return local<3, 3>(n, x, lambda);
  if (n == 4) return local<4, 4>(n, x, lambda);
  if (n <= kMaxStack) return local<Eigen::Dynamic, kMaxStack>(n, x, lambda);
  return local<Eigen::Dynamic, Eigen::Dynamic>(n, x, lambda);
}

// Scatter one local matrix into the triplet list.
template <class Mat>
void scatter(const Mat& Lf, const uint32_t* v, int n, std::vector<Eigen::Triplet<double, int>>& trip) {
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) trip.emplace_back(int(v[i]), int(v[j]), Lf(i, j));
}

}  // namespace

Eigen::MatrixXd localLaplacian(const Eigen::MatrixX3d& corners, double lambda) {
  const int n = int(corners.rows());
  if (n < 3) return Eigen::MatrixXd::Zero(n, n);
  auto x = [&](int i) -> Vec3 { return corners.row(i).transpose(); };
  return localAny(n, x, lambda);
}

namespace {

// Needles (docs/method.md §2): the weights along a face of aspect κ (longest edge² / area; a rectangle's length over
// its width) are about 1/κ² of those across it, and the field's error grows as 1e-16·κ² (measured on a straight
// 16 × 12 tube: 1e-7 at κ = 2.3e4, 1e-5 at 2.3e5, 0.09 at 2.3e7, singular from 2.3e8). A mesh whose area-weighted
// median face is longer than kNeedleAspect gets every face shortened along its longest edge to at most
// kNeedleFaceAspect first: the operator of the tube shortened along itself, whose level sets are still its
// cross-sections (tracing them depends on the values and the connectivity only).

// The area-weighted median face aspect (the aspect of the faces that cover half the surface: a closed tip's many
// small cap faces do not outvote the tube); 0 when no face has positive area.
double medianFaceAspect(const PolyMesh& mesh) {
  auto measure = [&](size_t f, double& l2, double& area) {
    const uint32_t* v = mesh.face(f);
    const size_t n = mesh.faceSize(f);
    l2 = 0;
    Vec3 twice = Vec3::Zero();
    for (size_t i = 0; i < n; ++i) {
      const Vec3& p = mesh.positions[v[i]];
      const Vec3& q = mesh.positions[v[(i + 1) % n]];
      l2 = std::max(l2, (q - p).squaredNorm());
      if (i > 0 && i + 1 < n) twice += (p - mesh.positions[v[0]]).cross(q - mesh.positions[v[0]]);
    }
    area = 0.5 * twice.norm();
    return area > 0 && std::isfinite(l2);
  };
  const size_t F = mesh.faceCount();
  double l2 = 0, area = 0;
  std::vector<std::pair<double, double>> aspect;  // (aspect, area)
  aspect.reserve(F);
  double total = 0;
  for (size_t f = 0; f < F; ++f)
    if (measure(f, l2, area)) {
      aspect.emplace_back(l2 / area, area);
      total += area;
    }
  if (aspect.empty()) return 0;
  std::sort(aspect.begin(), aspect.end());
  double sum = 0;
  for (const auto& a : aspect)
    if ((sum += a.second) >= 0.5 * total) return a.first;
  return aspect.back().first;
}

}  // namespace

Operators buildOperators(const PolyMesh& mesh, double lambda) {
  Operators ops;
  ops.lambda = lambda;
  const int nv = int(mesh.vertexCount());
  const size_t nf = mesh.faceCount();

  size_t ntrip = 0;
  for (size_t f = 0; f < nf; ++f) ntrip += mesh.faceSize(f) * mesh.faceSize(f);
  std::vector<Eigen::Triplet<double, int>> trip;
  // One assembly; `above` (when given) learns whether any face's aspect exceeds kNeedleAspect, which costs the
  // ordinary mesh one comparison per face.
  auto assemble = [&](double maxAspect, bool* above) {
    ops.mass = Eigen::VectorXd::Zero(nv);
    trip.clear();
    trip.reserve(ntrip);
    for (size_t f = 0; f < nf; ++f) {
      const uint32_t* v = mesh.face(f);
      const int n = int(mesh.faceSize(f));
      if (n < 3) continue;
      auto x = [&](int i) -> const Vec3& { return mesh.positions[v[i]]; };
      double shortened = 0;  // a needle's face area after shortening
      const double detect = above ? kNeedleAspect : 0;
      if (n == 3) {
        scatter(local<3, 3>(n, x, lambda, maxAspect, &shortened, detect, above), v, n, trip);
      } else if (n == 4) {
        scatter(local<4, 4>(n, x, lambda, maxAspect, &shortened, detect, above), v, n, trip);
      } else if (n <= kMaxStack) {
        scatter(local<Eigen::Dynamic, kMaxStack>(n, x, lambda, maxAspect, &shortened, detect, above), v, n, trip);
      } else {
        scatter(local<Eigen::Dynamic, Eigen::Dynamic>(n, x, lambda, maxAspect, &shortened, detect, above), v, n,
                trip);
      }
      // Lumped mass: each corner gets an equal share of the face area (docs/method.md §2), of the shortened face
      // for a needle (M and L of one surface).
      const double share = (maxAspect > 0 ? shortened : faceVectorArea(mesh, f).norm()) / double(n);
      for (int i = 0; i < n; ++i) ops.mass[v[i]] += share;
    }
  };
  bool above = false;
  assemble(0, &above);
  if (above) {
    const double median = medianFaceAspect(mesh);
    if (median > kNeedleAspect) {  // a needle: again, shortened
      ops.needleAspect = median;
      ops.needleFaceAspect = kNeedleFaceAspect;
      assemble(kNeedleFaceAspect, nullptr);
      // A shortened needle is tiny (its length now some hundred widths): its mass goes to a total of 1, which
      // scales every eigenvalue alike (L is scale-free) and keeps the eigen solve away from absolute round-off
      // floors.
      if (ops.mass.sum() > 0) ops.mass /= ops.mass.sum();
    }
  }

  Eigen::SparseMatrix<double> L(nv, nv);
  L.setFromTriplets(trip.begin(), trip.end());
  // Rounding leaves L_f asymmetric in the last bit; Spectra and LDLT read one triangle only, so make both
  // triangles agree exactly (docs/method.md §2).
  Eigen::SparseMatrix<double> Lt = L.transpose();
  ops.L = 0.5 * (L + Lt);
  ops.L.makeCompressed();
  return ops;
}

}  // namespace hairtubes
