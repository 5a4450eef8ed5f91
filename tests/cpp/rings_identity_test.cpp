// The rings stage is sped up without changing a bit of its output (issue 11): buildRings on open, domed, capped,
// noisy, card and ring tubes with several parameter sets, every output hashed (rings, surface points, arcs,
// medial axis, traced isolines, diagnostics, warnings, errors), against the hash the code gave before the
// speed-ups (commit ea88861). Also bestCyclicShift against its exhaustive search, and the building blocks'
// own results.
#include <gtest/gtest.h>

#include <cstring>

#include "hairtubes/rings.h"
#include "hairtubes/rng.h"
#include "tubegen.h"

using namespace hairtubes;

namespace {

struct Fnv {
  uint32_t h = 2166136261u;
  void bytes(const void* p, size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 16777619u;
  }
  template <class T> void add(const T& x) { bytes(&x, sizeof x); }
  void add(const std::string& s) { add(s.size()); bytes(s.data(), s.size()); }
  void add(const Vec3& p) { add(p[0]); add(p[1]); add(p[2]); }
  void add(const SurfacePoint& w) { add(w.face); add(w.corner); add(w.b1); add(w.b2); }
  template <class T> void all(const std::vector<T>& v) {
    add(v.size());
    for (const T& x : v) add(x);
  }
};

void hashRings(Fnv& h, const Result<RingSet>& r) {
  h.add(int(r.status.code));
  h.add(r.status.message);
  if (!r.ok()) return;
  const RingSet& s = r.value;
  h.add(s.periodic);
  h.add(s.rings.size());
  for (const Ring& g : s.rings) {
    h.add(g.value);
    h.add(g.flat);
    h.add(g.pole);
    h.add(g.interpolated);
    h.all(g.points);
    h.all(g.where);
    h.add(g.centroid);
    h.all(g.arc);
    h.all(g.arcWhere);
  }
  h.all(s.medialAxis);
  h.add(s.tracedIsolines.size());
  for (const Isoline& l : s.tracedIsolines) {
    h.add(l.value);
    h.add(l.closed);
    h.all(l.points);
    h.all(l.where);
  }
  h.all(s.tracedKept);
  h.add(s.diagnostics.spacingCV);
  h.add(s.diagnostics.maxTwistDegrees);
  h.add(s.diagnostics.seamResidualSamples);
  h.add(s.diagnostics.droppedOpenIsolines);
  h.add(s.diagnostics.interpolatedRings);
  h.all(s.warnings);
}

std::vector<uint32_t> ringLoop(const tubegen::TubeSpec& s, int k) {
  std::vector<uint32_t> loop;
  for (int i = 0; i < s.around; ++i) loop.push_back(uint32_t(k * s.around + i));
  return loop;
}

// Ring fraction along the tube plus seeded noise (up to `noise` ring spacings), the boundary loops as end
// loops; `waves`: the Fiedler-like ±0.05 ripple near the ends that turns the end level sets into open arcs.
TubeField tubeField(const PolyMesh& m, const tubegen::TubeSpec& s, double noise, bool waves, uint64_t seed) {
  Rng rng(seed);
  TubeField f;
  f.tubeClass = TubeClass::OpenBoth;
  f.values = Eigen::VectorXd::Ones(Eigen::Index(m.vertexCount()));
  for (int k = 0; k < s.along; ++k)
    for (int i = 0; i < s.around; ++i) {
      const double u = double(k) / (s.along - 1);
      double v = u;
      if (k > 0 && k + 1 < s.along) v += noise * rng.uniform(-1, 1) / (s.along - 1);
      if (waves) v += 0.05 * std::max(0.0, 1 - std::min(u, 1 - u) / 0.08) * (i % 4 < 2 ? 1 : -1);
      f.values[k * s.around + i] = v;
    }
  f.endLoop[0] = ringLoop(s, 0);
  f.endLoop[1] = ringLoop(s, s.along - 1);
  return f;
}

std::vector<RingParams> paramSets() {
  std::vector<RingParams> ps(6);
  ps[1].isolines = 31;
  ps[2].autoIsolines = true;
  ps[3].spacing = Spacing::Isovalue;
  ps[4].isolines = 7;
  ps[4].pointsPerRing = 5;
  ps[5].isolines = 90;
  ps[5].denseValues = 150;
  ps[5].pointsPerRing = 33;
  return ps;
}

// The hash of every case's output; `ok`, `runs`: how many of the cases built rings, of how many.
uint32_t ringsHash(int& ok, int& runs) {
  Fnv h;
  const std::vector<RingParams> params = paramSets();
  auto run = [&](const PolyMesh& m, const TubeField& f) {
    for (const RingParams& p : params) {
      const Result<RingSet> r = buildRings(m, f, p);
      hashRings(h, r);
      ok += r.ok() ? 1 : 0;
      ++runs;
    }
  };
  // Open tubes of every face kind, bent, twisted, tapered, uneven; clean and noisy fields, ripples at the ends.
  int seed = 1;
  for (tubegen::Faces faces : {tubegen::Faces::Quads, tubegen::Faces::Triangles, tubegen::Faces::Mixed,
                               tubegen::Faces::NGons}) {
    tubegen::TubeSpec s;
    s.around = 16;
    s.along = 48;
    s.faces = faces;
    s.bend = 0.4 * int(faces);
    s.twist = 0.5;
    s.tipRadius = 0.15;
    s.uneven = faces == tubegen::Faces::Mixed;
    s.phase = 0.3;
    s.flipWinding = faces == tubegen::Faces::Triangles;
    const PolyMesh m = tubegen::makeTube(s);
    for (double noise : {0.0, 0.4, 1.5}) run(m, tubeField(m, s, noise, false, uint64_t(seed++)));
    run(m, tubeField(m, s, 0.2, true, uint64_t(seed++)));
  }
  // A ringlet: the turning decides N auto.
  tubegen::TubeSpec ringlet;
  ringlet.ringletTurns = 3;
  ringlet.ringletRadius = 0.4;
  ringlet.length = 8;
  ringlet.radius = 0.1;
  ringlet.around = 10;
  ringlet.along = 200;
  const PolyMesh rm = tubegen::makeTube(ringlet);
  run(rm, tubeField(rm, ringlet, 0.3, false, 99));
  // A domed tip: the last ring is a pole.
  tubegen::TubeSpec dome;
  dome.along = 30;
  dome.tipCap = tubegen::Cap::Dome;
  const PolyMesh dm = tubegen::makeTube(dome);
  TubeField df;
  df.tubeClass = TubeClass::ClosedTip;
  df.openEnd = 0;
  df.values.resize(Eigen::Index(dm.vertexCount()));
  for (size_t v = 0; v < dm.vertexCount(); ++v) df.values[Eigen::Index(v)] = dm.positions[v].z() / (dome.length + dome.radius);
  df.endLoop[0] = ringLoop(dome, 0);
  run(dm, df);
  // Both ends closed (fan caps): poles at both ends.
  tubegen::TubeSpec capped;
  capped.along = 24;
  capped.rootCap = capped.tipCap = tubegen::Cap::Fan;
  capped.bend = 1;
  const PolyMesh cm = tubegen::makeTube(capped);
  TubeField cf;
  cf.tubeClass = TubeClass::Closed;
  cf.values.resize(Eigen::Index(cm.vertexCount()));
  for (size_t v = 0; v < cm.vertexCount(); ++v)
    cf.values[Eigen::Index(v)] = v < size_t(capped.along * capped.around) ? double(v / size_t(capped.around)) / (capped.along - 1)
                                                                          : (cm.positions[v].z() > 0.5 ? 1.0 : 0.0);
  run(cm, cf);
  // Cards: row fraction, plain and with jittered rows (open arcs, flat rings).
  for (int variant = 0; variant < 2; ++variant) {
    const PolyMesh m = tubegen::makeCard(0.5, 3.0, 6, 30, 0.7);
    Rng rng(7 + uint64_t(variant));
    TubeField f;
    f.tubeClass = TubeClass::Card;
    f.values.resize(Eigen::Index(m.vertexCount()));
    for (size_t v = 0; v < m.vertexCount(); ++v)
      f.values[Eigen::Index(v)] = (double(v / 7) + (variant && v >= 7 && v / 7 < 30 ? 0.4 * rng.uniform(-1, 1) : 0)) / 30.0;
    run(m, f);
  }
  // Ring tubes (periodic θ = ring index / along): a torus, and one whose θ is noisy.
  for (int variant = 0; variant < 2; ++variant) {
    const int around = 12, along = 40;
    const PolyMesh m = tubegen::makeTorus(1.5, 0.4, around, along);
    Rng rng(11 + uint64_t(variant));
    TubeField f;
    f.tubeClass = TubeClass::Ring;
    f.values.resize(Eigen::Index(m.vertexCount()));
    for (size_t v = 0; v < m.vertexCount(); ++v) {
      double t = (double(v / size_t(around)) + (variant ? 0.3 * rng.uniform(-1, 1) : 0)) / along;
      f.values[Eigen::Index(v)] = t - std::floor(t);
    }
    run(m, f);
  }
  return h.h;
}

// The exhaustive search bestCyclicShift stands for (its code before the early exit and the modulo-free indexing).
double referenceShift(const std::vector<Vec3>& prev, const std::vector<Vec3>& next) {
  const size_t n = prev.size();
  if (n == 0 || next.size() != n) return 0;
  size_t best = 0;
  double bestCost = 0;
  for (size_t s = 0; s < n; ++s) {
    double c = 0;
    for (size_t i = 0; i < n; ++i) c += (next[(i + s) % n] - prev[i]).squaredNorm();
    if (s == 0 || c < bestCost) { best = s; bestCost = c; }
  }
  double shift = double(best);
  double shiftCost = bestCost;
  for (size_t b : {(best + n - 1) % n, best}) {
    double dd = 0, de = 0, ee = 0;
    for (size_t i = 0; i < n; ++i) {
      const Vec3 a = next[(i + b) % n], e = next[(i + b + 1) % n] - a, d = a - prev[i];
      dd += d.squaredNorm();
      de += d.dot(e);
      ee += e.squaredNorm();
    }
    if (!(ee > 0)) continue;
    const double u = std::min(1.0, std::max(0.0, -de / ee));
    const double c = dd + 2 * u * de + u * u * ee;
    if (c < shiftCost) { shiftCost = c; shift = double(b) + u; }
  }
  if (shift >= double(n)) shift -= double(n);
  return shift;
}

}  // namespace

TEST(RingsIdentity, BuildRingsGivesTheRingsOfBeforeTheSpeedUps) {
  int ok = 0, runs = 0;
  EXPECT_EQ(ringsHash(ok, runs), 0x93f49c84u);  // ea88861
  EXPECT_EQ(runs, 138);
  EXPECT_EQ(ok, 114);  // the other 24 are errors (noisy fields), hashed as well
}

TEST(RingsIdentity, BestCyclicShiftEqualsItsExhaustiveSearchBitForBit) {
  Rng rng(5);
  for (int trial = 0; trial < 3000; ++trial) {
    const size_t n = 1 + size_t(rng.next() % 40);
    std::vector<Vec3> prev(n), next(n);
    const int kind = trial % 4;
    const size_t offset = size_t(rng.next() % n);
    for (size_t i = 0; i < n; ++i) {
      prev[i] = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
      if (kind == 3) prev[i] = Vec3(double(i % 3), 0, 0);  // repeating: many shifts cost the same
    }
    for (size_t i = 0; i < n; ++i) {
      const Vec3& p = prev[(i + n - offset) % n];
      switch (kind) {
        case 0: next[i] = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)); break;  // unrelated
        case 1: next[i] = p + 0.01 * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)); break;
        default: next[i] = p; break;  // an exact shift (cost 0 reached: every later shift stops at once)
      }
    }
    const double want = referenceShift(prev, next), got = bestCyclicShift(prev, next);
    ASSERT_EQ(std::memcmp(&want, &got, sizeof want), 0) << "trial " << trial << ": " << want << " vs " << got;
  }
}
