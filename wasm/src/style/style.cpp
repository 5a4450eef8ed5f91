// Style stage: clumping, frizz and strays (docs/method.md §9; the contract is style.h).
//
// Layout of the work, per tube: whatever depends only on the point index (the axis frame, the noise harmonics,
// the radius scale) or only on t (the ramps, tabulated) is computed once; then one pass per strand reads its
// input points, adds the clump pull, the frizz and the stray push in double, and writes floats. So there is no
// trig per point and no allocation per strand.
//
// Random numbers: the stray choice draws one u per strand, in index order, from the tube's selection stream;
// everything else a strand needs comes from its own sub-stream mixSeed(purpose stream, strand), with a fixed
// number of draws. A strand's randomness therefore never depends on other strands, effects or settings.
#include "hairtubes/style.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "hairtubes/detmath.h"
#include "hairtubes/expansion.h"
#include "hairtubes/loop_hints.h"
#include "hairtubes/rng.h"

namespace hairtubes {
namespace {

// Purpose constants, xor-ed into the seed: one independent stream family per use.
constexpr uint64_t kClumpPurpose = 0x436C756D70436E74ull;       // clump centre rotation
constexpr uint64_t kFrizzPurpose = 0x4672697A7A4E6F69ull;       // frizz noise, per strand
constexpr uint64_t kStrayPickPurpose = 0x5374725069636B21ull;   // stray selection u, per strand in order
constexpr uint64_t kStrayShapePurpose = 0x5374726179536870ull;  // stray amplitude, length and noise, per strand

constexpr double kInvPhi = 0.61803398874989484820458683436564;  // golden ratio's inverse (sunflower)
constexpr int kRampSteps = 1024;         // ramps over t are tabulated at this many intervals
constexpr int kHarmonics = 3;            // harmonics per periodic noise
constexpr int kPhaseBits = 10;           // random phases are multiples of 2π/1024 (a table, no trig per strand)
constexpr double kStrayNoisePeriods = 2; // the strays' wobble: periods per strand

uint64_t tubeStream(uint64_t seed, uint64_t purpose, int tubeId) {
  return mixSeed(seed ^ purpose, uint64_t(int64_t(tubeId)));
}

double finiteOr0(double x) { return std::isfinite(x) ? x : 0.0; }

// The same ramp: the same keys (bit for bit, NaN never the same) and interpolation.
bool sameRamp(const Ramp& a, const Ramp& b) { return a.interp == b.interp && a.keys == b.keys; }

// ---------------------------------------------------------------------------------------------------------------
// Input checks and the plain copy

bool consistent(const StrandSet& in) {
  if (in.strands < 0 || in.pointsPerStrand < 0) return false;
  if (in.strands > 0 && in.pointsPerStrand == 0) return false;
  const size_t S = size_t(in.strands), SP = S * size_t(in.pointsPerStrand);
  // No widths at all is consistent too: the pipeline's sets keep none (StrandParams::perPointWidth).
  return in.positions.size() == SP * 3 && in.t.size() == SP && (in.width.size() == SP || in.width.empty()) &&
         in.flags.size() == S &&
         in.clump.size() == S && in.r.size() == S && in.theta.size() == S;
}

bool complete(const StrandOutput& out) {
  return (out.labelsOnly || (out.positions && out.t && out.width)) && out.flags && out.clump;
}

// n elements of src into dst (memcpy), zero-filling what src lacks; nothing when dst is null.
template <class T>
void copyArray(T* dst, size_t n, const std::vector<T>& src) {
  if (!dst || n == 0) return;
  const size_t k = std::min(n, src.size());
  if (k > 0) std::memcpy(dst, src.data(), k * sizeof(T));
  if (k < n) std::memset(dst + k, 0, (n - k) * sizeof(T));
}

// The positions of the strands mask[s] != 0 only (explicitOnly).
void copyMaskedPositions(const StrandSet& in, const std::vector<char>& mask, float* out) {
  const size_t P = size_t(in.pointsPerStrand);
  for (size_t s = 0; s < mask.size(); ++s)
    if (mask[s]) std::memcpy(out + s * P * 3, &in.positions[s * P * 3], P * 3 * sizeof(float));
}

// t and width of the strands mask[s] != 0 only (explicitOnly).
void copyMaskedTimes(const StrandSet& in, const std::vector<char>& mask, float* t, float* width) {
  const size_t P = size_t(in.pointsPerStrand);
  for (size_t s = 0; s < mask.size(); ++s)
    if (mask[s]) {
      std::memcpy(t + s * P, &in.t[s * P], P * sizeof(float));
      if (!in.width.empty()) std::memcpy(width + s * P, &in.width[s * P], P * sizeof(float));
    }
}

void plainCopy(const StrandSet& in, const StrandOutput& out) {
  const size_t S = in.strands > 0 ? size_t(in.strands) : 0;
  if (out.labelsOnly) {
    copyArray(out.flags, S, in.flags);
    copyArray(out.clump, S, in.clump);
    return;
  }
  const size_t SP = S * size_t(std::max(0, in.pointsPerStrand));
  // Style off: no strays and no groups, so only the set's own rule makes strands explicit.
  const bool masked = out.explicitOnly && consistent(in);
  const std::vector<char> only = masked ? explicitStrandMask(in, {}, nullptr) : std::vector<char>();
  if (masked && out.positions)
    copyMaskedPositions(in, only, out.positions);
  else
    copyArray(out.positions, SP * 3, in.positions);
  if (out.copyTimes && masked && out.t && out.width) {
    copyMaskedTimes(in, only, out.t, out.width);
  } else if (out.copyTimes) {
    copyArray(out.t, SP, in.t);
    if (!in.width.empty()) copyArray(out.width, SP, in.width);  // none: the caller's stand
  }
  copyArray(out.flags, S, in.flags);
  copyArray(out.clump, S, in.clump);
}

// ---------------------------------------------------------------------------------------------------------------
// Ramps over t, tabulated: Ramp::eval per point would cost more than the rest of the stage together.

// The node below x ∈ [0, 2⁵¹) and x's fraction past it, as int(x) and x − int(x) give them. In wasm, int(x) is a
// trapping truncation that V8 guards with a round trip and two branches (a fifth of a frizz restyle's style loop),
// so there the node is floor(x), read as an integer from the low mantissa bits of floor(x) + 2⁵² (exact): the same
// numbers. GCC's inline floor on x86-64 without SSE4.1 is slower than the truncation (frizz natively +20 %).
struct NodeAndFraction {
  size_t node;
  double fraction;
};
inline NodeAndFraction nodeAndFraction(double x) noexcept {
#if defined(__wasm__)
  const double whole = std::floor(x);
  const double shifted = whole + 4503599627370496.0;  // 2⁵²
  uint64_t bits;
  std::memcpy(&bits, &shifted, sizeof bits);
  return {size_t(bits & 0xFFFFFFFFu), x - whole};
#else
  const int whole = int(x);
  return {size_t(whole), x - whole};
#endif
}

// N ramps on one table (node j holds value and step of each), so the profiles a point needs share one index.
template <int N>
class RampTable {
 public:
  void build(const Ramp* const (&ramps)[N]) {
    e_.assign(size_t(kRampSteps + 1) * 2 * N, 0.0);
    for (int r = 0; r < N; ++r) {
      const RampEvaluator ramp(*ramps[r]);  // bit for bit Ramp::eval, its tangents computed once
      for (int j = 0; j <= kRampSteps; ++j) e_[(size_t(j) * N + r) * 2] = ramp.eval(double(j) / kRampSteps);
      for (int j = 0; j < kRampSteps; ++j)
        e_[(size_t(j) * N + r) * 2 + 1] = e_[(size_t(j + 1) * N + r) * 2] - e_[(size_t(j) * N + r) * 2];
    }
  }
  // Linear between nodes; exact at the nodes (t = 0 and 1 included) and on flat stretches. Branch-free.
  void eval(double t, double (&out)[N]) const {
    double x = t * kRampSteps;
    x = x > 0 ? x : 0.0;  // NaN -> 0
    x = x < kRampSteps ? x : double(kRampSteps);
    const auto [j, f] = nodeAndFraction(x);
    const double* e = &e_[j * 2 * N];
    for (int r = 0; r < N; ++r) out[r] = e[2 * r] + f * e[2 * r + 1];
  }
  // Ramp r's value at node j (j ≤ kRampSteps).
  double node(int j, int r) const { return e_.empty() ? 0.0 : e_[(size_t(j) * N + r) * 2]; }

 private:
  std::vector<double> e_;
};

// ---------------------------------------------------------------------------------------------------------------
// The axis and its rotation-minimising frame, per point index

struct AxisFrame {
  std::vector<Vec3> point, T, N, B;
  std::vector<double> radius;
};

// The axis as the strands carry it; without it (a hand-made set), the per-index mean of the strands and their
// mean distance from it.
void loadAxis(const StrandSet& in, AxisFrame& f) {
  const int S = in.strands, P = in.pointsPerStrand;
  f.point.assign(size_t(P), Vec3::Zero());
  f.radius.assign(size_t(P), 0.0);
  if (in.axis.size() == size_t(P) * 3 && in.axisRadius.size() == size_t(P)) {
    for (int i = 0; i < P; ++i) {
      f.point[size_t(i)] = Vec3(in.axis[size_t(i) * 3], in.axis[size_t(i) * 3 + 1], in.axis[size_t(i) * 3 + 2]);
      f.radius[size_t(i)] = in.axisRadius[size_t(i)];
    }
    return;
  }
  if (S == 0) return;
  for (int s = 0; s < S; ++s)
    for (int i = 0; i < P; ++i) {
      const float* p = &in.positions[(size_t(s) * P + i) * 3];
      f.point[size_t(i)] += Vec3(p[0], p[1], p[2]);
    }
  for (Vec3& c : f.point) c /= double(S);
  for (int s = 0; s < S; ++s)
    for (int i = 0; i < P; ++i) {
      const float* p = &in.positions[(size_t(s) * P + i) * 3];
      f.radius[size_t(i)] += (Vec3(p[0], p[1], p[2]) - f.point[size_t(i)]).norm();
    }
  for (double& r : f.radius) r /= double(S);
}

// A unit normal to unit t: the world axis least aligned with it, made orthogonal.
Vec3 someNormal(const Vec3& t) {
  const Vec3 a = t.cwiseAbs();
  const Vec3 e = (a.x() <= a.y() && a.x() <= a.z()) ? Vec3::UnitX() : (a.y() <= a.z() ? Vec3::UnitY() : Vec3::UnitZ());
  return (e - e.dot(t) * t).normalized();
}

// Tangents by differences (central inside, one-sided at the ends); a degenerate one copies its neighbour;
// a degenerate axis (one point, or all coincident) gets the world frame. Normals by the double reflection
// method (Wang et al. 2008), which is rotation-minimising to O(h⁴).
void buildFrames(AxisFrame& f) {
  const int P = int(f.point.size());
  f.T.assign(size_t(P), Vec3::UnitZ());
  f.N.assign(size_t(P), Vec3::UnitX());
  f.B.assign(size_t(P), Vec3::UnitY());
  double extent = 0;
  for (const Vec3& p : f.point) extent = std::max(extent, (p - f.point[0]).norm());
  if (!(extent > 0) || !std::isfinite(extent)) return;
  const double tiny = 1e-9 * extent;
  int firstValid = -1;
  for (int i = 0; i < P; ++i) {
    const Vec3 d = f.point[size_t(std::min(i + 1, P - 1))] - f.point[size_t(std::max(i - 1, 0))];
    const double n = d.norm();
    if (n > tiny) {
      f.T[size_t(i)] = d / n;
      if (firstValid < 0) firstValid = i;
    } else if (firstValid >= 0) {
      f.T[size_t(i)] = f.T[size_t(i) - 1];
    }
  }
  for (int i = 0; i < firstValid; ++i) f.T[size_t(i)] = f.T[size_t(firstValid)];
  f.N[0] = someNormal(f.T[0]);
  for (int i = 0; i + 1 < P; ++i) {
    const Vec3& t1 = f.T[size_t(i) + 1];
    Vec3 n = f.N[size_t(i)];
    const Vec3 v1 = f.point[size_t(i) + 1] - f.point[size_t(i)];
    const double c1 = v1.squaredNorm();
    if (c1 > tiny * tiny) {
      // Reflect frame i across the bisector plane of the chord, then across the one taking its tangent to t1.
      const Vec3 nL = n - (2.0 / c1) * v1.dot(n) * v1;
      const Vec3 tL = f.T[size_t(i)] - (2.0 / c1) * v1.dot(f.T[size_t(i)]) * v1;
      const Vec3 v2 = t1 - tL;
      const double c2 = v2.squaredNorm();
      n = c2 > 0 ? Vec3(nL - (2.0 / c2) * v2.dot(nL) * v2) : nL;
    }
    // Coincident axis points: parallel transport by projection. Either way, re-orthonormalise against t1.
    n -= n.dot(t1) * t1;
    const double len = n.norm();
    f.N[size_t(i) + 1] = len > 1e-12 ? Vec3(n / len) : someNormal(t1);
  }
  for (int i = 0; i < P; ++i) f.B[size_t(i)] = f.T[size_t(i)].cross(f.N[size_t(i)]);
}

// The same per point index as separate arrays (x of every point, then y, …), so the per-strand loops vectorise.
struct Lanes {
  int P = 0;
  std::vector<double> v;
  void resize(int points, int arrays) {
    P = points;
    v.resize(size_t(points) * size_t(arrays));
  }
  double* operator[](int a) { return v.data() + size_t(a) * P; }
  const double* operator[](int a) const { return v.data() + size_t(a) * P; }
};

enum FrameLane { kAx, kAy, kAz, kTx, kTy, kTz, kNx, kNy, kNz, kBx, kBy, kBz, kRadius, kFrameLanes };

// Lanes of arrays kept elsewhere (read only).
struct LaneView {
  const double* v = nullptr;
  int P = 0;
  const double* operator[](int a) const { return v + size_t(a) * P; }
};

void frameLanes(const AxisFrame& f, std::vector<double>& out) {
  const int P = int(f.point.size());
  Lanes l;
  l.P = P;
  l.v.swap(out);
  l.v.resize(size_t(P) * kFrameLanes);
  const std::vector<Vec3>* src[4] = {&f.point, &f.T, &f.N, &f.B};
  for (int v = 0; v < 4; ++v)
    for (int c = 0; c < 3; ++c)
      for (int i = 0; i < P; ++i) l[3 * v + c][i] = (*src[v])[size_t(i)][c];
  for (int i = 0; i < P; ++i) l[kRadius][i] = f.radius[size_t(i)];
  out.swap(l.v);
}

// ---------------------------------------------------------------------------------------------------------------
// Periodic noise: n(x) = Σ_k w_k sin(2πk·x + φ_k) / Σ_k w_k with x = periods·i/(P−1), period 1 in x. The tube's
// table holds sin and cos of 2πk·x_i; a strand only holds w_k cos φ_k and w_k sin φ_k (sin(a + φ) =
// sin a cos φ + cos a sin φ), so a point costs two multiply-adds per harmonic and no trig. (The per-strand phase
// of x is folded into the per-harmonic phases.)

struct Harmonics {
  std::vector<double> sc;   // per point i: sin, cos of 2π(k+1)x_i for k = 0, 1, 2
  double fade[kHarmonics];  // weight multipliers: harmonics near the point order's Nyquist limit fade out
  int active = 1;           // harmonics with weight (fade only falls with k)
};

void buildHarmonics(int P, double periods, Harmonics& h) {
  h.sc.resize(size_t(P) * 2 * kHarmonics);
  for (int i = 0; i < P; ++i) {
    double x = P > 1 ? periods * i / (P - 1) : 0.0;
    x -= std::floor(x);  // the noise has period 1 in x: keep det::sincos in its accurate range
    double* row = &h.sc[size_t(i) * 2 * kHarmonics];
    for (int k = 0; k < kHarmonics; ++k) det::sincos(det::kTwoPi * (k + 1) * x, row[2 * k], row[2 * k + 1]);
  }
  // Harmonic k makes k·periods cycles over P−1 intervals; above half the Nyquist rate it fades linearly to 0
  // at Nyquist (it would alias into jagged noise). The fundamental always stays.
  const double nyquist = P > 1 ? 0.5 * (P - 1) : 0.0;
  for (int k = 0; k < kHarmonics; ++k) {
    const double nu = nyquist > 0 ? (k + 1) * std::fabs(periods) / nyquist : 0.0;
    h.fade[k] = k == 0 ? 1.0 : std::min(1.0, std::max(0.0, 2.0 * (1.0 - nu)));
  }
  h.active = 1;
  while (h.active < kHarmonics && h.fade[h.active] > 0) ++h.active;
}

}  // namespace

// (cos, sin) of 2π·j/2^kPhaseBits: built once, by det::sincos, so both builds share it. In place (no allocation),
// so nothing here throws: the per-strand style functions that draw noise are noexcept (see DirectFn).
const double* frizzPhaseTable() noexcept {
  static const std::array<double, (size_t(2) << kPhaseBits)> table = [] {
    std::array<double, (size_t(2) << kPhaseBits)> t{};
    for (int j = 0; j < (1 << kPhaseBits); ++j)
      det::sincos(det::kTwoPi * j / double(1 << kPhaseBits), t[size_t(j) * 2 + 1], t[size_t(j) * 2]);
    return t;
  }();
  return table.data();
}

namespace {

struct Noise {
  double a[kHarmonics] = {0, 0, 0}, b[kHarmonics] = {0, 0, 0};
  // n at a point, from its row of the harmonics table, with H harmonics (the others have weight 0).
  template <int H>
  double at(const double* row) const {
    double v = a[0] * row[0] + b[0] * row[1];
    if (H > 1) v += a[1] * row[2] + b[1] * row[3];
    if (H > 2) v += a[2] * row[4] + b[2] * row[5];
    return v;
  }
  double at(const Harmonics& h, int i) const {
    const double* row = &h.sc[size_t(i) * 2 * kHarmonics];
    return h.active == 1 ? at<1>(row) : (h.active == 2 ? at<2>(row) : at<3>(row));
  }
};

// One draw: per harmonic a phase (10 bits) and a weight (0.5 + u)/k (u on 8 bits), normalised so |n| ≤ scale.
Noise drawNoise(Rng& rng, const Harmonics& h, double scale) noexcept {
  const double* phases = frizzPhaseTable();
  const uint64_t bits = rng.next();
  double w[kHarmonics], sum = 0;
  for (int k = 0; k < kHarmonics; ++k) {
    constexpr double kInvK[kHarmonics] = {1.0, 1.0 / 2, 1.0 / 3};
    w[k] = h.fade[k] * (0.5 + double((bits >> (8 * k)) & 255) * (1.0 / 256)) * kInvK[k];
    sum += w[k];
  }
  const double norm = scale / sum;
  Noise n;
  for (int k = 0; k < kHarmonics; ++k) {
    const size_t ph = size_t((bits >> (64 - kPhaseBits * (k + 1))) & ((1u << kPhaseBits) - 1));
    n.a[k] = norm * w[k] * phases[ph * 2];      // × sin(2πk·x): cos φ
    n.b[k] = norm * w[k] * phases[ph * 2 + 1];  // × cos(2πk·x): sin φ
  }
  return n;
}

// ---------------------------------------------------------------------------------------------------------------
// Clumping

// Nearest clump centre, exact, ties to the lower index (as a scan would). Few centres: G×G boxes over
// [−1, 1]², each listing every centre that can be nearest somewhere in it (usually one or two), so a query reads
// a short list. Many centres (building the lists would cost C²): a grid of about one centre per cell, searched
// in growing rings.
class CentreFinder {
 public:
  explicit CentreFinder(const std::vector<std::pair<double, double>>& c) {
    const size_t C = c.size();
    cx_.resize(C);
    cy_.resize(C);
    for (size_t j = 0; j < C; ++j) {
      cx_[j] = c[j].first;
      cy_[j] = c[j].second;
    }
    if (C == 0) return;
    lists_ = C <= kListLimit;
    const double cells = std::ceil(std::sqrt((lists_ ? 9.0 : 1.28) * double(C)));
    g_ = int(std::min(1024.0, std::max(1.0, cells)));
    h_ = 2.0 / g_;
    start_.assign(size_t(g_) * g_ + 1, 0);
    if (lists_) {
      buildLists();
      return;
    }
    for (size_t j = 0; j < C; ++j) ++start_[cellIndex(cx_[j], cy_[j]) + 1];
    for (size_t k = 1; k < start_.size(); ++k) start_[k] += start_[k - 1];
    items_.resize(C);
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (size_t j = 0; j < C; ++j) items_[size_t(fill[cellIndex(cx_[j], cy_[j])]++)] = int(j);
  }

  int nearest(double x, double y) const {
    int best = -1;
    double bestD = std::numeric_limits<double>::infinity();
    if (!(std::fabs(x) <= 1 && std::fabs(y) <= 1)) {  // off the grid (or NaN): a plain scan
      for (int j = 0; j < int(cx_.size()); ++j) consider(j, x, y, best, bestD);
      return best < 0 ? 0 : best;
    }
    const size_t b = cellIndex(x, y);
    if (lists_) {
      for (int q = start_[b]; q < start_[b + 1]; ++q) consider(items_[size_t(q)], x, y, best, bestD);
      return best < 0 ? 0 : best;
    }
    const int cx = cell(x), cy = cell(y);
    for (int k = 0;; ++k) {
      for (int j = cy - k; j <= cy + k; ++j) {
        if (j < 0 || j >= g_) continue;
        const bool edgeRow = j == cy - k || j == cy + k;
        for (int i = cx - k; i <= cx + k; i += (edgeRow || k == 0) ? 1 : 2 * k)
          if (i >= 0 && i < g_) {
            const size_t c = size_t(j) * g_ + size_t(i);
            for (int q = start_[c]; q < start_[c + 1]; ++q) consider(items_[size_t(q)], x, y, best, bestD);
          }
      }
      if (cx - k <= 0 && cy - k <= 0 && cx + k >= g_ - 1 && cy + k >= g_ - 1) break;  // the whole grid seen
      // Every unseen centre lies beyond the block's inner sides (sides on the grid's edge hide nothing).
      double bound = std::numeric_limits<double>::infinity();
      if (cx - k > 0) bound = std::min(bound, x - (-1.0 + (cx - k) * h_));
      if (cx + k < g_ - 1) bound = std::min(bound, (-1.0 + (cx + k + 1) * h_) - x);
      if (cy - k > 0) bound = std::min(bound, y - (-1.0 + (cy - k) * h_));
      if (cy + k < g_ - 1) bound = std::min(bound, (-1.0 + (cy + k + 1) * h_) - y);
      if (best >= 0 && bound > 0 && bestD < bound * bound * (1.0 - 1e-9)) break;
    }
    return best < 0 ? 0 : best;
  }

 private:
  static constexpr size_t kListLimit = 64;

  // Box b's list: the centres whose nearest distance to the box is within the smallest farthest distance of
  // any centre (with a relative margin far above rounding), in index order.
  void buildLists() {
    const size_t C = cx_.size();
    std::vector<double> dmin(C);
    for (int by = 0; by < g_; ++by)
      for (int bx = 0; bx < g_; ++bx) {
        const double x0 = -1.0 + bx * h_, x1 = x0 + h_, y0 = -1.0 + by * h_, y1 = y0 + h_;
        double threshold = std::numeric_limits<double>::infinity();
        for (size_t j = 0; j < C; ++j) {
          const double ox = std::max({0.0, x0 - cx_[j], cx_[j] - x1}), oy = std::max({0.0, y0 - cy_[j], cy_[j] - y1});
          const double fx = std::max(std::fabs(cx_[j] - x0), std::fabs(cx_[j] - x1));
          const double fy = std::max(std::fabs(cy_[j] - y0), std::fabs(cy_[j] - y1));
          dmin[j] = ox * ox + oy * oy;
          threshold = std::min(threshold, fx * fx + fy * fy);
        }
        threshold = threshold * (1.0 + 1e-9) + 1e-300;
        for (size_t j = 0; j < C; ++j)
          if (dmin[j] <= threshold) items_.push_back(int(j));
        start_[size_t(by) * g_ + size_t(bx) + 1] = int(items_.size());
      }
  }
  int cell(double v) const {
    const double c = (v + 1.0) / h_;  // ≥ 0 on the grid, where truncation is floor (and cheaper)
    return c > 0 ? (c < g_ - 1 ? int(c) : g_ - 1) : 0;  // NaN -> 0
  }
  size_t cellIndex(double x, double y) const { return size_t(cell(y)) * g_ + size_t(cell(x)); }
  void consider(int j, double x, double y, int& best, double& bestD) const {
    const double dx = cx_[size_t(j)] - x, dy = cy_[size_t(j)] - y;
    const double d = dx * dx + dy * dy;
    if (d < bestD || (d == bestD && j < best)) {
      bestD = d;
      best = j;
    }
  }

  std::vector<double> cx_, cy_;
  bool lists_ = true;
  int g_ = 1;
  double h_ = 2.0;
  std::vector<int> start_, items_;  // per box (CSR): its candidate list, or the centres inside it
};

// C centres in the unit disc: a sunflower (golden-angle spiral, equal areas) turned by a seeded rotation.
std::vector<std::pair<double, double>> sunflowerCentres(int count, uint64_t seed, int tubeId) {
  std::vector<std::pair<double, double>> c;
  if (count <= 0) return c;
  c.resize(size_t(count));
  Rng rng(tubeStream(seed, kClumpPurpose, tubeId));
  const double rotation = rng.uniform();
  for (int j = 0; j < count; ++j) {
    const double rho = std::sqrt((j + 0.5) / count);
    double f = j * kInvPhi + rotation;
    f -= std::floor(f);
    double s, co;
    det::sincos(det::kTwoPi * f, s, co);
    c[size_t(j)] = {rho * co, rho * s};
  }
  return c;
}

// index: per strand its clump within its cell (0..C−1); group: per strand the compact id of (cell, clump);
// centre: per group the x lane, y lane, z lane (P each), the mean of its members' inputs. The memo's keys are
// set by the caller.
using Clumps = StyleMemo::Clumps;

// Compact ids for the keys cell·C + clump, in order of first appearance.
void groupKeys(const std::vector<uint64_t>& key, uint64_t keyRange, std::vector<int>& group, int& groups) {
  const size_t S = key.size();
  group.resize(S);
  groups = 0;
  if (keyRange <= std::max<uint64_t>(4096, 4 * uint64_t(S))) {
    std::vector<int> table(size_t(keyRange), -1);
    for (size_t s = 0; s < S; ++s) {
      int& g = table[size_t(key[s])];
      if (g < 0) g = groups++;
      group[s] = g;
    }
    return;
  }
  std::vector<uint64_t> sorted = key;  // many cells: a sort instead of a sparse table
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  for (size_t s = 0; s < S; ++s)
    group[s] = int(std::lower_bound(sorted.begin(), sorted.end(), key[s]) - sorted.begin());
  groups = int(sorted.size());
}

// Centre curves: the mean of each group's input points, per point index (summed in strand order).
void sumClumpCentres(const StrandSet& in, Clumps& out) {
  const int S = in.strands, P = in.pointsPerStrand;
  const int groups = out.groups;
  std::vector<double> sum(size_t(groups) * P * 3, 0.0);
  std::vector<int> members(size_t(groups), 0);
  for (int s = 0; s < S; ++s) {
    double* c = &sum[size_t(out.group[size_t(s)]) * P * 3];
    const float* p = &in.positions[size_t(s) * P * 3];
    for (int k = 0; k < 3 * P; ++k) c[k] += p[k];
    ++members[size_t(out.group[size_t(s)])];
  }
  out.centre.resize(sum.size());
  for (int g = 0; g < groups; ++g) {
    const double inv = 1.0 / members[size_t(g)];
    const double* c = &sum[size_t(g) * P * 3];
    double* lanes = &out.centre[size_t(g) * P * 3];
    for (int i = 0; i < P; ++i)
      for (int d = 0; d < 3; ++d) lanes[size_t(d) * P + i] = c[3 * i + d] * inv;
  }
  out.centred = true;
}

// Each strand's clump and group; their centre curves too when `centres`.
void assignClumps(const StrandSet& in, int C, uint64_t seed, int tubeId, Clumps& out, bool centres = true) {
  const int S = in.strands;
  const CentreFinder finder(sunflowerCentres(C, seed, tubeId));
  out.index.resize(size_t(S));
  std::vector<uint64_t> key(static_cast<size_t>(S));
  uint64_t maxCell = 0;
  for (int s = 0; s < S; ++s) {
    double sn, cs;
    det::sincos(in.theta[size_t(s)], sn, cs);
    const double r = in.r[size_t(s)];
    out.index[size_t(s)] = uint32_t(finder.nearest(r * cs, r * sn));
    key[size_t(s)] = uint64_t(in.clump[size_t(s)]) * uint64_t(C) + out.index[size_t(s)];
    maxCell = std::max<uint64_t>(maxCell, in.clump[size_t(s)]);
  }
  groupKeys(key, (maxCell + 1) * uint64_t(C), out.group, out.groups);
  out.centred = false;
  out.centre.clear();
  if (centres) sumClumpCentres(in, out);
}

// ---------------------------------------------------------------------------------------------------------------
// Strays

// The number of strays chooseStrays picks: round(percent/100 · S), 0 when off or the set has no radii.
long long strayCount(const StrandSet& in, const StrayParams& strays) {
  const int S = in.strands;
  if (S <= 0 || in.r.size() != size_t(S) || !(strays.percent > 0)) return 0;
  const double pct = std::min(100.0, strays.percent);
  return std::min<long long>(S, std::max(0LL, std::llround(pct / 100.0 * S)));
}

// Efraimidis–Spirakis: key = log(u)/w, the m largest win. Zero weights rank after every weighted strand, by u.
void strayCandidates(const StrandSet& in, const StrayParams& strays, uint64_t seed, int tubeId,
                     std::vector<StrayCandidate>& c) {
  const int S = in.strands;
  c.resize(static_cast<size_t>(S));
  const RampEvaluator distribution(strays.distribution);  // bit for bit Ramp::eval, without its per-call work
  Rng rng(tubeStream(seed, kStrayPickPurpose, tubeId));
  for (int s = 0; s < S; ++s) {
    const double u = rng.uniform();  // always drawn: the stream does not depend on the weights
    const double w = distribution.eval(in.r[size_t(s)]);
    const bool weighted = w > 0 && std::isfinite(w);
    c[size_t(s)] = StrayCandidate{weighted ? det::log(u) / w : u, s, weighted};
  }
}

// The m best candidates' strands, ascending. A strict total order (ties by index), so the chosen set is unique
// whatever the order the candidates are in and whatever the selection's algorithm (c is reordered, so that its
// first m are the best m). `first` > 0: the first `first` of c are the best `first` already (an earlier pick), so
// only the prefix (m ≤ first) or the rest (m > first) is searched.
std::vector<int> pickStrays(std::vector<StrayCandidate>& c, long long m, long long first = 0) {
  auto better = [](const StrayCandidate& a, const StrayCandidate& b) {
    if (a.weighted != b.weighted) return a.weighted;
    if (a.key != b.key) return a.key > b.key;
    return a.index < b.index;
  };
  const long long S = (long long)c.size();
  m = std::min(m, S);
  std::vector<int> chosen;
  if (m <= 0) return chosen;
  first = std::min(first, S);
  if (first > 0 && m < first)
    std::nth_element(c.begin(), c.begin() + (m - 1), c.begin() + first, better);
  else if (first > 0 && m > first && m < S)
    std::nth_element(c.begin() + first, c.begin() + (m - 1), c.end(), better);
  else if (first <= 0 && m < S)
    std::nth_element(c.begin(), c.begin() + (m - 1), c.end(), better);
  chosen.resize(size_t(m));
  for (long long k = 0; k < m; ++k) chosen[size_t(k)] = c[size_t(k)].index;
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

std::vector<int> chooseStraysImpl(const StrandSet& in, const StrayParams& strays, uint64_t seed, int tubeId) {
  const long long m = strayCount(in, strays);
  if (m == 0) return {};
  std::vector<StrayCandidate> c;
  strayCandidates(in, strays, seed, tubeId, c);
  return pickStrays(c, m);
}

// The memo's strays for these inputs when it holds them (or only its candidates: then picked again), else
// computed and kept there.
const std::vector<int>& memoStrays(const StrandSet& in, const StrayParams& strays, uint64_t seed, int tubeId,
                                   StyleMemo::Strays& memo) {
  const long long m = strayCount(in, strays);
  const bool candidates = memo.candidatesValid && memo.seed == seed && memo.stream == tubeId &&
                          sameRamp(memo.distribution, strays.distribution) &&
                          memo.candidates.size() == size_t(std::max(0, in.strands));
  if (candidates && memo.chosenValid && memo.count == m) return memo.chosen;
  memo.chosenValid = false;
  memo.chosen.clear();
  if (m > 0 && !candidates) {
    memo.candidatesValid = false;
    strayCandidates(in, strays, seed, tubeId, memo.candidates);
    memo.seed = seed;
    memo.stream = tubeId;
    memo.distribution = strays.distribution;
    memo.partitioned = 0;
    memo.candidatesValid = true;
  }
  if (m > 0) {
    memo.chosen = pickStrays(memo.candidates, m, memo.partitioned);
    memo.partitioned = m;
  }
  memo.count = m;
  memo.chosenValid = true;
  return memo.chosen;
}

// The memo's clump groups for these inputs when it holds them, else assigned and kept there.
const Clumps& memoClumps(const StrandSet& in, int C, uint64_t seed, int tubeId, Clumps& memo, bool centres) {
  const size_t S = size_t(std::max(0, in.strands));
  if (memo.valid && memo.seed == seed && memo.stream == tubeId && memo.count == C && memo.index.size() == S &&
      memo.group.size() == S) {
    if (centres && !memo.centred) sumClumpCentres(in, memo);
    return memo;
  }
  memo.valid = false;
  assignClumps(in, C, seed, tubeId, memo, centres);
  memo.seed = seed;
  memo.stream = tubeId;
  memo.count = C;
  memo.valid = true;
  return memo;
}

// Cumulative arc length of the polyline (x, y, z lanes of P points) into cum.
void cumulativeLength(const double* x, const double* y, const double* z, int P, double* cum) {
  cum[0] = 0;
  for (int i = 1; i < P; ++i) {
    const double dx = x[i] - x[i - 1], dy = y[i] - y[i - 1], dz = z[i] - z[i - 1];
    cum[i] = cum[i - 1] + std::sqrt(dx * dx + dy * dy + dz * dz);
  }
}

// Point i moves to arc length λ·cum_i of the polyline (x, y, z lanes), extrapolated along the last segment with
// length beyond the tip; the result goes to the out lanes (not aliasing the input).
void resampleByLength(const double* const in[3], int P, double lambda, const double* cum, double* const out[3]) {
  const double total = cum[P - 1];
  int last = P - 1;
  while (last > 0 && !(cum[last] > cum[last - 1])) --last;
  double dir[3] = {0, 0, 0};
  if (last > 0) {
    const double len = cum[last] - cum[last - 1];
    for (int c = 0; c < 3; ++c) dir[c] = (in[c][last] - in[c][last - 1]) / len;
  }
  int seg = 0;  // targets grow with i, so the segment only moves forward
  for (int i = 0; i < P; ++i) {
    const double target = lambda * cum[i];
    if (!(target < total)) {
      const double beyond = target - total;
      for (int c = 0; c < 3; ++c) out[c][i] = in[c][P - 1] + beyond * dir[c];
      continue;
    }
    while (seg + 1 < P - 1 && !(target < cum[seg + 1])) ++seg;
    const double len = cum[seg + 1] - cum[seg];
    const double f = len > 0 ? (target - cum[seg]) / len : 0.0;
    for (int c = 0; c < 3; ++c) out[c][i] = in[c][seg] + f * (in[c][seg + 1] - in[c][seg]);
  }
}

// t by arc length (last = 1, as buildStrands) and width = rootWidth·taper(t).
void arcLengthT(const double* cum, int P, double rootWidth, const RampTable<1>& taper, float* t, float* width) {
  const double total = cum[P - 1];
  for (int i = 0; i < P; ++i) {
    double ti = P == 1 ? 0.0 : (total > 0 ? std::min(1.0, cum[i] / total) : double(i) / (P - 1));
    if (i == P - 1 && P > 1) ti = 1.0;
    t[i] = float(ti);
    double v[1];
    taper.eval(double(t[i]), v);
    width[i] = float(rootWidth * v[0]);
  }
}

// ---------------------------------------------------------------------------------------------------------------
// The stage

// Tables that depend on a few style numbers only, not on a set: the profiles over t, the taper and the noise
// harmonics of a point count. A restyle would tabulate them again for every set (twice with its description:
// ~10 % of a deferred frizz restyle of the sample); each is kept, per thread, for the last inputs it was built
// for, and shared (a set holds its own reference, so a newer one never pulls it away). The same values either way.
template <class T>
std::shared_ptr<const T> emptyTable() {
  thread_local const std::shared_ptr<const T> empty = std::make_shared<T>();
  return empty;
}

std::shared_ptr<const RampTable<2>> profileTable(const Ramp& clump, const Ramp& frizz) {
  thread_local struct {
    Ramp clump, frizz;
    std::shared_ptr<const RampTable<2>> table;
  } last;
  if (!last.table || !sameRamp(last.clump, clump) || !sameRamp(last.frizz, frizz)) {
    auto table = std::make_shared<RampTable<2>>();
    const Ramp* ramps[2] = {&clump, &frizz};
    table->build(ramps);
    last.table.reset();
    last.clump = clump;
    last.frizz = frizz;
    last.table = std::move(table);
  }
  return last.table;
}

std::shared_ptr<const RampTable<1>> taperTable(const Ramp& taper) {
  thread_local struct {
    Ramp taper;
    std::shared_ptr<const RampTable<1>> table;
  } last;
  if (!last.table || !sameRamp(last.taper, taper)) {
    auto table = std::make_shared<RampTable<1>>();
    const Ramp* ramps[1] = {&taper};
    table->build(ramps);
    last.table.reset();
    last.taper = taper;
    last.table = std::move(table);
  }
  return last.table;
}

// Two kept: a restyle asks for the frizz frequency's and the strays' wobble (kStrayNoisePeriods).
std::shared_ptr<const Harmonics> harmonicsTable(int P, double periods) {
  struct Kept {
    int P = -1;
    double periods = 0;
    std::shared_ptr<const Harmonics> table;
  };
  thread_local Kept kept[2];
  thread_local int next = 0;
  for (const Kept& k : kept)
    if (k.table && k.P == P && k.periods == periods) return k.table;
  auto table = std::make_shared<Harmonics>();
  buildHarmonics(P, periods, *table);
  Kept& k = kept[next];
  next = 1 - next;
  k.table = std::move(table);
  k.P = P;
  k.periods = periods;
  return k.table;
}

struct Settings {
  int clumps = 0;       // C (ids), 0 = off
  double strength = 0;  // clump pull; 0 = ids only
  double frizz = 0;     // amplitude; 0 = off
  double frequency = 0;
  double strayAmount = 0, strayNoise = 0, strayLength = 0;
};

Settings sanitize(const StyleParams& style) {
  Settings s;
  s.clumps = style.clump.count > 0 ? style.clump.count : 0;
  s.strength = std::max(0.0, finiteOr0(style.clump.strength));
  s.frizz = std::max(0.0, finiteOr0(style.frizz.amplitude));
  s.frequency = finiteOr0(style.frizz.frequency);
  s.strayAmount = finiteOr0(style.strays.amount);
  s.strayNoise = finiteOr0(style.strays.noise);
  s.strayLength = finiteOr0(style.strays.length);
  return s;
}

// What one tube's styling shares across its strands.
struct TubeWork {
  Settings set;
  bool pull = false, frizz = false, lengthChange = false;
  LaneView frame;  // the set's axis frame (kFrameLanes): the memo's (StyleMemo::frame) or ownFrame
  std::vector<double> ownFrame;
  // Tables of a few style numbers only (sharedTable): the same objects for every set styled with them.
  std::shared_ptr<const RampTable<2>> profiles = emptyTable<RampTable<2>>();  // clump pull, frizz amplitude over t
  std::shared_ptr<const RampTable<1>> taper = emptyTable<RampTable<1>>();
  std::shared_ptr<const Harmonics> frizzWaves = emptyTable<Harmonics>(), strayWaves = emptyTable<Harmonics>();
  std::vector<double> frizzScale;  // amplitude × local radius
  const Clumps* clumps = nullptr;  // when count > 0
  uint64_t frizzStream = 0, shapeStream = 0;
  double rootWidth = 0;
};

// The pull toward the clump centre at profile value v: min(1, strength·v), so strands never overshoot it.
inline double pullWeight(const TubeWork& tw, double v) { return std::min(1.0, tw.set.strength * v); }

// The strand's two frizz noises, n1 and n2, scaled so |(n1, n2)| ≤ 1: the amplitude bounds the offset.
void frizzNoise(const TubeWork& tw, int s, Noise& n1, Noise& n2) noexcept {
  constexpr double kInvSqrt2 = 0.70710678118654752440;
  Rng rng(mixSeed(tw.frizzStream, uint64_t(s)));  // two draws, always
  n1 = drawNoise(rng, *tw.frizzWaves, kInvSqrt2);
  n2 = drawNoise(rng, *tw.frizzWaves, kInvSqrt2);
}

// A strand that is not a stray, in one pass from input to output: p += w·(centre − p), then
// p += g·(n1·N + n2·B) with g = amplitude·R·frizzProfile(t). kFrizz = the active harmonics, 0 = no frizz.
// styleStray does the same arithmetic in the same order.
template <bool kPull, int kFrizz>
void styleDirect(const TubeWork& tw, int s, int P, const float* __restrict p, const float* __restrict t,
                 const double* __restrict centre, float* __restrict o) noexcept {
  Noise n1, n2;
  if (kFrizz > 0) frizzNoise(tw, s, n1, n2);
  const LaneView f = tw.frame;
  const double *__restrict nx = f[kNx], *__restrict ny = f[kNy], *__restrict nz = f[kNz];
  const double *__restrict bx = f[kBx], *__restrict by = f[kBy], *__restrict bz = f[kBz];
  const double *__restrict scale = tw.frizzScale.data(), *__restrict waves = tw.frizzWaves->sc.data();
  for (int i = 0; i < P; ++i) {
    double v[2];
    tw.profiles->eval(t[i], v);
    double x = p[3 * i], y = p[3 * i + 1], z = p[3 * i + 2];
    if (kPull) {
      const double w = pullWeight(tw, v[0]);
      x += w * (centre[i] - x);
      y += w * (centre[P + i] - y);
      z += w * (centre[2 * P + i] - z);
    }
    if (kFrizz > 0) {
      const double g = scale[i] * v[1];
      const double* row = waves + size_t(i) * 2 * kHarmonics;
      const double a = g * n1.at<kFrizz>(row), b = g * n2.at<kFrizz>(row);
      x += a * nx[i] + b * bx[i];
      y += a * ny[i] + b * by[i];
      z += a * nz[i] + b * bz[i];
    }
    o[3 * i] = float(x);
    o[3 * i + 1] = float(y);
    o[3 * i + 2] = float(z);
  }
}
// noexcept, here and in PairFn, and so is everything they call: in wasm (Emscripten's exceptions) a call that may
// throw while the caller holds vectors, or from a noexcept function, goes through a JavaScript trampoline (4–8 %
// of a frizz restyle).
using DirectFn = void (*)(const TubeWork&, int, int, const float*, const float*, const double*, float*) noexcept;

// Two doubles, one per strand of a pair, and the IEEE operations of styleDirect lane by lane (no FMA, the same
// order), so a pair's floats are bit for bit those of its strands styled one at a time. Plain scalars: the
// compilers pair them well enough (wasm: frizz restyle of the sample at 4000 hairs 213–247 → 173–179 ms), and
// hand-written f64x2 intrinsics gave other floats than the scalar code in wasm with two or three frizz harmonics:
// not rounding, lane 0 is wrong (every first strand of a pair, up to 10³ apart; the same arithmetic alone in a test
// program is exact, so clang 14's wasm SIMD lowering in this function), and it was slower anyway (the opening
// style's frizz restyle of the benchmark groom 221 → 240 ms, 2026-12-18). GCC/Clang vector types
// (vector_size(16)) did the same: natively the same floats and up to 19 % faster (the app's opening style), in wasm
// other floats for frizz frequencies 2 and 5 and no faster (2026-12-18). Four strands at once (two pairs in one
// point loop) gave the same floats and was slower natively, 144–170 → 194 ms a frizz restyle of the benchmark
// groom (x86-64 has 16 vector registers; the pair's loop already fills them). One strand effect by effect over its
// lanes (profiles, pull, noise, frame: short loops the compilers vectorise across points; the same floats on 60
// styled grooms): natively 39 % fewer cycles with the opening style, in wasm 5–20 % slower (2026-12-18).
struct D2 {
  double a, b;
};
inline D2 d2(double a, double b) { return {a, b}; }
inline D2 d2(double a) { return {a, a}; }
inline D2 operator+(D2 x, D2 y) { return {x.a + y.a, x.b + y.b}; }
inline D2 operator-(D2 x, D2 y) { return {x.a - y.a, x.b - y.b}; }
inline D2 operator*(D2 x, D2 y) { return {x.a * y.a, x.b * y.b}; }
inline D2 minOf(D2 x, D2 y) { return {std::min(x.a, y.a), std::min(x.b, y.b)}; }
inline double lane0(D2 x) { return x.a; }
inline double lane1(D2 x) { return x.b; }

// A noise of a pair: harmonic k's weights of both strands.
template <int H>
inline D2 pairNoise(const D2 (&a)[kHarmonics], const D2 (&b)[kHarmonics], const double* row) {
  D2 v = a[0] * d2(row[0]) + b[0] * d2(row[1]);
  if (H > 1) v = v + (a[1] * d2(row[2]) + b[1] * d2(row[3]));
  if (H > 2) v = v + (a[2] * d2(row[4]) + b[2] * d2(row[5]));
  return v;
}

// styleDirect for strands s and s + 1 at once (neither a stray): the same arithmetic in the same order per lane.
template <bool kPull, int kFrizz>
void styleDirectPair(const TubeWork& tw, int s, int P, const float* __restrict pa, const float* __restrict pb,
                     const float* __restrict ta, const float* __restrict tb, const double* __restrict ca,
                     const double* __restrict cb, float* __restrict oa, float* __restrict ob) noexcept {
  D2 a1[kHarmonics], b1[kHarmonics], a2[kHarmonics], b2[kHarmonics];
  if (kFrizz > 0) {
    Noise n1a, n2a, n1b, n2b;
    frizzNoise(tw, s, n1a, n2a);
    frizzNoise(tw, s + 1, n1b, n2b);
    for (int k = 0; k < kHarmonics; ++k) {
      a1[k] = d2(n1a.a[k], n1b.a[k]);
      b1[k] = d2(n1a.b[k], n1b.b[k]);
      a2[k] = d2(n2a.a[k], n2b.a[k]);
      b2[k] = d2(n2a.b[k], n2b.b[k]);
    }
  }
  const LaneView f = tw.frame;
  const double *__restrict nx = f[kNx], *__restrict ny = f[kNy], *__restrict nz = f[kNz];
  const double *__restrict bx = f[kBx], *__restrict by = f[kBy], *__restrict bz = f[kBz];
  const double *__restrict scale = tw.frizzScale.data(), *__restrict waves = tw.frizzWaves->sc.data();
  const D2 one = d2(1.0), strength = d2(tw.set.strength);
  for (int i = 0; i < P; ++i) {
    double va[2], vb[2];
    tw.profiles->eval(ta[i], va);
    tw.profiles->eval(tb[i], vb);
    D2 x = d2(pa[3 * i], pb[3 * i]), y = d2(pa[3 * i + 1], pb[3 * i + 1]), z = d2(pa[3 * i + 2], pb[3 * i + 2]);
    if (kPull) {
      const D2 w = minOf(one, strength * d2(va[0], vb[0]));  // pullWeight
      x = x + w * (d2(ca[i], cb[i]) - x);
      y = y + w * (d2(ca[P + i], cb[P + i]) - y);
      z = z + w * (d2(ca[2 * P + i], cb[2 * P + i]) - z);
    }
    if (kFrizz > 0) {
      const D2 g = d2(scale[i]) * d2(va[1], vb[1]);
      const double* row = waves + size_t(i) * 2 * kHarmonics;
      const D2 a = g * pairNoise<kFrizz>(a1, b1, row), b = g * pairNoise<kFrizz>(a2, b2, row);
      x = x + (a * d2(nx[i]) + b * d2(bx[i]));
      y = y + (a * d2(ny[i]) + b * d2(by[i]));
      z = z + (a * d2(nz[i]) + b * d2(bz[i]));
    }
    oa[3 * i] = float(lane0(x));
    oa[3 * i + 1] = float(lane0(y));
    oa[3 * i + 2] = float(lane0(z));
    ob[3 * i] = float(lane1(x));
    ob[3 * i + 1] = float(lane1(y));
    ob[3 * i + 2] = float(lane1(z));
  }
}
using PairFn = void (*)(const TubeWork&, int, int, const float*, const float*, const float*, const float*,
                        const double*, const double*, float*, float*) noexcept;

template <bool kPull>
PairFn pairFor(int frizzHarmonics) {
  switch (frizzHarmonics) {
    case 0: return styleDirectPair<kPull, 0>;
    case 1: return styleDirectPair<kPull, 1>;
    case 2: return styleDirectPair<kPull, 2>;
    default: return styleDirectPair<kPull, 3>;
  }
}

template <bool kPull>
DirectFn directFor(int frizzHarmonics) {
  switch (frizzHarmonics) {
    case 0: return styleDirect<kPull, 0>;
    case 1: return styleDirect<kPull, 1>;
    case 2: return styleDirect<kPull, 2>;
    default: return styleDirect<kPull, 3>;
  }
}

// Per-stray scratch lanes, reused: points, frizz scale, the direction away from the axis, resampled points,
// arc length.
enum StrayLane { kX, kY, kZ, kG, kRx, kRy, kRz, kMx, kMy, kMz, kCum, kStrayLanes };

// The unit direction away from the axis (in the normal plane) of the current points; on the axis, the frame
// normal rotated by the strand's θ.
void awayFromAxis(const TubeWork& tw, double theta, Lanes& l) {
  const LaneView f = tw.frame;
  bool ready = false;
  double sn = 0, cs = 1;
  for (int i = 0; i < l.P; ++i) {
    const Vec3 tan(f[kTx][i], f[kTy][i], f[kTz][i]);
    Vec3 d(l[kX][i] - f[kAx][i], l[kY][i] - f[kAy][i], l[kZ][i] - f[kAz][i]);
    d -= d.dot(tan) * tan;
    const double len = d.norm();
    if (len > 1e-3 * f[kRadius][i] && len > 0) {
      d /= len;
    } else {
      if (!ready) det::sincos(theta, sn, cs);
      ready = true;
      d = cs * Vec3(f[kNx][i], f[kNy][i], f[kNz][i]) + sn * Vec3(f[kBx][i], f[kBy][i], f[kBz][i]);
    }
    l[kRx][i] = d.x();
    l[kRy][i] = d.y();
    l[kRz][i] = d.z();
  }
}

// --- The strays' push kept across restyles (StyleMemo::StrayPush) ---------------------------------------------

// One stray's kept push: its x, y and z lanes, and whether it pushes at all (amount·factor ≠ 0: else nothing is
// added, not even a zero, which would turn a −0 into +0).
struct StrayPushLanes {
  double *x = nullptr, *y = nullptr, *z = nullptr;
  bool pushed = false;
};

StrayPushLanes pushLanes(StyleMemo::StrayPush& push, size_t k, int P) {
  double* at = push.push.data() + k * size_t(P) * 3;
  return StrayPushLanes{at, at + P, at + 2 * P, push.pushed[k] != 0};
}

// Kept only for a few strays (at most one strand in 20): 24 bytes a point of each, against 20 of the set's own.
bool keepPush(const std::vector<int>& strays, int S) { return !strays.empty() && strays.size() * 20 <= size_t(S); }

// What the push was computed from besides the set: the strays, their shape draws (seed, tube), amount and noise,
// and the curve the direction away from the axis is measured on (the clumped one: the pull's clump groups,
// strength and profile).
bool keptPushHolds(const StyleMemo::StrayPush& push, const StyleParams& style, const TubeWork& tw, uint64_t seed,
                   int tubeId, int P) {
  if (!push.valid || push.seed != seed || push.stream != tubeId || push.points != P ||
      push.amount != tw.set.strayAmount || push.noise != tw.set.strayNoise || push.pull != tw.pull)
    return false;
  return !tw.pull || (push.clumps == tw.set.clumps && push.strength == tw.set.strength &&
                      sameRamp(push.clumpProfile, style.clump.profile));
}

void startPush(StyleMemo::StrayPush& push, const std::vector<int>& strays, const StyleParams& style,
               const TubeWork& tw, uint64_t seed, int tubeId, int P) {
  push.valid = false;
  push.seed = seed;
  push.stream = tubeId;
  push.points = P;
  push.strays = strays;
  push.amount = tw.set.strayAmount;
  push.noise = tw.set.strayNoise;
  push.pull = tw.pull;
  push.clumps = tw.set.clumps;
  push.strength = tw.set.strength;
  push.clumpProfile = style.clump.profile;
  push.push.resize(strays.size() * size_t(P) * 3);
  push.pushed.assign(strays.size(), 0);
}

// A stray's push amount·factor·R·t²·(radial·(1 + noise·m1) + noise·m2·(T × radial)), then its length change.
// Returns whether t and width were rewritten (the points are then in the M lanes). `kept`: the push of this
// stray as an earlier pass computed it (StyleMemo::StrayPush), added instead of computed; else, `keep` non-null,
// the push computed here is recorded there.
bool shapeStray(const TubeWork& tw, int s, const float* t, Lanes& l, float* tOut, float* widthOut,
                const StrayPushLanes* kept, StrayPushLanes* keep) {
  const int P = l.P;
  Rng rng(mixSeed(tw.shapeStream, uint64_t(s)));  // four draws, always
  const double factor = rng.uniform(0.5, 1.5);
  const double lengthU = rng.uniform();
  double *x = l[kX], *y = l[kY], *z = l[kZ];
  if (kept) {
    if (kept->pushed)
      for (int i = 0; i < P; ++i) {
        x[i] += kept->x[i];
        y[i] += kept->y[i];
        z[i] += kept->z[i];
      }
  } else {
    const Noise m1 = drawNoise(rng, *tw.strayWaves, 1.0), m2 = drawNoise(rng, *tw.strayWaves, 1.0);
    const double amp = tw.set.strayAmount * factor, nu = tw.set.strayNoise;
    if (keep) keep->pushed = amp != 0;
    if (amp != 0) {
      const LaneView f = tw.frame;
      const double *rx = l[kRx], *ry = l[kRy], *rz = l[kRz];
      const double *tx = f[kTx], *ty = f[kTy], *tz = f[kTz];
      for (int i = 0; i < P; ++i) {
        const double ti = t[i];
        const double g = amp * f[kRadius][i] * ti * ti;
        const double along = g * (1.0 + nu * m1.at(*tw.strayWaves, i)), side = g * nu * m2.at(*tw.strayWaves, i);
        // The whole right-hand side, then the sum (what x += … computes), so a kept push adds the same double.
        const double px = along * rx[i] + side * (ty[i] * rz[i] - tz[i] * ry[i]);
        const double py = along * ry[i] + side * (tz[i] * rx[i] - tx[i] * rz[i]);
        const double pz = along * rz[i] + side * (tx[i] * ry[i] - ty[i] * rx[i]);
        x[i] += px;
        y[i] += py;
        z[i] += pz;
        if (keep) {
          keep->x[i] = px;
          keep->y[i] = py;
          keep->z[i] = pz;
        }
      }
    }
  }
  if (!tw.lengthChange) return false;
  const double lambda = std::max(0.05, 1.0 + tw.set.strayLength * lengthU);
  const double* pts[3] = {l[kX], l[kY], l[kZ]};
  double* const moved[3] = {l[kMx], l[kMy], l[kMz]};
  cumulativeLength(pts[0], pts[1], pts[2], P, l[kCum]);
  resampleByLength(pts, P, lambda, l[kCum], moved);
  cumulativeLength(moved[0], moved[1], moved[2], P, l[kCum]);
  arcLengthT(l[kCum], P, tw.rootWidth, *tw.taper, tOut, widthOut);
  return true;
}

// A stray: clumped and frizzed like the others, its direction away from the axis taken between the two (so the
// push arcs smoothly whatever the frizz), then pushed and maybe resampled. The push does not depend on the frizz:
// `kept` / `keep` as in shapeStray (with a kept push the direction away from the axis is not needed).
void styleStray(const TubeWork& tw, const StrandSet& in, int s, const double* centre, Lanes& l,
                const StrandOutput& out, const StrayPushLanes* kept, StrayPushLanes* keep) {
  const int P = l.P;
  const float* p = &in.positions[size_t(s) * P * 3];
  const float* t = &in.t[size_t(s) * P];
  double *x = l[kX], *y = l[kY], *z = l[kZ], *g = l[kG];
  for (int i = 0; i < P; ++i) {
    double v[2] = {0, 0};
    if (tw.pull || tw.frizz) tw.profiles->eval(t[i], v);
    x[i] = p[3 * i];
    y[i] = p[3 * i + 1];
    z[i] = p[3 * i + 2];
    if (tw.pull) {
      const double w = pullWeight(tw, v[0]);
      x[i] += w * (centre[i] - x[i]);
      y[i] += w * (centre[P + i] - y[i]);
      z[i] += w * (centre[2 * P + i] - z[i]);
    }
    g[i] = tw.frizzScale[size_t(i)] * v[1];
  }
  if (!kept) awayFromAxis(tw, in.theta[size_t(s)], l);
  if (tw.frizz) {
    Noise n1, n2;
    frizzNoise(tw, s, n1, n2);
    const LaneView f = tw.frame;
    for (int i = 0; i < P; ++i) {
      const double a = g[i] * n1.at(*tw.frizzWaves, i), b = g[i] * n2.at(*tw.frizzWaves, i);
      x[i] += a * f[kNx][i] + b * f[kBx][i];
      y[i] += a * f[kNy][i] + b * f[kBy][i];
      z[i] += a * f[kNz][i] + b * f[kBz][i];
    }
  }
  const bool resampled = shapeStray(tw, s, t, l, out.t + size_t(s) * P, out.width + size_t(s) * P, kept, keep);
  const double *rx = resampled ? l[kMx] : x, *ry = resampled ? l[kMy] : y, *rz = resampled ? l[kMz] : z;
  float* o = out.positions + size_t(s) * P * 3;
  HT_SCALAR_LOOP
  for (int i = 0; i < P; ++i) {
    o[3 * i] = float(rx[i]);
    o[3 * i + 1] = float(ry[i]);
    o[3 * i + 2] = float(rz[i]);
  }
}

// `memo`: the set's (or null). Its frame when it holds one (it depends on the set alone), else built (and kept
// there when `keep`).
void prepareTube(const StrandSet& in, const StyleParams& style, const Ramp& taper, bool anyStray, TubeWork& tw,
                 const StyleMemo* memo, StyleMemo* keep) {
  const int P = in.pointsPerStrand;
  if (memo && memo->frameValid && memo->frame.size() == size_t(P) * kFrameLanes) {
    tw.frame = LaneView{memo->frame.data(), P};
  } else {
    AxisFrame axis;
    loadAxis(in, axis);
    buildFrames(axis);
    std::vector<double>& lanes = keep ? keep->frame : tw.ownFrame;
    if (keep) keep->frameValid = false;
    frameLanes(axis, lanes);
    if (keep) keep->frameValid = true;
    tw.frame = LaneView{lanes.data(), P};
  }
  if (tw.pull || tw.frizz) tw.profiles = profileTable(style.clump.profile, style.frizz.profile);
  tw.frizzScale.assign(size_t(P), 0.0);
  if (tw.frizz) {
    tw.frizzWaves = harmonicsTable(P, tw.set.frequency);
    const double* radius = tw.frame[kRadius];  // the axis radius, as loadAxis gave it
    for (int i = 0; i < P; ++i) tw.frizzScale[size_t(i)] = tw.set.frizz * radius[i];
  }
  if (anyStray) tw.strayWaves = harmonicsTable(P, kStrayNoisePeriods);
  if (tw.lengthChange) tw.taper = taperTable(taper);
}

// explicitStrandMask's strands as a list, ascending: the set's own explicit strands (kept in the memo, they
// depend on the set alone) merged with the strays, unless the clump groups outnumber the record's 24 bits (then
// the mask itself).
std::vector<int> explicitStrandList(const StrandSet& in, const std::vector<int>& strays, const Clumps* clumps,
                                    StyleMemo* memo) {
  const int S = std::max(0, in.strands), P = in.pointsPerStrand;
  const size_t groups = clumps && P > 0 ? size_t(std::max(0, clumps->groups)) : 0;
  std::vector<int> list;
  if (groups > (size_t(1) << 24)) {
    const std::vector<char> mask = explicitStrandMask(in, strays, clumps->group.data());
    for (int s = 0; s < S; ++s)
      if (mask[size_t(s)]) list.push_back(s);
    return list;
  }
  StyleMemo fresh;
  StyleMemo& m = memo ? *memo : fresh;
  if (!m.ownValid) {
    m.blends = describableAsBlends(in);
    m.own.clear();
    if (m.blends)
      for (int s = 0; s < S; ++s)
        if (in.blend.source[size_t(s)] == StrandBlend::kOwnPoints) m.own.push_back(s);
    m.ownValid = true;
  }
  if (!m.blends) {  // every strand
    list.resize(size_t(S));
    for (int s = 0; s < S; ++s) list[size_t(s)] = s;
    return list;
  }
  list.reserve(m.own.size() + strays.size());
  size_t a = 0, c = 0;
  while (a < m.own.size() || c < strays.size()) {
    const bool own = c == strays.size() || (a < m.own.size() && m.own[a] <= strays[c]);
    const int s = own ? m.own[a++] : strays[c++];
    if (s < 0 || s >= S) continue;
    if (list.empty() || list.back() != s) list.push_back(s);
  }
  return list;
}

void styleImpl(const StrandSet& in, const StyleParams& style, uint64_t seed, int tubeId, double rootWidth,
               const Ramp& taper, const StrandOutput& out) {
  const int S = in.strands, P = in.pointsPerStrand;
  TubeWork tw;
  tw.set = sanitize(style);
  tw.pull = tw.set.clumps > 0 && tw.set.strength > 0;
  tw.frizz = tw.set.frizz > 0;
  // The strays and clump groups: the memo's when its keys match, else computed (and kept there).
  std::vector<int> ownStrays;
  Clumps ownClumps;
  const std::vector<int>& strays = out.keep ? memoStrays(in, style.strays, seed, tubeId, out.keep->strays)
                                            : (ownStrays = chooseStrays(in, style.strays, seed, tubeId));
  if (tw.set.clumps > 0) {
    if (out.keep) {
      // The labels need the groups only; the pull needs their centres (summed while this set is in cache).
      tw.clumps = &memoClumps(in, tw.set.clumps, seed, tubeId, out.keep->clumps, tw.pull && !out.labelsOnly);
    } else {
      assignClumps(in, tw.set.clumps, seed, tubeId, ownClumps);
      tw.clumps = &ownClumps;
    }
  }
  const bool anyStray = !strays.empty();
  tw.lengthChange = anyStray && tw.set.strayLength != 0;
  tw.rootWidth = rootWidth;
  tw.frizzStream = tubeStream(seed, kFrizzPurpose, tubeId);
  tw.shapeStream = tubeStream(seed, kStrayShapePurpose, tubeId);
  const bool moves = tw.pull || tw.frizz;  // every strand's points change

  // explicitOnly: the strands the description carries as points, by its own rule (strays among them), ascending.
  const bool restricted = out.explicitOnly && !out.labelsOnly;
  const std::vector<int> only =
      restricted ? explicitStrandList(in, strays, tw.pull ? tw.clumps : nullptr, out.keep) : std::vector<int>();
  // The window of strands written (StrandOutput::first, count): all of them unless a caller asks for a part.
  const size_t first = restricted ? 0 : std::min(out.first, size_t(S));
  const size_t last = restricted ? size_t(S) : first + std::min(out.count, size_t(S) - first);
  const bool windowed = first != 0 || last != size_t(S);
  // The strands written, in order: only, or the window's.
  const size_t count = restricted ? only.size() : last - first;
  auto strandAt = [&](size_t k) { return restricted ? only[k] : int(first + k); };
  const size_t firstPoint = first * size_t(P), windowPoints = (last - first) * size_t(P);

  // Whatever the effects leave alone is a copy; t and width change only on strays that change length (those
  // are written again below).
  if (out.labelsOnly) {
    // Labels only: no point is read or written here.
  } else if ((out.copyTimes || tw.lengthChange) && !restricted) {
    std::memcpy(out.t + firstPoint, in.t.data() + firstPoint, windowPoints * sizeof(float));
    if (!in.width.empty()) std::memcpy(out.width + firstPoint, in.width.data() + firstPoint, windowPoints * sizeof(float));
  } else if (out.copyTimes || tw.lengthChange) {
    for (int s : only) {
      std::memcpy(out.t + size_t(s) * P, &in.t[size_t(s) * P], size_t(P) * sizeof(float));
      if (!in.width.empty()) std::memcpy(out.width + size_t(s) * P, &in.width[size_t(s) * P], size_t(P) * sizeof(float));
    }
  }
  if (!moves && !restricted && !out.labelsOnly)
    std::memcpy(out.positions + firstPoint * 3, in.positions.data() + firstPoint * 3, windowPoints * 3 * sizeof(float));
  if (!moves && restricted)  // strays are restyled below
    for (int s : only)
      std::memcpy(out.positions + size_t(s) * P * 3, &in.positions[size_t(s) * P * 3], size_t(P) * 3 * sizeof(float));
  for (int s = 0, c = 0; s < S; ++s) {  // strays ascending: c is the next one
    const bool stray = size_t(c) < strays.size() && strays[size_t(c)] == s;
    c += stray ? 1 : 0;
    out.flags[s] = (in.flags[size_t(s)] & ~uint32_t(kStrandStray)) | (stray ? kStrandStray : 0u);
    out.clump[s] = tw.set.clumps > 0 ? in.clump[size_t(s)] * uint32_t(tw.set.clumps) + tw.clumps->index[size_t(s)]
                                     : in.clump[size_t(s)];
  }
  if (out.labelsOnly || (!moves && !anyStray)) return;

  prepareTube(in, style, taper, anyStray, tw, out.keep, out.keep);
  const int harmonics = tw.frizz ? tw.frizzWaves->active : 0;
  const DirectFn direct = tw.pull ? directFor<true>(harmonics) : directFor<false>(harmonics);
  const PairFn pair = tw.pull ? pairFor<true>(harmonics) : pairFor<false>(harmonics);
  Lanes l;
  l.resize(P, kStrayLanes);
  auto centreOf = [&](int s) {
    return tw.pull ? &tw.clumps->centre[size_t(tw.clumps->group[size_t(s)]) * P * 3] : nullptr;
  };
  // The strays' push, kept from an earlier pass with the same inputs (a frizz restyle; of a stray percent change,
  // the strays that were strays before), and kept from this one for the next.
  StyleMemo::StrayPush* push = out.keep ? &out.keep->strayPush : nullptr;
  const bool pushKept = push && keptPushHolds(*push, style, tw, seed, tubeId, P);
  const bool same = pushKept && push->strays == strays;  // all kept, in place (a frizz restyle)
  // A window styles some strays only: it reads a kept push but records none (a full read does).
  const bool pushKeep = push && !same && !windowed && keepPush(strays, S);
  StyleMemo::StrayPush next;
  if (pushKeep) startPush(next, strays, style, tw, seed, tubeId, P);
  size_t old = 0;  // the first kept stray ≥ the strand at hand
  size_t c = 0, styledStrays = 0;  // c: the first stray ≥ the strand at hand (both ascending)
  for (size_t k = 0; k < count; ++k) {
    const int s = strandAt(k);
    while (c < strays.size() && strays[c] < s) ++c;
    const bool stray = c < strays.size() && strays[c] == s;
    if (!moves && !stray) continue;
    if (stray) {
      if (pushKept)
        while (old < push->strays.size() && push->strays[old] < s) ++old;
      const bool kept = pushKept && old < push->strays.size() && push->strays[old] == s;
      const StrayPushLanes was = kept ? pushLanes(*push, old, P) : StrayPushLanes{};
      StrayPushLanes lanes = pushKeep ? pushLanes(next, c, P) : StrayPushLanes{};
      styleStray(tw, in, s, centreOf(s), l, out, kept ? &was : nullptr, pushKeep && !kept ? &lanes : nullptr);
      if (pushKeep && kept) {  // carried over
        std::memcpy(lanes.x, was.x, size_t(P) * 3 * sizeof(double));
        lanes.pushed = was.pushed;
      }
      if (pushKeep) next.pushed[c] = lanes.pushed;
      ++styledStrays;
    } else if (k + 1 < count && strandAt(k + 1) == s + 1 && !(c < strays.size() && strays[c] == s + 1)) {
      // Two at once (bit-identical to one at a time).
      const size_t a = size_t(s) * P, b = a + size_t(P);
      pair(tw, s, P, &in.positions[a * 3], &in.positions[b * 3], &in.t[a], &in.t[b], centreOf(s), centreOf(s + 1),
           out.positions + a * 3, out.positions + b * 3);
      ++k;
    } else {
      direct(tw, s, P, &in.positions[size_t(s) * P * 3], &in.t[size_t(s) * P], centreOf(s),
             out.positions + size_t(s) * P * 3);
    }
  }
  if (pushKeep && styledStrays == strays.size()) {  // every stray's recorded
    next.valid = true;
    *push = std::move(next);
  }
}

}  // namespace

std::vector<int> describeStyleTables(const StrandSet& in, const StyleParams& style, uint64_t seed, int tubeId,
                                     TubeExpansion& out, const StyleMemo* memo, std::vector<int>& ownGroup,
                                     const std::vector<int>*& group) {
  const int S = in.strands, P = in.pointsPerStrand;
  group = nullptr;
  if (!style.active() || !consistent(in) || S == 0) return {};
  TubeWork tw;
  tw.set = sanitize(style);
  tw.pull = tw.set.clumps > 0 && tw.set.strength > 0;
  tw.frizz = tw.set.frizz > 0;
  // The style pass's strays and clump groups when its memo holds them for these arguments (the same functions'
  // results), else computed.
  const StyleMemo::Strays* ms = memo ? &memo->strays : nullptr;
  const bool keptStrays = ms && ms->chosenValid && ms->count == strayCount(in, style.strays) &&
                          (ms->count == 0 || (ms->candidatesValid && ms->seed == seed && ms->stream == tubeId &&
                                              sameRamp(ms->distribution, style.strays.distribution)));
  std::vector<int> strays = keptStrays ? ms->chosen : chooseStrays(in, style.strays, seed, tubeId);
  out.pull = tw.pull;
  out.frizz = tw.frizz;
  out.strength = float(tw.set.strength);
  if (!tw.pull && !tw.frizz) return strays;
  const StyleMemo::Clumps* mc = memo ? &memo->clumps : nullptr;
  const bool keptClumps = mc && mc->valid && mc->seed == seed && mc->stream == tubeId &&
                          mc->count == tw.set.clumps && mc->group.size() == size_t(S) && P > 0 &&
                          (mc->centred || !tw.pull) && mc->centre.size() % (size_t(P) * 3) == 0;
  Clumps own;
  if (tw.pull && !keptClumps) assignClumps(in, tw.set.clumps, seed, tubeId, own);
  const std::vector<double>& centre = keptClumps ? mc->centre : own.centre;
  if (tw.pull) {
    if (keptClumps) {
      group = &mc->group;
    } else {
      ownGroup = std::move(own.group);
      group = &ownGroup;
    }
  }
  const Ramp unusedTaper;  // only a stray's length change reads the taper table
  prepareTube(in, style, unusedTaper, false, tw, memo, nullptr);
  out.profiles.resize(size_t(kRampSteps + 1) * 2);
  for (int j = 0; j <= kRampSteps; ++j)
    for (int r = 0; r < 2; ++r) out.profiles[size_t(j) * 2 + size_t(r)] = float(tw.profiles->node(j, r));
  out.frame.resize(size_t(P) * 6);
  out.frizzScale.resize(size_t(P));
  for (int i = 0; i < P; ++i) {
    const int lanes[6] = {kNx, kNy, kNz, kBx, kBy, kBz};
    for (int c = 0; c < 6; ++c) out.frame[size_t(i) * 6 + size_t(c)] = float(tw.frame[lanes[c]][i]);
    out.frizzScale[size_t(i)] = float(tw.frizzScale[size_t(i)]);
  }
  if (tw.frizz) {
    out.waves.resize(tw.frizzWaves->sc.size());
    for (size_t k = 0; k < out.waves.size(); ++k) out.waves[k] = float(tw.frizzWaves->sc[k]);
    for (int k = 0; k < kHarmonics; ++k) out.fade[k] = float(tw.frizzWaves->fade[k]);
  }
  if (tw.pull) {
    const size_t G = centre.size() / (size_t(P) * 3);
    out.centres.resize(G * size_t(P) * 3);
    for (size_t g = 0; g < G; ++g)
      for (int i = 0; i < P; ++i)
        for (int d = 0; d < 3; ++d)
          out.centres[(g * P + size_t(i)) * 3 + size_t(d)] = float(centre[g * P * 3 + size_t(d) * P + i]);
  }
  return strays;
}

void describeFrizzDraws(uint64_t seed, int tubeId, int S, ExpansionRecord* records) {
  const uint64_t stream = tubeStream(seed, kFrizzPurpose, tubeId);
  for (int s = 0; s < S; ++s) {
    ExpansionRecord& rec = records[size_t(s)];
    Rng rng(mixSeed(stream, uint64_t(s)));  // frizzNoise's two draws
    const uint64_t a = rng.next(), b = rng.next();
    rec.frizzBits[0] = uint32_t(a);
    rec.frizzBits[1] = uint32_t(a >> 32);
    rec.frizzBits[2] = uint32_t(b);
    rec.frizzBits[3] = uint32_t(b >> 32);
  }
}

std::vector<int> describeStyle(const StrandSet& in, const StyleParams& style, uint64_t seed, int tubeId,
                               TubeExpansion& out, const StyleMemo* memo) {
  const int S = in.strands;
  if (out.records.size() != size_t(std::max(0, S))) return {};
  std::vector<int> ownGroup;
  const std::vector<int>* group = nullptr;
  std::vector<int> strays = describeStyleTables(in, style, seed, tubeId, out, memo, ownGroup, group);
  for (int s = 0; s < S; ++s) out.records[size_t(s)].group = group ? uint32_t((*group)[size_t(s)]) : 0u;
  if (out.frizz) describeFrizzDraws(seed, tubeId, S, out.records.data());
  return strays;
}

std::vector<std::pair<double, double>> clumpCentres(int count, uint64_t seed, int tubeId) {
  try {
    return sunflowerCentres(count, seed, tubeId);
  } catch (...) {  // std::bad_alloc for an absurd count: no centres rather than a throw
    return {};
  }
}

std::vector<int> chooseStrays(const StrandSet& in, const StrayParams& strays, uint64_t seed, int tubeId) {
  try {
    return chooseStraysImpl(in, strays, seed, tubeId);
  } catch (...) {  // std::bad_alloc: no strays rather than a throw
    return {};
  }
}

void styleStrandsInto(const StrandSet& in, const StyleParams& style, uint64_t seed, int tubeId, double rootWidth,
                      const Ramp& taper, const StrandOutput& out) {
  if (out.keep && (out.set == 0 || out.keep->set != out.set || !consistent(in))) {
    out.keep->clear();  // made from another set (or an unnamed one): nothing in it holds
    out.keep->set = consistent(in) ? out.set : 0;
  }
  if (out.keep && strayCount(in, style.strays) == 0) out.keep->releaseStrays();
  if (!style.active() || !consistent(in) || !complete(out) || in.strands == 0) {
    plainCopy(in, out);
    return;
  }
  try {
    styleImpl(in, style, seed, tubeId, rootWidth, taper, out);
  } catch (...) {  // std::bad_alloc on the scratch: unstyled rather than a throw
    if (out.keep) out.keep->clear();
    plainCopy(in, out);
  }
}

StrandSet styleStrands(const StrandSet& in, const StyleParams& style, uint64_t seed, int tubeId, double rootWidth,
                       const Ramp& taper) {
  try {
    StrandSet out = in;
    if (!consistent(in)) return out;
    styleStrandsInto(in, style, seed, tubeId, rootWidth, taper,
                     StrandOutput{out.positions.data(), out.t.data(), out.width.data(), out.flags.data(),
                                  out.clump.data()});
    return out;
  } catch (...) {  // the copy itself did not fit
    return StrandSet{};
  }
}

}  // namespace hairtubes
