// Outer strands, inner strands and their attributes (docs/method.md §6 last item, §7, §8; paper §2.3–2.4).
//
// Layout of the work: the n outer strands are built at ring resolution first (smoothed and projected if
// asked); their per-ring mean is c_k, and every inner strand is the fixed blend c_k + r·(R_k(θ) − c_k)
// of them (so with no smoothing R_k is exactly ring k, and with smoothing the inner hair follows the
// smoothed outer hair instead of leaving it); a card's inner strands sit on its rings' arcs instead (a chord
// leaves a bent sheet). Then each strand is upsampled, measured by arc length and
// written straight into the flat float arrays; the only allocations are per call, never per strand.
#include <algorithm>
#include <cmath>

#include "hairtubes/loop_hints.h"
#include "hairtubes/rng.h"
#include "hairtubes/strands.h"

namespace hairtubes {
namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr double kInvPhi = 0.61803398874989484820458683436564;  // (√5 − 1)/2, the golden ratio's inverse

// θ as a float strictly below 2π (float(2π) rounds up past it).
float thetaToFloat(double theta) {
  float f = float(theta);
  if (!(double(f) < kTwoPi)) f = std::nextafter(float(kTwoPi), 0.0f);
  return f < 0 ? 0.0f : f;
}

RootAttribute sampleRoot(const PolyMesh& mesh, const Ring& ring0, int j) {
  RootAttribute a;
  if (size_t(j) >= ring0.where.size()) return a;
  const SurfacePoint& sp = ring0.where[size_t(j)];
  if (sp.face >= mesh.faceCount()) return a;
  const bool hasUV = mesh.cornerUV.size() == mesh.faceVerts.size() && !mesh.faceVerts.empty();
  const bool hasColor = mesh.vertexColor.size() == mesh.positions.size() && !mesh.positions.empty();
  if (!hasUV && !hasColor) return a;
  const std::vector<double> w = cornerWeights(mesh, sp);
  const size_t n = std::min(w.size(), mesh.faceSize(sp.face));
  const uint32_t* v = mesh.face(sp.face);
  if (hasUV) {
    a.uv.setZero();
    for (size_t c = 0; c < n; ++c) a.uv += w[c] * mesh.cornerUV[mesh.faceStart[sp.face] + c];
  }
  if (hasColor) {
    a.color.setZero();
    for (size_t c = 0; c < n; ++c) a.color += w[c] * mesh.vertexColor[v[c]];
  }
  return a;
}

// Uniform Catmull–Rom weights for P0..P3 at parameter s (no pow: a polynomial).
void catmullRomWeights(double s, double w[4]) {
  const double s2 = s * s, s3 = s2 * s;
  w[0] = 0.5 * (-s + 2 * s2 - s3);
  w[1] = 0.5 * (2 - 5 * s2 + 3 * s3);
  w[2] = 0.5 * (s + 4 * s2 - 3 * s3);
  w[3] = 0.5 * (-s2 + s3);
}

// One strand's ring-resolution lanes (x, y, z of N samples each, `src`) upsampled into P-point lanes (`dst`): ring
// points kept exactly, U−1 uniform Catmull–Rom points between (ends mirrored, or wrapped); inserted(k, x) may move
// the point inserted after ring sample k (projection onto the surface). cw: the weights per insert.
template <class Inserted>
void upsampleLanes(const double* src, int N, int U, int P, bool periodic, const double* cw, double* dst,
                   Inserted inserted) {
  for (int k = 0; k < (periodic ? N : N - 1); ++k) {
    const int k0m = periodic ? (k + N - 1) % N : k - 1, k2 = (k + 1) % N, k3 = periodic ? (k + 2) % N : k + 2;
    double p0[3], p1[3], p2[3], p3[3];
    for (int c = 0; c < 3; ++c) {
      const double* lane = src + size_t(c) * N;
      p1[c] = lane[k];
      p2[c] = lane[k2];
      p0[c] = (periodic || k > 0) ? lane[k0m] : 2 * p1[c] - p2[c];
      p3[c] = (periodic || k + 2 < N) ? lane[k3] : 2 * p2[c] - p1[c];
      dst[size_t(c) * P + size_t(k) * U] = p1[c];
    }
    for (int q = 1; q < U; ++q) {
      const double* w = &cw[size_t(q - 1) * 4];
      Vec3 x;
      for (int c = 0; c < 3; ++c) x[c] = w[0] * p0[c] + w[1] * p1[c] + w[2] * p2[c] + w[3] * p3[c];
      inserted(k, x);
      for (int c = 0; c < 3; ++c) dst[size_t(c) * P + size_t(k) * U + q] = x[c];
    }
  }
  if (!periodic)
    for (int c = 0; c < 3; ++c) dst[size_t(c) * P + size_t(P) - 1] = src[size_t(c) * N + size_t(N) - 1];
}

// A card ring's arc by cumulative length, for inner card strands (§7).
struct ArcTable {
  const Ring* ring = nullptr;
  std::vector<double> cum;  // cum[i]: arc length up to arc point i
};

// The arc point at fraction s ∈ [0, 1] of its length (on the segment's fan triangle), and that face.
Vec3 arcPoint(const ArcTable& a, double s, int64_t& face) {
  const std::vector<Vec3>& p = a.ring->arc;
  const size_t m = p.size();
  const double total = a.cum.back();
  if (m == 1 || !(total > 0)) {
    face = a.ring->arcWhere.empty() ? -1 : int64_t(a.ring->arcWhere[0].face);
    return p[0];
  }
  const double target = std::min(1.0, std::max(0.0, s)) * total;
  size_t seg = size_t(std::upper_bound(a.cum.begin(), a.cum.end(), target) - a.cum.begin());
  seg = seg == 0 ? 0 : std::min(seg - 1, m - 2);
  const double len = a.cum[seg + 1] - a.cum[seg];
  const double w = len > 0 ? std::min(1.0, std::max(0.0, (target - a.cum[seg]) / len)) : 0.0;
  face = int64_t(a.ring->arcWhere[seg].face);
  return (1 - w) * p[seg] + w * p[seg + 1];
}

}  // namespace

void upsampleMedialAxis(const std::vector<Vec3>& centroid, const std::vector<double>& ringRadius, int upsample,
                        std::vector<float>& axis, std::vector<float>& axisRadius, bool periodic) {
  const int N = int(std::min(centroid.size(), ringRadius.size()));
  const int U = std::max(1, upsample);
  const int P = N > 0 ? (periodic ? N * U : (N - 1) * U + 1) : 0;
  axis.resize(size_t(P) * 3);
  axisRadius.resize(size_t(P));
  std::vector<double> cw(size_t(U - 1) * 4);
  for (int q = 1; q < U; ++q) catmullRomWeights(double(q) / U, &cw[size_t(q - 1) * 4]);
  // Centroids upsampled by the same Catmull–Rom as the strands (ends mirrored, or wrapped); radius linear.
  for (int k = 0; k < N; ++k) {
    const bool last = k + 1 == N && !periodic;
    for (int q = 0; q < (last ? 1 : U); ++q) {
      Vec3 x = centroid[size_t(k)];
      double rad = ringRadius[size_t(k)];
      if (q > 0) {
        const size_t k2 = size_t((k + 1) % N);
        const Vec3& p1 = centroid[size_t(k)];
        const Vec3& p2 = centroid[k2];
        const Vec3 p0 = periodic ? centroid[size_t((k + N - 1) % N)] : (k > 0 ? centroid[size_t(k) - 1] : Vec3(2 * p1 - p2));
        const Vec3 p3 = periodic ? centroid[size_t((k + 2) % N)] : (k + 2 < N ? centroid[size_t(k) + 2] : Vec3(2 * p2 - p1));
        const double* w = &cw[size_t(q - 1) * 4];
        x = w[0] * p0 + w[1] * p1 + w[2] * p2 + w[3] * p3;
        const double f = double(q) / U;
        rad = (1 - f) * ringRadius[size_t(k)] + f * ringRadius[k2];
      }
      const size_t i = size_t(k) * U + size_t(q);
      for (int c = 0; c < 3; ++c) axis[i * 3 + size_t(c)] = float(x[c]);
      axisRadius[i] = float(rad);
    }
  }
}

RingPosition ringPosition(double theta, int n) {
  RingPosition p;
  if (n <= 0) return p;
  const double a = theta / kTwoPi * n;
  const double fl = std::floor(a);
  p.f = a - fl;
  // θ in [0, 2π) puts fl in [0, n): the same j0 and j1 without the integer divisions (slow in wasm; three per
  // strand of a fractured tube showed as 5 % of its restyle).
  if (fl >= 0 && fl < n) {
    p.j0 = int(fl);
    p.j1 = p.j0 + 1 == n ? 0 : p.j0 + 1;
    return p;
  }
  p.j0 = ((int(fl) % n) + n) % n;
  p.j1 = (p.j0 + 1) % n;
  return p;
}

void resizeStrandSet(StrandSet& out, int S, int P, bool width) {
  out.strands = S;
  out.pointsPerStrand = P;
  out.positions.resize(size_t(S) * P * 3);
  out.t.resize(size_t(S) * P);
  if (width)
    out.width.resize(size_t(S) * P);
  else
    std::vector<float>().swap(out.width);
  out.r.resize(size_t(S));
  out.theta.resize(size_t(S));
  out.flags.resize(size_t(S));
  out.rootUV.resize(size_t(S) * 2);
  out.color.resize(size_t(S) * 3);
  out.clump.assign(size_t(S), 0u);
  out.blend.pieces.clear();
  out.blend.r.clear();
  out.blend.theta.clear();
  out.blend.source.clear();
  out.blend.piece.clear();
}

std::vector<RootAttribute> outerRootAttributes(const PolyMesh& mesh, const Ring& ring0) {
  std::vector<RootAttribute> out(ring0.points.size());
  for (size_t j = 0; j < out.size(); ++j) out[j] = sampleRoot(mesh, ring0, int(j));
  return out;
}

RootAttribute innerRootAttribute(const std::vector<RootAttribute>& outer, double r, double theta) {
  RootAttribute a;
  const int n = int(outer.size());
  if (n == 0) return a;
  RootAttribute mean;
  mean.uv.setZero();
  mean.color.setZero();
  for (const RootAttribute& o : outer) {
    mean.uv += o.uv;
    mean.color += o.color;
  }
  mean.uv /= double(n);
  mean.color /= double(n);
  const auto [j0, j1, f] = ringPosition(theta, n);
  a.uv = mean.uv + r * (((1 - f) * outer[size_t(j0)].uv + f * outer[size_t(j1)].uv) - mean.uv);
  a.color = mean.color + r * (((1 - f) * outer[size_t(j0)].color + f * outer[size_t(j1)].color) - mean.color);
  return a;
}

std::vector<std::pair<double, double>> innerCoordinates(int count, const Ramp& density, double jitter,
                                                        uint64_t seed, int tubeId, SunflowerPattern* kept) {
  std::vector<std::pair<double, double>> out;
  if (count <= 0) return out;
  try {
    out.reserve(size_t(count));
  } catch (...) {  // std::bad_alloc: no coordinates rather than a throw
    return out;
  }
  const double jit = jitter > 0 ? std::min(jitter, 1.0) : 0.0;  // NaN -> 0
  const RadialSampler& sampler = sharedRadialSampler(density);
  size_t node = 0;  // the sampler's last node: u grows with i
  if (kept && kept->count == count && kept->jitter == jit && kept->seed == seed && kept->tubeId == tubeId &&
      kept->u.size() == size_t(count) && kept->theta.size() == size_t(count)) {
    const double *u = kept->u.data(), *theta = kept->theta.data();
    for (int i = 0; i < count; ++i) out.emplace_back(sampler.radius(u[i], node), theta[i]);
    return out;
  }
  if (kept) {
    kept->count = -1;  // holds nothing until it is filled below
    try {
      kept->u.resize(size_t(count));
      kept->theta.resize(size_t(count));
    } catch (...) {  // std::bad_alloc: nothing kept
      kept->u = {};
      kept->theta = {};
      kept = nullptr;
    }
  }
  Rng rng(mixSeed(seed, uint64_t(int64_t(tubeId))));
  const double offset = rng.uniform();  // per-tube rotation of the sunflower
  const double M = double(count);
  for (int i = 0; i < count; ++i) {
    // Always two draws per point, so jitter = 0 and jitter > 0 share the stream.
    const double ju = rng.uniform() - 0.5, jt = rng.uniform() - 0.5;
    // Sunflower pattern (§7): area coordinate u in the i-th of M equal cells, jittered within it.
    const double u = std::min(1.0, std::max(0.0, (double(i) + 0.5 + jit * ju) / M));
    // One cell in θ: neighbours in the pattern sit ~√(π/M) apart at pattern radius √u, i.e. a fraction
    // 1/(2√(πM)·√u) of the circumference (capped at a full turn near the centre).
    const double r0 = std::sqrt(u);
    const double cellT = r0 > 0 ? std::min(1.0, 1.0 / (2.0 * std::sqrt(3.14159265358979323846 * M) * r0)) : 1.0;
    double f = double(i) * kInvPhi + offset + jit * jt * cellT;
    f -= std::floor(f);
    double theta = kTwoPi * f;
    if (!(theta < kTwoPi) || theta < 0) theta = 0;
    out.emplace_back(sampler.radius(u, node), theta);
    if (kept) {
      kept->u[size_t(i)] = u;
      kept->theta[size_t(i)] = theta;
    }
  }
  if (kept) {
    kept->count = count;
    kept->jitter = jit;
    kept->seed = seed;
    kept->tubeId = tubeId;
  }
  return out;
}

namespace {
// An empty set that keeps its vectors' capacity.
void clearKeepingCapacity(StrandSet& out) {
  out.strands = out.pointsPerStrand = 0;
  for (auto* v : {&out.positions, &out.t, &out.width, &out.r, &out.theta, &out.rootUV, &out.color, &out.axis,
                  &out.axisRadius})
    v->clear();
  out.flags.clear();
  out.clump.clear();
  out.blend = StrandBlend{};
}

// strandWidths with the taper's evaluator made: a loop has no tip (its width is the root's all along), and a
// constant taper is its root value everywhere.
void widthsOf(const RampEvaluator& taper, double rootWidth, bool periodic, const float* t, size_t n, float* out) {
  if (periodic || taper.constant())
    std::fill(out, out + n, float(rootWidth * taper.eval(0.0)));
  else
    taper.evalScaled(t, n, rootWidth, out);
}

// slice null: the whole set, sized here. Else one sub-tube's strands into [slice->base, +S) of `out`
// (buildStrandSlice); false when they do not fit.
bool buildStrandsImpl(StrandSet& out, const PolyMesh& mesh, const RingSet& ringSet, const StrandParams& params,
                      int tubeId, StrandSlice* slice) {
  // The arrays are resized, not cleared, below: a restyle of the same size then neither zero-fills nor
  // page-faults them again.
  const std::vector<Ring>& rings = ringSet.rings;
  const int N = int(rings.size());
  const int n = N > 0 ? int(rings[0].points.size()) : 0;
  bool valid = N > 0 && n > 0 && params.hairsPerTube > 0;
  for (const Ring& ring : rings) valid = valid && int(ring.points.size()) == n;  // rings.cpp guarantees it
  if (!valid) {
    if (slice) return false;
    clearKeepingCapacity(out);
    return true;
  }

  const int S = params.hairsPerTube;
  const int outerCount = std::min(S, n);  // fewer hairs than ring points: evenly spaced outer strands only
  const int innerCount = S - outerCount;
  const int U = std::max(1, params.upsample);
  const bool periodic = ringSet.periodic;
  const int P = periodic ? N * U : (N - 1) * U + 1;

  // --- outer strands at ring resolution, strand-major: outer[j·N + k] (§6) ---
  std::vector<Vec3> outer(size_t(n) * size_t(N));
  std::vector<int64_t> face(size_t(n) * size_t(N), -1);  // the face each point lies on (-1 unknown)
  for (int k = 0; k < N; ++k) {
    const Ring& ring = rings[size_t(k)];
    const bool hasWhere = int(ring.where.size()) == n;
    for (int j = 0; j < n; ++j) {
      outer[size_t(j) * N + k] = ring.points[size_t(j)];
      if (hasWhere) face[size_t(j) * N + k] = ring.where[size_t(j)].face;
    }
  }
  const bool smooth = params.smoothingIterations > 0 && N >= 3;
  const int k0 = periodic ? 0 : 1, k1 = periodic ? N : N - 1;  // the points smoothing moves
  const bool projectRings = params.project && smooth;
  const bool projectInserted = params.project && U > 1;
  FaceAdjacency adjacency;
  if (projectRings || projectInserted) adjacency = faceAdjacency(mesh);
  // Jacobi Laplacian smoothing along one strand's N ring points, root and tip fixed (a closed strand: all
  // points, wrapping), then projected back from the faces the points came from.
  std::vector<Vec3> prev(static_cast<size_t>(N));
  auto smoothStrand = [&](Vec3* s, int64_t* fc) {
    const double a = params.smoothingStrength;
    for (int it = 0; it < params.smoothingIterations; ++it) {
      std::copy(s, s + N, prev.begin());
      for (int k = k0; k < k1; ++k)
        s[k] = prev[size_t(k)] +
               a * (0.5 * (prev[size_t((k + N - 1) % N)] + prev[size_t((k + 1) % N)]) - prev[size_t(k)]);
    }
    if (!projectRings) return;
    for (int k = k0; k < k1; ++k) {
      if (fc[k] < 0) continue;
      const SurfaceHit h = closestSurfacePointNear(mesh, adjacency, s[k], uint32_t(fc[k]));
      if (!h.found) continue;
      s[k] = h.position;
      fc[k] = h.where.face;
    }
  };
  if (smooth)
    for (int j = 0; j < n; ++j) smoothStrand(&outer[size_t(j) * N], &face[size_t(j) * N]);
  // A card (every ring a flat ring with its arc): inner strands lie on the arcs, not on chords (§7).
  bool cardArcs = !periodic;
  for (const Ring& ring : rings)
    cardArcs = cardArcs && ring.flat && !ring.arc.empty() && ring.arcWhere.size() + 1 == ring.arc.size();
  std::vector<ArcTable> arcs(cardArcs ? size_t(N) : 0);
  for (size_t k = 0; k < arcs.size(); ++k) {
    arcs[k].ring = &rings[k];
    const std::vector<Vec3>& p = rings[k].arc;
    arcs[k].cum.assign(p.size(), 0.0);
    for (size_t i = 1; i < p.size(); ++i) arcs[k].cum[i] = arcs[k].cum[i - 1] + (p[i] - p[i - 1]).norm();
  }
  std::vector<int64_t> innerFace(static_cast<size_t>(N), -1);
  // c_k: mean of the (final) outer points of ring k, i.e. the resampled ring's centroid (§7).
  std::vector<Vec3> centroid(size_t(N), Vec3::Zero());
  for (int k = 0; k < N; ++k) {
    Vec3 c = Vec3::Zero();
    for (int j = 0; j < n; ++j) c += outer[size_t(j) * N + k];
    centroid[size_t(k)] = c / double(n);
  }

  // --- root attributes of the outer strands; inner strands interpolate them (§8) ---
  std::vector<RootAttribute> rootAttr(static_cast<size_t>(n));
  RootAttribute meanAttr;
  meanAttr.uv.setZero();
  meanAttr.color.setZero();
  for (int j = 0; j < n; ++j) {
    rootAttr[size_t(j)] = sampleRoot(mesh, rings[0], j);
    meanAttr.uv += rootAttr[size_t(j)].uv;
    meanAttr.color += rootAttr[size_t(j)].color;
  }
  meanAttr.uv /= double(n);
  meanAttr.color /= double(n);

  std::vector<std::pair<double, double>> ownInner;
  if (!slice) ownInner = innerCoordinates(innerCount, params.density, params.jitter, params.seed, tubeId, &out.pattern);
  const std::vector<std::pair<double, double>>& inner = slice ? *slice->inner : ownInner;

  // Strand s of this build is strand o0 + s of `out`.
  const size_t o0 = slice ? slice->base : 0;
  if (slice) {
    if (out.pointsPerStrand != P || o0 + size_t(S) > size_t(out.strands) || !slice->piece ||
        int(inner.size()) != innerCount)
      return false;
  } else {
    resizeStrandSet(out, S, P, params.perPointWidth);
  }

  std::vector<double> cw(size_t(std::max(0, U - 1)) * 4);
  for (int q = 1; q < U; ++q) catmullRomWeights(double(q) / U, &cw[size_t(q - 1) * 4]);

  // The medial axis per point index; its radius is the mean distance of the (final) outer points of ring k
  // from c_k.
  std::vector<double> ringRadius(size_t(N), 0.0);
  for (int k = 0; k < N; ++k) {
    double sum = 0;
    for (int j = 0; j < n; ++j) sum += (outer[size_t(j) * N + k] - centroid[size_t(k)]).norm();
    ringRadius[size_t(k)] = sum / n;
  }
  std::vector<float> sliceAxisRadius;  // a sub-tube's axis is its piece's (the set's axis is the parent's)
  if (slice) upsampleMedialAxis(centroid, ringRadius, U, slice->piece->axis, sliceAxisRadius, periodic);
  else upsampleMedialAxis(centroid, ringRadius, U, out.axis, out.axisRadius, periodic);
  const uint32_t periodicFlag = periodic ? uint32_t(kStrandPeriodic) : 0u;

  // Outer strands and centroids as coordinate lanes (x of every point, then y, then z), so the per-point loops
  // below run over plain double arrays and vectorise. Every expression keeps the operation order of the Vec3
  // code it replaced (norm() is √(x² + (y² + z²)) under EIGEN_DONT_VECTORIZE), so the floats are unchanged.
  std::vector<double> outerLanes(size_t(n) * size_t(N) * 3), centroidLanes(size_t(N) * 3);
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < N; ++k)
      for (int c = 0; c < 3; ++c) outerLanes[(size_t(j) * 3 + size_t(c)) * N + k] = outer[size_t(j) * N + k][c];
  for (int k = 0; k < N; ++k)
    for (int c = 0; c < 3; ++c) centroidLanes[size_t(c) * N + k] = centroid[size_t(k)][c];
  const RampEvaluator taper(params.taper);

  std::vector<Vec3> ringPts(static_cast<size_t>(N));
  std::vector<double> ringLanes(size_t(N) * 3), pointLanes(size_t(P) * 3), cum(static_cast<size_t>(P));
  double* const rx = ringLanes.data();
  double* const ry = rx + N;
  double* const rz = ry + N;
  // Without upsampling the ring points are the strand's points.
  double* const px = U == 1 ? rx : pointLanes.data();
  double* const py = U == 1 ? ry : px + P;
  double* const pz = U == 1 ? rz : py + P;
  const double* const cx = centroidLanes.data();  // then the y and z lanes
  auto lanesFromVec3 = [&](const Vec3* v) {
    for (int k = 0; k < N; ++k) {
      rx[k] = v[k].x();
      ry[k] = v[k].y();
      rz[k] = v[k].z();
    }
  };
  // The blend (StrandBlend): ring strands upsampled like the strands below, without projection.
  // A slice writes its per-strand blend only when the caller sized the set's blend arrays.
  StrandBlend& blend = out.blend;
  const bool describe = !cardArcs && (!slice || blend.source.size() == size_t(out.strands));
  if (slice) slice->described = !cardArcs;
  if (!cardArcs) {
    if (!slice) blend.pieces.resize(1);
    StrandBlend::Piece& piece = slice ? *slice->piece : blend.pieces[0];
    piece.ringSamples = n;
    piece.ringStrands.resize(size_t(n) * size_t(P) * 3);
    if (!slice) {
      piece.axis = out.axis;
      blend.r.resize(size_t(S));
      blend.theta.resize(size_t(S));
      blend.source.resize(size_t(S));
      blend.piece.assign(size_t(S), 0u);
    }
    for (int j = 0; j < n; ++j) {
      const double* o = &outerLanes[size_t(j) * 3 * N];
      const double* lanes = o;  // U = 1: the ring points are the strand's points
      if (U > 1) {
        upsampleLanes(o, N, U, P, periodic, cw.data(), pointLanes.data(), [](int, Vec3&) {});
        lanes = pointLanes.data();
      }
      float* dst = &piece.ringStrands[size_t(j) * size_t(P) * 3];
      HT_SCALAR_LOOP
      for (int i = 0; i < P; ++i)
        for (int c = 0; c < 3; ++c) dst[size_t(i) * 3 + size_t(c)] = float(lanes[size_t(c) * P + size_t(i)]);
    }
  }
  for (int s = 0; s < S; ++s) {
    const size_t so = o0 + size_t(s);
    const bool isOuter = s < outerCount;
    int j = 0;
    if (isOuter) {
      j = int((int64_t(s) * n) / outerCount);
      const double* o = &outerLanes[size_t(j) * 3 * N];
      std::copy(o, o + 3 * size_t(N), rx);
      out.r[so] = 1.0f;
      out.theta[so] = thetaToFloat(kTwoPi * j / n);
      out.flags[so] = kStrandOuter | periodicFlag;
      if (describe) {
        blend.r[so] = 1.0f;
        blend.theta[so] = out.theta[so];
        blend.source[so] = projectInserted ? StrandBlend::kOwnPoints : int32_t(j);
      }
      const RootAttribute& ra = rootAttr[size_t(j)];
      out.rootUV[so * 2] = float(ra.uv.x());
      out.rootUV[so * 2 + 1] = float(ra.uv.y());
      for (int c = 0; c < 3; ++c) out.color[so * 3 + size_t(c)] = float(ra.color[c]);
    } else {
      const double r = inner[size_t(s - outerCount)].first, theta = inner[size_t(s - outerCount)].second;
      // Parametric angle (§7), linear between samples j0 and j1.
      const auto [j0, j1, f] = ringPosition(theta, n);
      if (cardArcs) {
        // Sample j sits at arc fraction min(2j, 2n − 2j)/n (the arc out and back); r = 0 is the arc's middle.
        auto frac = [n](int jj) { return double(std::min(2 * jj, 2 * n - 2 * jj)) / double(n); };
        const double a = (1 - f) * frac(j0) + f * frac(j1);
        const double sArc = 0.5 + r * (a - 0.5);
        for (int k = 0; k < N; ++k) ringPts[size_t(k)] = arcPoint(arcs[size_t(k)], sArc, innerFace[size_t(k)]);
        if (smooth) smoothStrand(ringPts.data(), innerFace.data());
        lanesFromVec3(ringPts.data());
      } else {
        // c_k + r·(((1 − f)·o0 + f·o1) − c_k), per coordinate lane.
        const double g = 1 - f;
        const double* o0 = &outerLanes[size_t(j0) * 3 * N];
        const double* o1 = &outerLanes[size_t(j1) * 3 * N];
        for (int k = 0; k < 3 * N; ++k) rx[k] = cx[k] + r * ((g * o0[k] + f * o1[k]) - cx[k]);
      }
      out.r[so] = float(r);
      out.theta[so] = thetaToFloat(theta);
      out.flags[so] = periodicFlag;
      if (describe) {
        blend.r[so] = out.r[so];
        blend.theta[so] = out.theta[so];
        blend.source[so] = StrandBlend::kBlended;
      }
      // Attributes as positions: interpolate at θ, then toward the ring-0 mean by r.
      const RootAttribute &a0 = rootAttr[size_t(j0)], &a1 = rootAttr[size_t(j1)];
      const Vec2 uv = meanAttr.uv + r * (((1 - f) * a0.uv + f * a1.uv) - meanAttr.uv);
      const Vec3 col = meanAttr.color + r * (((1 - f) * a0.color + f * a1.color) - meanAttr.color);
      out.rootUV[so * 2] = float(uv.x());
      out.rootUV[so * 2 + 1] = float(uv.y());
      for (int c = 0; c < 3; ++c) out.color[so * 3 + size_t(c)] = float(col[c]);
    }

    // Upsample: ring points kept exactly, U−1 uniform Catmull–Rom points between (ends mirrored).
    if (U > 1) {
      const bool projectHere = (isOuter || cardArcs) && projectInserted;
      upsampleLanes(rx, N, U, P, periodic, cw.data(), pointLanes.data(), [&](int k, Vec3& x) {
        if (!projectHere) return;
        const int64_t fc = isOuter ? face[size_t(j) * N + k] : innerFace[size_t(k)];
        if (fc < 0) return;
        const SurfaceHit h = closestSurfacePointNear(mesh, adjacency, x, uint32_t(fc));
        if (h.found) x = h.position;
      });
    }

    // t by arc length (§8): segment lengths (vectorised), then their running sum.
    cum[0] = 0;
    for (int i = 1; i < P; ++i) {
      const double dx = px[i] - px[i - 1], dy = py[i] - py[i - 1], dz = pz[i] - pz[i - 1];
      cum[size_t(i)] = std::sqrt(dx * dx + (dy * dy + dz * dz));
    }
    for (int i = 1; i < P; ++i) cum[size_t(i)] += cum[size_t(i) - 1];
    // A closed strand's length includes the closing segment, so t stays below 1 (the seam is t = 0).
    double closing = 0;
    if (periodic) {
      const double dx = px[0] - px[P - 1], dy = py[0] - py[P - 1], dz = pz[0] - pz[P - 1];
      closing = std::sqrt(dx * dx + (dy * dy + dz * dz));
    }
    const double total = cum[size_t(P) - 1] + closing;
    const double invTotal = total > 0 ? 1.0 / total : 0.0;
    float* pos = &out.positions[so * size_t(P) * 3];
    float* tt = &out.t[so * size_t(P)];
    HT_SCALAR_LOOP
    for (int i = 0; i < P; ++i) {
      pos[3 * i] = float(px[i]);
      pos[3 * i + 1] = float(py[i]);
      pos[3 * i + 2] = float(pz[i]);
    }
    if (P == 1) {
      tt[0] = 0.0f;
    } else if (total > 0) {
      for (int i = 0; i < P; ++i) tt[i] = float(std::min(1.0, cum[size_t(i)] * invTotal));
    } else {
      for (int i = 0; i < P; ++i) tt[i] = float(double(i) / (P - 1));
    }
    if (P > 1 && !periodic) tt[P - 1] = 1.0f;
    if (periodic)
      for (int i = 0; i < P; ++i) tt[i] = tt[i] < 1.0f ? tt[i] : std::nextafter(1.0f, 0.0f);
    if (params.perPointWidth) widthsOf(taper, params.rootWidth, periodic, tt, size_t(P), &out.width[so * size_t(P)]);
  }
  return true;
}
}  // namespace

void buildStrandsInto(StrandSet& out, const PolyMesh& mesh, const RingSet& ringSet, const StrandParams& params,
                      int tubeId) {
  try {
    buildStrandsImpl(out, mesh, ringSet, params, tubeId, nullptr);
  } catch (...) {  // only std::bad_alloc can get here (an absurd hairsPerTube): no strands, no throw
    out = StrandSet{};
  }
}

bool buildStrandSlice(StrandSet& out, const PolyMesh& mesh, const RingSet& ringSet, const StrandParams& params,
                      int tubeId, StrandSlice& slice) {
  return buildStrandsImpl(out, mesh, ringSet, params, tubeId, &slice);  // bad_alloc: the caller's
}

void strandWidths(const float* t, size_t n, bool periodic, double rootWidth, const Ramp& taper, float* out) {
  widthsOf(RampEvaluator(taper), rootWidth, periodic, t, n, out);
}

StrandSet buildStrands(const PolyMesh& mesh, const RingSet& ringSet, const StrandParams& params, int tubeId) {
  StrandSet out;
  buildStrandsInto(out, mesh, ringSet, params, tubeId);
  return out;
}

}  // namespace hairtubes
