// Cleaning, in docs/method.md §1's order: weld; remove repeated consecutive corners (cyclically); drop collapsed faces
// (< 3 distinct vertices or a non-consecutive repeat) and degenerate faces (area < 1e-12 × mean); drop
// unreferenced vertices. Skipping the weld would turn a tapered tip into zero-area faces (§1).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <new>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "hairtubes/chunked.h"
#include "hairtubes/mesh.h"

namespace hairtubes {

namespace {

using Cell = std::array<int64_t, 3>;

// Open-addressing map from a grid cell to the first representative in it (the rest chained through
// `next`). Only looked up, never iterated, so results cannot depend on its layout. A slot holds the top half of
// the cell's 64-bit hash, not the cell: two cells alike in it and in the slot share a chain, which only adds
// candidates (each is tested by distance), and a lookup touches one 8-byte slot (the weld's cost is these cache
// misses: 8-byte slots halve the table).
class CellTable {
 public:
  explicit CellTable(size_t expected) {
    size_t size = 16;
    while (size < 2 * expected) size *= 2;
    slots_.assign(size, Slot{0, kNone});
  }
  static constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
  static uint64_t hash(const Cell& c, uint64_t seed = 0) {
    uint64_t h = seed;
    for (int64_t x : c) {  // splitmix64 finalizer per coordinate: neighbouring cells land far apart
      h += uint64_t(x) + 0x9E3779B97F4A7C15ull;
      h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ull;
      h = (h ^ (h >> 27)) * 0x94D049BB133111EBull;
      h ^= h >> 31;
    }
    return h;
  }
  uint32_t find(uint64_t h) const {
    for (size_t i = size_t(h) & (slots_.size() - 1);; i = (i + 1) & (slots_.size() - 1)) {
      if (slots_[i].head == kNone) return kNone;
      if (slots_[i].tag == tagOf(h)) return slots_[i].head;
    }
  }
  // Asks for h's first slot in cache ahead of its find (the lookups' cost is waiting for their slots).
  void prefetch(uint64_t h) const { __builtin_prefetch(&slots_[size_t(h) & (slots_.size() - 1)]); }
  // Makes v the head of its cell's chain; returns the previous head (kNone if the cell was empty).
  uint32_t push(uint64_t h, uint32_t v) {
    for (size_t i = size_t(h) & (slots_.size() - 1);; i = (i + 1) & (slots_.size() - 1)) {
      if (slots_[i].head == kNone) {
        slots_[i] = Slot{tagOf(h), v};
        return kNone;
      }
      if (slots_[i].tag == tagOf(h)) return std::exchange(slots_[i].head, v);
    }
  }

 private:
  // The hash's top half: with the slot's place (its low bits) about 51 bits of it tell cells apart.
  static uint32_t tagOf(uint64_t h) { return uint32_t(h >> 32); }
  struct Slot {
    uint32_t tag;
    uint32_t head;
  };
  std::vector<Slot> slots_;
};

// x with 3 significant digits ("1e+06", "0.00173").
std::string shortNumber(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

int64_t bitsOf(double x) {
  if (x == 0) x = 0;  // -0 and +0 weld
  int64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

// Cell width as a multiple of 2.02·tol: about half the typical vertex spacing (the lower quartile of the distances
// between consecutive file vertices), so a cell holds about one vertex and most vertices look up one cell, not
// eight (the eight lookups in a table of 2·n cells were the weld's cost: cache misses). Bounded by the extent /
// ∛n so vertices in file order far apart do not pile into few cells. 1 (the plain 2.02·tol grid) when the spacing
// is not much more than the tolerance, or the grid would be so fine that rounding nears the 0.01·tol margin.
double cellScale(const std::vector<Vec3>& p, double tol, double extent) {
  if (!(extent / tol < 1e9) || p.size() < 64) return 1;
  std::vector<double> gaps;
  gaps.reserve(p.size());
  for (size_t i = 1; i < p.size(); ++i)
    if (p[i].allFinite() && p[i - 1].allFinite()) gaps.push_back((p[i] - p[i - 1]).norm());
  if (gaps.size() < 16) return 1;
  std::nth_element(gaps.begin(), gaps.begin() + long(gaps.size() / 4), gaps.end());
  const double spacing = std::min(0.5 * gaps[gaps.size() / 4], extent / std::cbrt(double(p.size())));
  return std::max(1.0, std::floor(spacing / (2.02 * tol)));
}

// file vertex -> representative file vertex. A vertex joins the lowest-index earlier representative within the
// smaller of the two vertices' weld distances (`tol`, or `own[v]` when given: each ≤ tol; 0 welds only exact
// duplicates). Each representative sits in one grid by its distance: the global one, cells h = 2.02·tol·k wide
// (k ≥ 1, cellScale), or, for a distance d below tol, the grid of its binary level 2^l ≤ d < 2^(l+1), cells
// 2.02·2^(l+1) wide, or, for 0, a table of exact positions. A query of radius ρ (≤ the grid's distances, so
// ≤ h/2.02) finds every partner in its cell or, when within 1.01·ρ of a side, the cell on that side: at most 8
// cells per grid, with 0.01·ρ to spare for rounding near cell boundaries. The result is the same for every k and
// layout: the candidates are complete, the lowest index wins. Representatives of one grid are farther apart
// than its smallest distance, so a cell holds a bounded number (no quadratic pile-up of small pieces in a cell).
//
// `firstCopy` (optional) maps a vertex to the first vertex at its bitwise-identical position (pieceWeldDistances'
// position pass). Such a copy is in its first copy's piece, so it has the same distance and the same candidates
// (its first copy or that one's representative is the lowest of them): it takes their representative without a
// lookup, the same answer for a fraction of the work on triangle soup.
std::vector<uint32_t> weld(const std::vector<Vec3>& p, double tol, const std::vector<double>& own = {},
                           const std::vector<uint32_t>& firstCopy = {}) {
  const size_t n = p.size();
  std::vector<uint32_t> rep(n);
  std::iota(rep.begin(), rep.end(), 0u);
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& x : p)
    if (x.allFinite()) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  if (!lo.allFinite()) return rep;  // nothing finite
  // Cell indices must fit comfortably in int64; a distance this small only welds exact duplicates.
  const double extent = (hi - lo).maxCoeff();
  auto gridable = [&](double d) { return d > 0 && !(extent / (2.02 * d) > 1e15); };
  const bool exactOnly = !gridable(tol);
  const double k = exactOnly ? 1 : cellScale(p, tol, extent);
  const double h = 2.02 * tol * k;
  // Levels: kGlobal, kExact, or the binary exponent of a smaller distance.
  constexpr int kGlobal = 4096, kExact = 4097;
  auto levelOf = [&](double d) { return d == tol && !exactOnly ? kGlobal : gridable(d) ? std::ilogb(d) : kExact; };
  auto distanceOf = [&](size_t v) { return own.empty() ? tol : own[v]; };
  std::vector<int> levels;  // those holding a representative, in order of first use
  CellTable table(n);
  std::vector<uint32_t> next(n, CellTable::kNone);
#ifdef __EMSCRIPTEN__
  constexpr size_t kAhead = 0;  // wasm has no prefetch: the key would be computed for nothing
#else
  constexpr size_t kAhead = 16;
#endif
  forChunks(n, [&](size_t i) {
    // The global cell's slot of a vertex kAhead on, so its first find does not wait (the same cell as lookup()'s;
    // a prefetch changes no result either way).
    if (kAhead > 0 && !exactOnly && i + kAhead < n && p[i + kAhead].allFinite()) {
      Cell cell;
      for (int a = 0; a < 3; ++a) cell[a] = int64_t(std::floor((p[i + kAhead][a] - lo[a]) / h));
      table.prefetch(CellTable::hash(cell, uint64_t(kGlobal)));
    }
    if (!p[i].allFinite()) return;  // never welded (§1: their tube is reported)
    if (!firstCopy.empty() && firstCopy[i] != i) {
      rep[i] = rep[firstCopy[i]];
      return;
    }
    const double di = distanceOf(i);
    const int li = levelOf(di);
    const bool exact = li == kExact;
    uint32_t best = CellTable::kNone;
    uint64_t key = 0;
    auto lookup = [&](int level, double cellWidth, double radius, bool keep) {
      if (level == kExact) {
        const uint64_t c = CellTable::hash({bitsOf(p[i].x()), bitsOf(p[i].y()), bitsOf(p[i].z())}, uint64_t(level));
        if (keep) key = c;
        for (uint32_t r = table.find(c); r != CellTable::kNone; r = next[r])
          if (r < best && p[r] == p[i]) best = r;
        return;
      }
      Cell cell;
      int side[3];
      const double edge = exact ? 0 : 1.01 * radius / cellWidth;
      for (int a = 0; a < 3; ++a) {
        const double u = (p[i][a] - lo[a]) / cellWidth;
        cell[a] = int64_t(std::floor(u));
        const double f = u - double(cell[a]);
        side[a] = f < edge ? -1 : f >= 1 - edge ? 1 : 0;
      }
      const uint64_t own0 = CellTable::hash(cell, uint64_t(level));
      if (keep) key = own0;
      for (int m = 0; m < 8; ++m) {
        if (((m & 1) && !side[0]) || ((m & 2) && !side[1]) || ((m & 4) && !side[2])) continue;
        const uint64_t c = m == 0 ? own0
                                  : CellTable::hash({cell[0] + ((m & 1) ? side[0] : 0), cell[1] + ((m & 2) ? side[1] : 0),
                                                     cell[2] + ((m & 4) ? side[2] : 0)},
                                                    uint64_t(level));
        for (uint32_t r = table.find(c); r != CellTable::kNone; r = next[r]) {
          if (r >= best) continue;
          const double d = std::min(di, distanceOf(r));
          if (levelOf(d) == kExact ? p[r] == p[i] : (p[r] - p[i]).norm() <= d) best = r;
        }
      }
    };
    auto cellWidthOf = [&](int level) { return level == kGlobal ? h : 2.02 * std::ldexp(1.0, level + 1); };
    bool keyed = false;
    for (int level : levels) {
      const double radius = level == kGlobal ? di : std::min(di, std::ldexp(1.0, level + 1));
      lookup(level, level == kExact ? 0 : cellWidthOf(level), radius, level == li);
      keyed = keyed || level == li;
    }
    if (best != CellTable::kNone) {
      rep[i] = best;
      return;
    }
    if (!keyed) {  // the first representative of its level: its cell's key (the chain holds no partner)
      levels.push_back(li);
      lookup(li, li == kExact ? 0 : cellWidthOf(li), 0, true);
    }
    next[i] = table.push(key, uint32_t(i));
  });
  return rep;
}

// Area of a polygon, measured from its first corner (less cancellation than the origin-based sum far from
// the origin).
double polygonArea(const std::vector<Vec3>& p, const uint32_t* v, size_t n) {
  Vec3 a = Vec3::Zero();
  for (size_t i = 1; i + 1 < n; ++i) a += (p[v[i]] - p[v[0]]).cross(p[v[i + 1]] - p[v[0]]);
  return 0.5 * a.norm();
}

// A piece's weld distance is at most this fraction of its thickness (area / bounding-box diagonal: 2πr for a
// tube, the width for a card), so a piece thinner than the global distance does not weld into a line (§1). Small
// enough that no ordinary piece comes near it: its vertices are farther apart than 1/1000 of its thickness.
constexpr double kThicknessFraction = 1e-3;

// Per file vertex, the weld distance of its piece: min(global, kThicknessFraction × thickness); the global distance for
// a vertex in no face. Pieces are the faces connected by shared vertex indices before the weld and, when one of
// those is thin, also through bitwise-identical positions (a triangle soup, STL, has every face its own piece: by
// indices alone its faces are thin, and float noise between its copies of a vertex would not weld). Empty when no
// piece is that thin, the common case: joining pieces never makes one thinner than the thinnest it joins (the
// areas add, the box diagonals at most add), so the position pass is only needed then.
// `firstCopy` gets the position pass's map (a vertex in a face to the first such vertex at its exact position)
// when it ran, for weld().
std::vector<double> pieceWeldDistances(const PolyMesh& in, double global, std::vector<uint32_t>& firstCopy) {
  const size_t nv = in.vertexCount(), nf = in.faceCount();
  std::vector<uint32_t> parent(nv);
  std::iota(parent.begin(), parent.end(), 0u);
  auto root = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto join = [&](uint32_t a, uint32_t b) {
    a = root(a), b = root(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  forChunks(nf, [&](size_t f) {
    // `a` stays the root of the face's set as it grows (a stale root would be re-parented and lose a union).
    uint32_t a = root(in.faceVerts[in.faceStart[f]]);
    for (uint32_t c = in.faceStart[f] + 1; c < in.faceStart[f + 1]; ++c) {
      const uint32_t b = root(in.faceVerts[c]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b), a = std::min(a, b);
    }
  });
  // Pieces numbered in order of first face; the area of their finite faces and the box of their finite vertices;
  // a piece's cap, and whether any is below the global distance.
  constexpr uint32_t kNoPiece = std::numeric_limits<uint32_t>::max();
  std::vector<uint32_t> piece;
  std::vector<double> cap;
  auto measure = [&]() {
    piece.assign(nv, kNoPiece);
    std::vector<double> area;
    forChunks(nf, [&](size_t f) {
      const uint32_t r = root(in.faceVerts[in.faceStart[f]]);
      if (piece[r] == kNoPiece) piece[r] = uint32_t(area.size()), area.push_back(0);
      const uint32_t* v = in.faceVerts.data() + in.faceStart[f];
      const size_t n = in.faceSize(f);
      bool finite = true;
      for (size_t i = 0; i < n; ++i) finite = finite && in.positions[v[i]].allFinite();
      if (finite) area[piece[r]] += polygonArea(in.positions, v, n);
    });
    const Vec3 infinite = Vec3::Constant(std::numeric_limits<double>::infinity());
    std::vector<Vec3> lo(area.size(), infinite), hi(area.size(), -infinite);
    forChunks(nv, [&](size_t v) {
      const uint32_t k = piece[root(uint32_t(v))];
      piece[v] = k;  // from here on: the vertex's piece
      if (k == kNoPiece || !in.positions[v].allFinite()) return;
      lo[k] = lo[k].cwiseMin(in.positions[v]);
      hi[k] = hi[k].cwiseMax(in.positions[v]);
    });
    cap.assign(area.size(), global);
    bool capped = false;
    for (size_t k = 0; k < area.size(); ++k) {
      const double diagonal = (hi[k] - lo[k]).allFinite() ? (hi[k] - lo[k]).norm() : 0;
      const double thin = diagonal > 0 ? kThicknessFraction * area[k] / diagonal : 0;
      if (thin < global) cap[k] = thin, capped = true;
    }
    return capped;
  };
  if (!measure()) return {};
  // Join the pieces through bitwise-identical positions (−0 = +0; non-finite ones join nothing), then measure again.
  {
    // Open addressing on the first vertex at each position (4 bytes a slot, at most half full: this pass is all
    // cache misses, so its bytes are its cost).
    size_t size = 16;
    while (size < 2 * nv) size *= 2;
    std::vector<uint32_t> slots(size, CellTable::kNone);
    bool joined = false;
    firstCopy.resize(nv);
    std::iota(firstCopy.begin(), firstCopy.end(), 0u);
    forChunks(nv, [&](size_t v) {
      const Vec3& p = in.positions[v];
      if (piece[v] == kNoPiece || !p.allFinite()) return;  // a vertex in no face keeps the global distance
      const uint64_t h = CellTable::hash({bitsOf(p.x()), bitsOf(p.y()), bitsOf(p.z())});
      for (size_t i = size_t(h) & (size - 1);; i = (i + 1) & (size - 1)) {
        const uint32_t r = slots[i];
        if (r == CellTable::kNone) {
          slots[i] = uint32_t(v);
          return;
        }
        if (in.positions[r] == p) {
          joined = joined || root(r) != root(uint32_t(v));
          join(r, uint32_t(v));
          firstCopy[v] = r;
          return;
        }
      }
    });
    if (joined && !measure()) return {};
  }
  std::vector<double> out(nv, global);
  for (size_t v = 0; v < nv; ++v)
    if (piece[v] != kNoPiece) out[v] = cap[piece[v]];
  return out;
}

Status validateInput(const PolyMesh& m) {
  auto bad = [](std::string msg) { return Status::error(StatusCode::InvalidArgument, msg); };
  if (m.faceStart.empty() || m.faceStart[0] != 0 || m.faceStart.back() != m.faceVerts.size())
    return bad("mesh face offsets are inconsistent");
  for (size_t f = 0; f + 1 < m.faceStart.size(); ++f)
    if (m.faceStart[f + 1] < m.faceStart[f]) return bad("mesh face offsets decrease at face " + std::to_string(f));
  for (size_t c = 0; c < m.faceVerts.size(); ++c)
    if (m.faceVerts[c] >= m.positions.size())
      return bad("corner " + std::to_string(c) + ": vertex " + std::to_string(m.faceVerts[c]) + " out of range (" +
                 std::to_string(m.positions.size()) + " vertices)");
  if (!m.cornerUV.empty() && m.cornerUV.size() != m.faceVerts.size()) return bad("cornerUV size differs from corners");
  if (!m.vertexColor.empty() && m.vertexColor.size() != m.positions.size()) return bad("vertexColor size differs from vertices");
  return Status::success();
}

Result<CleanMesh> clean(const PolyMesh& in, double weldTolerance) {
  using R = Result<CleanMesh>;
  if (!(weldTolerance >= 0) || !std::isfinite(weldTolerance))
    return R::failure(Status::error(StatusCode::InvalidArgument, "weld tolerance must be finite and ≥ 0"));
  if (Status s = validateInput(in); !s.ok()) return R::failure(s);

  CleanMesh out;
  CleanReport& rep = out.report;
  rep.inputVertices = in.vertexCount();
  rep.inputFaces = in.faceCount();
  const bool hasUV = !in.cornerUV.empty();

  // 1. Weld.
  const double weldDistance = weldTolerance * boundingBoxDiagonal(in);
  std::vector<uint32_t> firstCopy;
  const std::vector<double> own = pieceWeldDistances(in, weldDistance, firstCopy);
  const std::vector<uint32_t> toRep = weld(in.positions, weldDistance, own, firstCopy);
  for (size_t v = 0; v < toRep.size(); ++v) rep.weldedVertices += toRep[v] != v;

  // 2–3. Remove repeated consecutive corners cyclically; drop collapsed faces. Faces hold file indices of
  // representatives for now, written straight into `verts` and cut back when dropped.
  std::vector<uint32_t> start{0}, verts, fileFace;
  std::vector<Vec2> uv;
  std::vector<uint32_t> sorted;
  start.reserve(in.faceCount() + 1);
  fileFace.reserve(in.faceCount());
  verts.reserve(in.faceVerts.size());
  if (hasUV) uv.reserve(in.faceVerts.size());
  forChunks(in.faceCount(), [&](size_t f) {
    const size_t first = verts.size();
    for (uint32_t c = in.faceStart[f]; c < in.faceStart[f + 1]; ++c) {
      const uint32_t v = toRep[in.faceVerts[c]];
      if (verts.size() > first && verts.back() == v) continue;
      verts.push_back(v);
      if (hasUV) uv.push_back(in.cornerUV[c]);
    }
    while (verts.size() - first > 1 && verts.back() == verts[first]) {
      verts.pop_back();
      if (hasUV) uv.pop_back();
    }
    const size_t n = verts.size() - first;
    rep.repeatedCornersRemoved += in.faceSize(f) - n;
    bool repeat = false;
    if (n <= 16) {  // a small face by pairs, without the sort
      for (size_t i = first; i < verts.size() && !repeat; ++i)
        for (size_t j = i + 1; j < verts.size(); ++j)
          if (verts[i] == verts[j]) {
            repeat = true;
            break;
          }
    } else {
      sorted.assign(verts.begin() + long(first), verts.end());
      std::sort(sorted.begin(), sorted.end());
      repeat = std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end();
    }
    if (n < 3 || repeat) {
      ++rep.collapsedFacesDropped;
      verts.resize(first);
      if (hasUV) uv.resize(first);
      return;
    }
    start.push_back(uint32_t(verts.size()));
    fileFace.push_back(uint32_t(f));
  });

  // 3b. Degenerate faces: area < 1e-12 × mean area of the finite faces. Faces touching a non-finite vertex
  // are kept so splitTubes can flag their tube.
  const size_t nf = fileFace.size();
  std::vector<double> area(nf, 0.0);
  std::vector<uint8_t> finiteFace(nf, 1);
  double sum = 0;
  size_t finiteCount = 0;
  forChunks(nf, [&](size_t f) {
    for (uint32_t c = start[f]; c < start[f + 1]; ++c)
      if (!in.positions[verts[c]].allFinite()) finiteFace[f] = 0;
    if (!finiteFace[f]) return;
    area[f] = polygonArea(in.positions, verts.data() + start[f], start[f + 1] - start[f]);
    sum += area[f];
    ++finiteCount;
  });
  const double threshold = finiteCount > 0 ? 1e-12 * (sum / double(finiteCount)) : 0.0;

  PolyMesh& m = out.mesh;
  m.warnings = in.warnings;
  std::vector<uint8_t> used(in.vertexCount(), 0);
  m.faceVerts.reserve(verts.size());
  if (hasUV) m.cornerUV.reserve(verts.size());
  m.faceStart.reserve(nf + 1);
  out.cleanFaceToFile.reserve(nf);
  forChunks(nf, [&](size_t f) {
    if (finiteFace[f] && (area[f] < threshold || area[f] == 0)) {
      ++rep.degenerateFacesDropped;
      return;
    }
    for (uint32_t c = start[f]; c < start[f + 1]; ++c) {
      m.faceVerts.push_back(verts[c]);
      used[verts[c]] = 1;
      if (hasUV) m.cornerUV.push_back(uv[c]);
    }
    m.faceStart.push_back(uint32_t(m.faceVerts.size()));
    out.cleanFaceToFile.push_back(fileFace[f]);
  });

  // 4. Drop unreferenced vertices; clean vertices keep file order (each is its lowest file index).
  out.fileToClean.assign(in.vertexCount(), -1);
  std::vector<int32_t> repToClean(in.vertexCount(), -1);
  size_t representatives = 0, kept = 0;
  for (size_t v = 0; v < in.vertexCount(); ++v) kept += toRep[v] == v && used[v];
  out.cleanToFile.reserve(kept);
  m.positions.reserve(kept);
  out.nonFinite.reserve(kept);
  if (!in.vertexColor.empty()) m.vertexColor.reserve(kept);
  forChunks(in.vertexCount(), [&](size_t v) {
    if (toRep[v] != v) return;
    ++representatives;
    if (!used[v]) return;
    repToClean[v] = int32_t(m.positions.size());
    out.cleanToFile.push_back(uint32_t(v));
    m.positions.push_back(in.positions[v]);
    if (!in.vertexColor.empty()) m.vertexColor.push_back(in.vertexColor[v]);  // colours follow the representative
    const bool finite = in.positions[v].allFinite();
    out.nonFinite.push_back(finite ? 0 : 1);
    if (!finite) ++rep.nonFiniteVertices;
  });
  rep.unreferencedVerticesDropped = representatives - m.positions.size();
  forChunks(in.vertexCount(), [&](size_t v) { out.fileToClean[v] = repToClean[toRep[v]]; });
  forChunks(m.faceVerts.size(), [&](size_t c) { m.faceVerts[c] = uint32_t(repToClean[m.faceVerts[c]]); });

  if (m.faceCount() == 0)
    return R::failure(Status::error(
        StatusCode::EmptyMesh, "no faces left after cleaning (" + std::to_string(rep.inputFaces) + " input faces, " +
                                   std::to_string(rep.collapsedFacesDropped) + " collapsed, " +
                                   std::to_string(rep.degenerateFacesDropped) + " degenerate)" +
                                   // A tube thinner than the weld distance welds into a line: say so.
                                   (rep.collapsedFacesDropped > 0 && rep.weldedVertices > 0
                                        ? "; the weld merged " + std::to_string(rep.weldedVertices) +
                                              " vertices within " + shortNumber(weldDistance) +
                                              " (1e-6 of the bounding-box diagonal) of another"
                                        : std::string())));
  return R::success(std::move(out));
}

}  // namespace

Result<CleanMesh> cleanMesh(const PolyMesh& input, double weldTolerance) {
  try {
    return clean(input, weldTolerance);
  } catch (const std::bad_alloc&) {
    return Result<CleanMesh>::failure(Status::error(StatusCode::Internal, "out of memory cleaning the mesh"));
  } catch (...) {
    return Result<CleanMesh>::failure(Status::error(StatusCode::Internal, "unexpected exception cleaning the mesh"));
  }
}

}  // namespace hairtubes
