// Classifying a tube and choosing its field and root (docs/method.md §3).
//
// The class is decided by boundary loops and genus, and — decisively — by the isolines: a closed-tip tube and
// a flat card are both discs with one loop, and only their mid isolines (closed loops vs. open arcs) tell them
// apart. Fields are tried in the class's order; the first that passes the validity test wins.
#include "hairtubes/field.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <tuple>

#include "hairtubes/detmath.h"
#include "hairtubes/isolines.h"

namespace hairtubes {

const char* toString(FieldMode m) {
  switch (m) {
    case FieldMode::Auto: return "auto";
    case FieldMode::Harmonic: return "harmonic";
    case FieldMode::Fiedler: return "fiedler";
  }
  return "auto";
}

const char* toString(TubeClass c) {
  switch (c) {
    case TubeClass::OpenBoth: return "open-both";
    case TubeClass::ClosedTip: return "closed-tip";
    case TubeClass::Closed: return "closed";
    case TubeClass::Card: return "card";
    case TubeClass::Ring: return "ring";
    case TubeClass::Branching: return "branching";
    case TubeClass::NonManifold: return "non-manifold";
    case TubeClass::Unknown: return "unknown";
  }
  return "unknown";
}

namespace {

constexpr int kValidityLevels = 15;  // docs/method.md §3: 15 values evenly spread over [0.1, 0.9]

Eigen::VectorXd normalized(const Eigen::VectorXd& v) {
  const double lo = v.minCoeff(), hi = v.maxCoeff();
  if (!(hi > lo)) return Eigen::VectorXd::Zero(v.size());
  return (v.array() - lo) / (hi - lo);
}

double meanOver(const Eigen::VectorXd& v, const std::vector<uint32_t>& idx) {
  double s = 0;
  for (uint32_t i : idx) s += v[i];
  return idx.empty() ? 0 : s / double(idx.size());
}

// Total length and length-weighted centroid of the level set at `value` (the end widths of §3's root rule).
void levelSetExtent(const PolyMesh& mesh, const Eigen::VectorXd& values, double value, double& width,
                    Vec3& center) {
  width = 0;
  Vec3 acc = Vec3::Zero();
  for (const Isoline& line : traceIsolines(mesh, values, value)) {
    const size_t n = line.points.size();
    const size_t segments = line.closed ? n : (n ? n - 1 : 0);
    for (size_t i = 0; i < segments; ++i) {
      const Vec3& a = line.points[i];
      const Vec3& b = line.points[(i + 1) % n];
      const double len = (b - a).norm();
      width += len;
      acc += len * 0.5 * (a + b);
    }
  }
  center = width > 0 ? Vec3(acc / width) : Vec3::Zero();
}

// Card end check: the levels a card's end rings come close to (rings.cpp starts them at ε ≥ 0.001). A Fiedler
// field whose extremes sit at two corners (a notched tip, a ragged root) passes the 15 levels in [0.1, 0.9]
// but splits into two arcs here; then the field is wrong, not the card (docs/method.md §5).
constexpr double kCardEndLevels[] = {0.01, 0.02, 0.04, 0.07};

std::string cardEndValidity(const PolyMesh& mesh, const Eigen::VectorXd& values) {
  for (double level : kCardEndLevels) {
    for (double value : {level, 1 - level}) {
      size_t closed = 0, open = 0;
      for (const Isoline& l : traceIsolines(mesh, values, value)) (l.closed ? closed : open)++;
      if (open != 1 || closed != 0) {
        std::ostringstream why;
        why.precision(3);
        why << "card level " << value << " has " << open << " open arc" << (open == 1 ? "" : "s");
        if (closed) why << " and " << closed << " closed loop" << (closed == 1 ? "" : "s");
        return why.str();
      }
    }
  }
  return {};
}

// Root and tip edges of a card (docs/method.md §5): the boundary runs at the Fiedler vector's extremes. On the
// loop, "low" vertices lie within kCardEdgeBand of the boundary minimum and "high" ones within it of the
// maximum (relative to the boundary range); the tip edge is the shortest run holding every high vertex (a
// notched tip has two prongs: the notch between them belongs to the tip), the root edge the run from the
// first to the last low vertex outside it. The rest of the loop are the two sides (free: natural boundary).
constexpr double kCardEdgeBand = 0.02;

bool cardEdges(const std::vector<uint32_t>& loop, const Eigen::VectorXd& x, std::vector<uint32_t>& root,
               std::vector<uint32_t>& tip) {
  const size_t m = loop.size();
  if (m < 4) return false;
  double lo = x[loop[0]], hi = lo;
  size_t argmin = 0;
  for (size_t i = 1; i < m; ++i) {
    const double v = x[loop[i]];
    if (v < lo) { lo = v; argmin = i; }
    hi = std::max(hi, v);
  }
  if (!(hi > lo)) return false;
  const double band = kCardEdgeBand * (hi - lo);
  auto isLow = [&](size_t i) { return x[loop[i % m]] <= lo + band; };
  auto isHigh = [&](size_t i) { return x[loop[i % m]] >= hi - band; };
  // Walk forward and backward from the minimum to the first high vertex: the tip run lies between them.
  size_t fwd = 0, bwd = 0;
  while (fwd < m && !isHigh(argmin + fwd)) ++fwd;
  while (bwd < m && !isHigh(argmin + m - bwd)) ++bwd;
  if (fwd >= m || bwd >= m || fwd + bwd >= m) return false;
  // Root: the low vertices in the open run (argmin − bwd, argmin + fwd), from the first to the last.
  size_t first = 0, last = 0;
  bool any = false;
  for (size_t d = 1; d < fwd + bwd; ++d) {
    const size_t i = argmin + m - bwd + d;
    if (isLow(i)) { if (!any) first = d; last = d; any = true; }
  }
  if (!any) return false;
  root.clear();
  tip.clear();
  for (size_t d = first; d <= last; ++d) root.push_back(loop[(argmin + m - bwd + d) % m]);
  for (size_t d = fwd; d <= m - bwd; ++d) tip.push_back(loop[(argmin + d) % m]);
  // A low vertex inside the tip run means the extremes interleave: no root/tip split.
  for (size_t d = fwd; d <= m - bwd; ++d)
    if (isLow(argmin + d)) return false;
  return !root.empty() && !tip.empty();
}

// Per-vertex V (the mean of its corners' V): the hair direction of a card with UVs (docs/method.md §5).
bool vertexV(const PolyMesh& mesh, Eigen::VectorXd& v) {
  if (mesh.cornerUV.size() != mesh.faceVerts.size() || mesh.faceVerts.empty()) return false;
  v = Eigen::VectorXd::Zero(Eigen::Index(mesh.vertexCount()));
  Eigen::VectorXd count = Eigen::VectorXd::Zero(v.size());
  for (size_t c = 0; c < mesh.faceVerts.size(); ++c) {
    v[mesh.faceVerts[c]] += mesh.cornerUV[c].y();
    count[mesh.faceVerts[c]] += 1;
  }
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!(count[i] > 0)) return false;
    v[i] /= count[i];
  }
  return v.allFinite() && v.maxCoeff() > v.minCoeff();
}

// Pearson correlation over vertices.
double correlation(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::ArrayXd x = a.array() - a.mean(), y = b.array() - b.mean();
  const double den = std::sqrt((x * x).sum() * (y * y).sum());
  return den > 0 ? (x * y).sum() / den : 0.0;
}

// A card field already runs along V when it correlates with V at least this much (x₁ along a long card ≈ 0.99;
// across a wide sheet ≈ 0).
constexpr double kAlongV = 0.9;

// Fingers (docs/method.md §5): a card cut into fingers gets a harmonic card field that is flat over them (a free
// finger takes its base's value, a finger whose walls belong to the tip edge is held at 1), so no ring reaches
// into them. Flat: a face whose corner range over its longest edge is below kFlatGradient of the card's
// area-mean; a field flat over more than kFlatArea of the card is refused, naming the fingers (flat pieces of
// at least 1 % of the area, edge-connected) and the levels they hang from. Measured (cards_test): healthy
// harmonic card fields ≤ 0.055, fingered or deeply forked sheets ≥ 0.12.
constexpr double kFlatGradient = 0.1, kFlatArea = 0.1;

// Prongs of a card's tip: the loop's local maxima of `coord` (plateaus count once) in its upper half.
size_t prongs(const std::vector<uint32_t>& loop, const Eigen::VectorXd& coord) {
  std::vector<double> c;  // the loop's values, plateaus merged
  for (uint32_t v : loop)
    if (c.empty() || coord[v] != c.back()) c.push_back(coord[v]);
  while (c.size() > 1 && c.front() == c.back()) c.pop_back();
  double lo = c.empty() ? 0 : c[0], hi = lo;
  for (double x : c) { lo = std::min(lo, x); hi = std::max(hi, x); }
  size_t count = 0;
  for (size_t i = 0; i < c.size() && c.size() >= 3; ++i)
    count += c[i] > c[(i + c.size() - 1) % c.size()] && c[i] > c[(i + 1) % c.size()] && c[i] > 0.5 * (lo + hi);
  return count;
}

std::string fingersNote(const PolyMesh& mesh, const Eigen::VectorXd& values, const std::vector<uint32_t>& loop,
                        const Eigen::VectorXd& coord) {
  const size_t F = mesh.faceCount();
  std::vector<double> grad(F), area(F), level(F);
  double total = 0, mean = 0;
  for (size_t f = 0; f < F; ++f) {
    const uint32_t* v = mesh.face(f);
    const size_t n = mesh.faceSize(f);
    double lo = values[v[0]], hi = lo, edge = 0, sum = 0;
    Vec3 twice = Vec3::Zero();
    for (size_t i = 0; i < n; ++i) {
      const Vec3 &a = mesh.positions[v[i]], &b = mesh.positions[v[(i + 1) % n]];
      lo = std::min(lo, values[v[i]]);
      hi = std::max(hi, values[v[i]]);
      sum += values[v[i]];
      edge = std::max(edge, (b - a).norm());
      twice += a.cross(b);
    }
    area[f] = 0.5 * twice.norm();
    grad[f] = edge > 0 ? (hi - lo) / edge : 0;
    level[f] = sum / double(n);
    total += area[f];
    mean += grad[f] * area[f];
  }
  if (!(total > 0)) return {};
  mean /= total;
  std::vector<uint32_t> parent(F);
  for (size_t f = 0; f < F; ++f) parent[f] = uint32_t(f);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto flat = [&](size_t f) { return grad[f] < kFlatGradient * mean; };
  double flatArea = 0;
  for (size_t f = 0; f < F; ++f) flatArea += flat(f) ? area[f] : 0;
  if (flatArea <= kFlatArea * total) return {};
  // Join flat faces across shared edges (edges sorted by their vertex pair).
  std::vector<std::tuple<uint32_t, uint32_t, uint32_t>> edges;
  for (size_t f = 0; f < F; ++f) {
    if (!flat(f)) continue;
    const uint32_t* v = mesh.face(f);
    const size_t n = mesh.faceSize(f);
    for (size_t i = 0; i < n; ++i)
      edges.emplace_back(std::min(v[i], v[(i + 1) % n]), std::max(v[i], v[(i + 1) % n]), uint32_t(f));
  }
  std::sort(edges.begin(), edges.end());
  for (size_t e = 1; e < edges.size(); ++e)
    if (std::get<0>(edges[e]) == std::get<0>(edges[e - 1]) && std::get<1>(edges[e]) == std::get<1>(edges[e - 1]))
      parent[find(std::get<2>(edges[e]))] = find(std::get<2>(edges[e - 1]));
  std::vector<double> pieceArea(F, 0.0), pieceLow(F, 2.0);
  for (size_t f = 0; f < F; ++f) {
    if (!flat(f)) continue;
    const uint32_t r = find(uint32_t(f));
    pieceArea[r] += area[f];
    pieceLow[r] = std::min(pieceLow[r], level[f]);
  }
  const size_t fingers = prongs(loop, coord);
  double first = 2, last = -1;
  for (size_t f = 0; f < F; ++f) {
    if (pieceArea[f] < 0.01 * total) continue;
    first = std::min(first, pieceLow[f]);
    last = std::max(last, pieceLow[f]);
  }
  std::ostringstream why;
  why.precision(2);
  why << "the card forks into " << fingers << " fingers (prongs of the tip edge), the field flat over them from "
      << "level " << first << " to " << last << " (over " << int(100 * flatArea / total + 0.5)
      << " % of the card: no ring reaches into them); branching cards are not groomed yet: split it into one "
         "card per finger";
  return why.str();
}

struct Candidate {
  Eigen::VectorXd values;
  int chosen;
  std::string source;
};

}  // namespace

std::string fieldValidity(const PolyMesh& mesh, const Eigen::VectorXd& values, bool card) {
  for (int i = 0; i < kValidityLevels; ++i) {
    const double value = 0.1 + 0.8 * double(i) / double(kValidityLevels - 1);
    const std::vector<Isoline> lines = traceIsolines(mesh, values, value);
    size_t closed = 0, open = 0;
    for (const Isoline& l : lines) (l.closed ? closed : open)++;
    const bool pass = card ? (open == 1 && closed == 0) : (closed == 1 && open == 0);
    if (!pass) {
      std::ostringstream why;
      why.precision(3);
      why << "level " << value << " has " << closed << " closed loop" << (closed == 1 ? "" : "s") << " and "
          << open << " open arc" << (open == 1 ? "" : "s");
      return why.str();
    }
  }
  return {};
}

std::string periodicFieldValidity(const PolyMesh& mesh, const Eigen::VectorXd& values, std::vector<Vec3>* centers) {
  if (centers) centers->clear();
  for (int i = 0; i < kValidityLevels; ++i) {
    const double value = double(i) / double(kValidityLevels);
    const std::vector<Isoline> lines = tracePeriodicIsolines(mesh, values, value);
    size_t closed = 0, open = 0;
    for (const Isoline& l : lines) (l.closed ? closed : open)++;
    if (closed != 1 || open != 0) {
      std::ostringstream why;
      why.precision(3);
      why << "level " << value << " has " << closed << " closed loop" << (closed == 1 ? "" : "s") << " and "
          << open << " open arc" << (open == 1 ? "" : "s");
      return why.str();
    }
    if (centers) {
      Vec3 c = Vec3::Zero();
      for (const Vec3& p : lines[0].points) c += p;
      centers->push_back(c / double(lines[0].points.size()));
    }
  }
  return {};
}

namespace {

// A genus-1 ring (docs/method.md §3): θ = atan2(x_b, x_a) of two low eigenvectors, as a fraction of a turn in [0, 1).
// On a ring the two lowest modes are the cos/sin pair along it; the other pairs of x1..x4 are tried after
// (in order) for uneven rings where the pair is split by another mode. One eigen solve, no extra one.
Result<TubeField> ringField(const Tube& tube, const Topology&, const Operators& ops, const FieldParams& params) {
  const PolyMesh& mesh = tube.mesh;
  auto fail = [&](StatusCode code, const std::string& msg) {
    return Result<TubeField>::failure(Status::error(code, "tube " + std::to_string(tube.id) + ": " + msg, tube.id));
  };
  Result<Eigenpairs> r = smallestEigenpairs(ops, std::max(params.nev, 3));
  if (!r.ok()) return fail(StatusCode::SolverFailed, r.status.message);
  const Eigenpairs& pairs = r.value;
  TubeField field;
  field.eigenvalues.assign(pairs.values.data(), pairs.values.data() + pairs.values.size());
  const int available = std::min(int(pairs.vectors.cols()), 5);
  for (int a = 1; a < available; ++a) {
    for (int b = a + 1; b < available; ++b) {
      Eigen::VectorXd v(pairs.vectors.rows());
      for (Eigen::Index i = 0; i < v.size(); ++i) {
        double x = det::atan2(pairs.vectors(i, b), pairs.vectors(i, a)) / det::kTwoPi;
        if (x < 0) x += 1;
        v[i] = x < 1 ? x : 0.0;
      }
      const std::string source = "periodic atan2(x" + std::to_string(b) + ", x" + std::to_string(a) + ")";
      const std::string why = periodicFieldValidity(mesh, v, &field.ringLevelCenter);
      if (!why.empty()) {
        field.tried.push_back(source + ": " + why);
        continue;
      }
      field.tubeClass = TubeClass::Ring;
      field.values = std::move(v);
      field.chosen = a;
      field.source = source;
      return Result<TubeField>::success(std::move(field));
    }
  }
  std::string msg = "closed ring (genus 1): no periodic field gives one closed cross-section per level (";
  for (size_t i = 0; i < field.tried.size(); ++i) msg += (i ? "; " : "") + field.tried[i];
  return fail(StatusCode::NoValidField, msg + ")");
}

}  // namespace

namespace {

Result<TubeField> fieldOf(const Tube& tube, const Topology& topo, const Operators& ops, const FieldParams& params) {
  const PolyMesh& mesh = tube.mesh;
  auto fail = [&](StatusCode code, const std::string& msg) {
    return Result<TubeField>::failure(Status::error(code, "tube " + std::to_string(tube.id) + ": " + msg, tube.id));
  };
  TubeField field;
  if (!topo.manifold()) {
    std::ostringstream why;
    why << "non-manifold (" << topo.nonManifoldEdges << " edges shared by more than two faces, "
        << topo.nonManifoldVertices << " non-manifold vertices); split or repair it";
    return fail(StatusCode::UnsupportedTopology, why.str());
  }
  const size_t loops = topo.boundaryLoops.size();
  if (loops > 2) {
    return fail(StatusCode::UnsupportedTopology,
                "branching: " + std::to_string(loops) + " boundary loops; split it into simple tubes");
  }
  if (loops == 0 && topo.genus > 1) {
    return fail(StatusCode::UnsupportedTopology,
                "closed surface of genus " + std::to_string(topo.genus) + " (" + std::to_string(topo.genus) +
                    " handles, no boundary): no single tube runs through it; split it into tubes (open, "
                    "closed-tip or one ring each) or remove the extra handles");
  }
  if (loops == 0 && topo.genus == 1) return ringField(tube, topo, ops, params);

  std::vector<Candidate> candidates;
  bool eigenSolved = false;
  Eigenpairs pairs;
  auto solveEigen = [&]() -> Status {
    if (eigenSolved) return Status::success();
    Result<Eigenpairs> r = smallestEigenpairs(ops, params.nev);
    if (!r.ok()) return r.status;
    pairs = std::move(r.value);
    eigenSolved = true;
    field.eigenvalues.assign(pairs.values.data(), pairs.values.data() + pairs.values.size());
    return Status::success();
  };

  // Open both ends: the harmonic field first (beyond the paper, docs/method.md §3 explains why), then x1..x4.
  const bool open2 = loops == 2;
  const bool tryHarmonic = open2 && params.mode != FieldMode::Fiedler;
  const bool tryEigen = !open2 || params.mode != FieldMode::Harmonic;

  auto test = [&](const Eigen::VectorXd& values, const std::string& source, TubeClass& cls) -> bool {
    if (loops == 1) {
      // A disc: mid isolines closed => closed tip; open edge to edge => card.
      std::string whyClosed = fieldValidity(mesh, values, false);
      if (whyClosed.empty()) { cls = TubeClass::ClosedTip; return true; }
      std::string whyCard = fieldValidity(mesh, values, true);
      if (whyCard.empty()) whyCard = cardEndValidity(mesh, values);
      if (whyCard.empty()) { cls = TubeClass::Card; return true; }
      // Report the card reason when the mid levels were open arcs (a card), else the closed-loop one.
      const bool readsAsCard = whyCard.rfind("card", 0) == 0 || whyClosed.find(" 0 closed loops") != std::string::npos;
      field.tried.push_back(source + ": " + (readsAsCard ? whyCard : whyClosed));
      return false;
    }
    std::string why = fieldValidity(mesh, values, false);
    if (why.empty()) { cls = open2 ? TubeClass::OpenBoth : TubeClass::Closed; return true; }
    field.tried.push_back(source + ": " + why);
    return false;
  };

  auto excluded = [&](const std::string& source) {
    return std::find(params.excluded.begin(), params.excluded.end(), source) != params.excluded.end();
  };
  TubeClass cls = TubeClass::Unknown;
  bool found = false;
  if (tryHarmonic && !excluded("harmonic")) {
    Result<Eigen::VectorXd> h = harmonicField(ops, topo.boundaryLoops[0], topo.boundaryLoops[1]);
    if (h.ok()) {
      Eigen::VectorXd v = normalized(h.value);
      if (test(v, "harmonic", cls)) {
        field.values = std::move(v);
        field.chosen = -1;
        field.source = "harmonic";
        found = true;
      }
    } else {
      field.tried.push_back("harmonic: " + h.status.message);
    }
  }
  if (!found && tryEigen) {
    Status s = solveEigen();
    if (!s.ok()) return fail(StatusCode::SolverFailed, s.message);
    const int available = int(pairs.vectors.cols());
    for (int k = 1; k < std::min(available, 5) && !found; ++k) {
      Eigen::VectorXd v = normalized(pairs.vectors.col(k));
      const std::string source = "fiedler x" + std::to_string(k);
      if (excluded(source)) continue;
      if (test(v, source, cls)) {
        field.values = std::move(v);
        field.chosen = k;
        field.source = source;
        found = true;
      }
    }
  }
  // A card the Fiedler vector x1 fails: the harmonic card field between the root and tip edges found on x1
  // (docs/method.md §5), tried when every eigenvector fails and preferred to a card read from x2 … x4 (a higher mode
  // across a card whose x1 failed). The same operator, one sparse solve, no further eigen solve.
  const bool higherModeCard = found && cls == TubeClass::Card && field.chosen >= 2;
  if ((!found || higherModeCard) && loops == 1 && eigenSolved && pairs.vectors.cols() > 1 &&
      params.mode != FieldMode::Fiedler && !excluded("harmonic card")) {
    std::vector<uint32_t> root, tip;
    if (!cardEdges(topo.boundaryLoops[0], pairs.vectors.col(1), root, tip)) {
      field.tried.push_back("harmonic card: no root and tip edge at the Fiedler vector's extremes");
    } else {
      Result<Eigen::VectorXd> h = harmonicField(ops, root, tip);
      if (!h.ok()) {
        field.tried.push_back("harmonic card: " + h.status.message);
      } else {
        Eigen::VectorXd v = normalized(h.value);
        std::string why = fieldValidity(mesh, v, true);
        if (why.empty()) why = cardEndValidity(mesh, v);
        if (why.empty()) why = fingersNote(mesh, v, topo.boundaryLoops[0], pairs.vectors.col(1));
        if (why.empty()) {
          if (higherModeCard) field.tried.push_back(field.source + ": a card read from a higher mode");
          cls = TubeClass::Card;
          field.values = std::move(v);
          field.chosen = -1;
          field.source = "harmonic card";
          found = true;
        } else if (!higherModeCard) {
          field.tried.push_back("harmonic card: " + why);
        }
      }
    }
  }
  // A card with UVs whose field runs across V (a sheet wider than long, x₁ along its width): the harmonic card
  // field from the min-V edge to the max-V edge, V being the hair direction of game cards (docs/method.md §5).
  Eigen::VectorXd V;
  if (loops == 1 && (!found || cls == TubeClass::Card) && params.mode != FieldMode::Fiedler &&
      !excluded("harmonic card (uv)") && vertexV(mesh, V) &&
      !(found && std::abs(correlation(field.values, V)) >= kAlongV)) {
    std::vector<uint32_t> root, tip;
    if (!cardEdges(topo.boundaryLoops[0], V, root, tip)) {
      field.tried.push_back("harmonic card (uv): the boundary does not split into a min-V and a max-V edge");
    } else {
      Result<Eigen::VectorXd> h = harmonicField(ops, root, tip);
      if (!h.ok()) {
        field.tried.push_back("harmonic card (uv): " + h.status.message);
      } else {
        Eigen::VectorXd v = normalized(h.value);
        std::string why = fieldValidity(mesh, v, true);
        if (why.empty()) why = cardEndValidity(mesh, v);
        if (why.empty()) why = fingersNote(mesh, v, topo.boundaryLoops[0], V);
        if (why.empty()) {
          if (found) field.tried.push_back(field.source + ": runs across the card's V");
          cls = TubeClass::Card;
          field.values = std::move(v);
          field.chosen = -1;
          field.source = "harmonic card (uv)";
          found = true;
        } else {
          field.tried.push_back("harmonic card (uv): " + why);
        }
      }
    }
  }
  if (!found) {
    std::string msg = "no field gives one cross-section per level (";
    for (size_t i = 0; i < field.tried.size(); ++i) msg += (i ? "; " : "") + field.tried[i];
    msg += ")";
    return fail(StatusCode::NoValidField, msg);
  }
  field.tubeClass = cls;

  // Assign boundary loops to ends by their mean field value (docs/method.md §5); two loops at one end: report.
  if (loops == 2) {
    const double m0 = meanOver(field.values, topo.boundaryLoops[0]);
    const double m1 = meanOver(field.values, topo.boundaryLoops[1]);
    if ((m0 < 0.5) == (m1 < 0.5)) {
      return fail(StatusCode::UnsupportedTopology, "both boundary loops lie at the same end of the field");
    }
    const int first = m0 < m1 ? 0 : 1;
    field.endLoop[0] = topo.boundaryLoops[first];
    field.endLoop[1] = topo.boundaryLoops[1 - first];
  } else if (loops == 1 && cls == TubeClass::ClosedTip) {
    const double m = meanOver(field.values, topo.boundaryLoops[0]);
    field.openEnd = m < 0.5 ? 0 : 1;
    field.endLoop[field.openEnd] = topo.boundaryLoops[0];
  }
  levelSetExtent(mesh, field.values, 0.1, field.endWidth[0], field.endCenter[0]);
  levelSetExtent(mesh, field.values, 0.9, field.endWidth[1], field.endCenter[1]);
  return Result<TubeField>::success(std::move(field));
}

// x to two significant digits with a plain exponent: 2.3e14, 1e5, 12.
std::string roughly(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2g", x);
  std::string s = buf;
  const size_t e = s.find('e');
  if (e == std::string::npos) return s;
  size_t d = e + 1;
  const std::string sign = s[d] == '-' ? "-" : "";
  if (s[d] == '+' || s[d] == '-') ++d;
  while (d + 1 < s.size() && s[d] == '0') ++d;
  return s.substr(0, e) + "e" + sign + s.substr(d);
}

}  // namespace

Result<TubeField> computeField(const Tube& tube, const Topology& topo, const Operators& ops,
                               const FieldParams& params) {
  Result<TubeField> r = fieldOf(tube, topo, ops, params);
  if (!(ops.needleAspect > 0)) return r;
  // A needle (docs/method.md §2): its operator is that of the tube shortened along itself. Say so, and when even
  // that field fails, say why the tube is hard.
  char faceAspect[16];
  std::snprintf(faceAspect, sizeof faceAspect, "%g", ops.needleFaceAspect);
  const std::string note = "a needle: its faces are " + roughly(ops.needleAspect) +
                           " times longer than wide (area-weighted median); past 1e5 the operator loses the weights "
                           "along them in double rounding, so the field was solved on the tube shortened along "
                           "itself, each face to at most " + faceAspect + " times its width (docs/method.md §2)";
  if (r.ok()) {
    r.value.warnings.push_back("tube " + std::to_string(tube.id) + ": " + note);
  } else if (r.status.code == StatusCode::NoValidField || r.status.code == StatusCode::SolverFailed) {
    r.status.message += " (" + note + ")";
  }
  return r;
}

bool rootIsTie(const TubeField& f) {
  if (f.tubeClass == TubeClass::ClosedTip || f.tubeClass == TubeClass::Ring) return false;
  const double w0 = f.endWidth[0], w1 = f.endWidth[1];
  return std::abs(w0 - w1) <= 0.1 * std::max(w0, w1);
}

namespace {
void reverse(TubeField& f) {
  f.values = (1.0 - f.values.array()).matrix();
  std::swap(f.endWidth[0], f.endWidth[1]);
  std::swap(f.endCenter[0], f.endCenter[1]);
  std::swap(f.endLoop[0], f.endLoop[1]);
  if (f.openEnd >= 0) f.openEnd = 1 - f.openEnd;
  f.flipped = !f.flipped;
}

bool lexicographicLess(const Vec3& a, const Vec3& b) {
  for (int i = 0; i < 3; ++i) {
    if (a[i] != b[i]) return a[i] < b[i];
  }
  return false;
}
}  // namespace

TubeField orientField(TubeField f, const Vec3& tieHint, bool flip) {
  if (f.tubeClass == TubeClass::Ring) {
    // The seam: the level set whose centre is nearest the hint (lowest i on a tie) becomes value 0.
    const size_t K = f.ringLevelCenter.size();
    size_t best = 0;
    for (size_t i = 1; i < K; ++i)
      if ((f.ringLevelCenter[i] - tieHint).squaredNorm() < (f.ringLevelCenter[best] - tieHint).squaredNorm()) best = i;
    const double seam = K ? double(best) / double(K) : 0.0;
    for (Eigen::Index v = 0; v < f.values.size(); ++v) {
      double x = f.values[v] - seam;
      if (x < 0) x += 1;
      if (flip) x = x > 0 ? 1 - x : 0.0;
      f.values[v] = x < 1 ? x : 0.0;
    }
    f.flipped = flip;
    return f;
  }
  // Decide which end (0 or 1) is the root, then make it value 0.
  int root = 0;
  if (f.tubeClass == TubeClass::ClosedTip) {
    root = f.openEnd;
  } else if (!rootIsTie(f)) {
    root = f.endWidth[0] >= f.endWidth[1] ? 0 : 1;
  } else {
    const double d0 = (f.endCenter[0] - tieHint).squaredNorm();
    const double d1 = (f.endCenter[1] - tieHint).squaredNorm();
    const double scale = std::max(d0, d1);
    if (std::abs(d0 - d1) > 1e-12 * scale) {
      root = d0 < d1 ? 0 : 1;
    } else {
      root = lexicographicLess(f.endCenter[1], f.endCenter[0]) ? 1 : 0;
    }
  }
  if (flip) root = 1 - root;
  if (root == 1) reverse(f);
  return f;
}

}  // namespace hairtubes
