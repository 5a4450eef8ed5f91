// The fixture generator: counts, geometry, topology (Euler characteristic, orientation) and serializers.
#include "tubegen.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

using namespace tubegen;
using hairtubes::Vec2;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Undirected edge → (faces using it as a→b with a<b, faces using it as b→a).
std::map<std::pair<uint32_t, uint32_t>, std::pair<int, int>> edgeUse(const PolyMesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, std::pair<int, int>> e;
  for (size_t f = 0; f < m.faceCount(); ++f) {
    const uint32_t* v = m.face(f);
    const size_t n = m.faceSize(f);
    for (size_t i = 0; i < n; ++i) {
      const uint32_t a = v[i], b = v[(i + 1) % n];
      if (a < b) ++e[{a, b}].first;
      else ++e[{b, a}].second;
    }
  }
  return e;
}

int euler(const PolyMesh& m) { return int(m.vertexCount()) - int(edgeUse(m).size()) + int(m.faceCount()); }

// Every edge has ≤ 2 faces; every interior edge is traversed once each way.
bool consistentlyOriented(const PolyMesh& m) {
  for (const auto& [edge, use] : edgeUse(m))
    if (use.first > 1 || use.second > 1) return false;
  return true;
}

size_t boundaryLoops(const PolyMesh& m) {
  // Boundary edges form disjoint cycles on our manifold generators: count connected components of them.
  std::map<uint32_t, uint32_t> parent;
  std::function<uint32_t(uint32_t)> find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& [edge, use] : edgeUse(m))
    if (use.first + use.second == 1) {
      for (uint32_t v : {edge.first, edge.second})
        if (!parent.count(v)) parent[v] = v;
      parent[find(edge.first)] = find(edge.second);
    }
  std::set<uint32_t> roots;
  for (auto& [v, p] : parent) roots.insert(find(v));
  return roots.size();
}

// Connected components by shared vertices; returns vertex count per component.
std::vector<size_t> componentSizes(const PolyMesh& m) {
  std::vector<uint32_t> parent(m.vertexCount());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (size_t f = 0; f < m.faceCount(); ++f)
    for (size_t i = 1; i < m.faceSize(f); ++i) parent[find(m.face(f)[i])] = find(m.face(f)[0]);
  std::map<uint32_t, size_t> sizes;
  for (uint32_t v = 0; v < m.vertexCount(); ++v) ++sizes[find(v)];
  std::vector<size_t> out;
  for (auto& [r, n] : sizes) out.push_back(n);
  return out;
}

// Signed volume ⅓ Σ c_f · a_f (exact for planar faces; positive when faces point outward).
double volume(const PolyMesh& m) {
  double v = 0;
  for (size_t f = 0; f < m.faceCount(); ++f) v += faceCenter(m, f).dot(faceVectorArea(m, f));
  return v / 3;
}

size_t countLines(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  std::string line;
  size_t n = 0;
  while (std::getline(in, line))
    if (line.compare(0, prefix.size(), prefix) == 0) ++n;
  return n;
}

// Minimal OBJ reading for the checks here (v and f only, v/vt form).
PolyMesh parseObj(const std::string& text) {
  PolyMesh m;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      std::string x, y, z;
      ls >> x >> y >> z;
      m.positions.emplace_back(std::strtod(x.c_str(), nullptr), std::strtod(y.c_str(), nullptr),
                               std::strtod(z.c_str(), nullptr));
    } else if (tag == "f") {
      std::vector<uint32_t> f;
      std::string c;
      while (ls >> c) f.push_back(uint32_t(std::strtoul(c.c_str(), nullptr, 10) - 1));
      m.addFace(f);
    }
  }
  return m;
}

TubeSpec variant(int i) {
  TubeSpec s;
  s.around = 10 + i;
  s.along = 12 + 3 * i;
  s.bend = 0.3 * i;
  s.twist = 0.5 * i;
  s.flatten = 1.0 - 0.1 * i;
  s.tipRadius = 0.1 + 0.02 * i;
  s.uneven = i % 2 == 1;
  s.phase = 0.2 * i;
  s.direction = Vec3(0.1 * i, 1, 0.3);
  s.origin = Vec3(i, -i, 0.5 * i);
  return s;
}

}  // namespace

TEST(TubeGen, OpenTubeCounts) {
  for (Faces faces : {Faces::Quads, Faces::Triangles, Faces::Mixed, Faces::NGons}) {
    for (int around : {7, 8}) {
      TubeSpec s;
      s.around = around;
      s.along = 10;
      s.faces = faces;
      const PolyMesh m = makeTube(s);
      EXPECT_EQ(m.vertexCount(), size_t(around * 10));
      EXPECT_EQ(m.cornerUV.size(), m.faceVerts.size());
      EXPECT_TRUE(m.vertexColor.empty());
      std::map<size_t, size_t> sizes;
      for (size_t f = 0; f < m.faceCount(); ++f) ++sizes[m.faceSize(f)];
      const size_t cells = size_t(around) * 9;
      switch (faces) {
        case Faces::Quads: EXPECT_EQ(sizes, (std::map<size_t, size_t>{{4, cells}})); break;
        case Faces::Triangles: EXPECT_EQ(sizes, (std::map<size_t, size_t>{{3, 2 * cells}})); break;
        case Faces::Mixed:
          EXPECT_GT(sizes[3], 0u);
          EXPECT_GT(sizes[4], 0u);
          EXPECT_EQ(sizes[3] / 2 + sizes[4], cells);
          break;
        case Faces::NGons:
          EXPECT_EQ(sizes[6], size_t(around / 2) * 9);
          EXPECT_EQ(sizes[4], size_t(around % 2) * 9);
          break;
      }
      EXPECT_EQ(euler(m), 0);
      EXPECT_TRUE(consistentlyOriented(m));
      EXPECT_EQ(boundaryLoops(m), 2u);
    }
  }
}

TEST(TubeGen, DefaultTubeIs24By96) {
  const PolyMesh m = makeTube(TubeSpec());
  EXPECT_EQ(m.vertexCount(), 2304u);
  EXPECT_EQ(m.faceCount(), 24u * 95u);
  // Per-corner UVs: u = i/around, v = k/(along−1); the seam corner has u = 1.
  EXPECT_EQ(m.cornerUV[0], Vec2(0, 0));
  EXPECT_EQ(m.cornerUV[2], Vec2(1.0 / 24, 1.0 / 95));
  const size_t seam = 23 * 4;
  EXPECT_EQ(m.cornerUV[seam + 1], Vec2(1, 0));
}

TEST(TubeGen, CapCounts) {
  const int a = 12, l = 8;
  auto capped = [&](Cap root, Cap tip) {
    TubeSpec s;
    s.around = a;
    s.along = l;
    s.rootCap = root;
    s.tipCap = tip;
    s.tipRadius = 0.2;
    return makeTube(s);
  };
  const size_t V = a * l, F = a * (l - 1);
  PolyMesh fan = capped(Cap::Open, Cap::Fan);
  EXPECT_EQ(fan.vertexCount(), V + 1);
  EXPECT_EQ(fan.faceCount(), F + a);
  EXPECT_EQ(euler(fan), 1);
  EXPECT_EQ(boundaryLoops(fan), 1u);
  PolyMesh ngon = capped(Cap::Open, Cap::NGon);
  EXPECT_EQ(ngon.vertexCount(), V);
  EXPECT_EQ(ngon.faceCount(), F + 1);
  EXPECT_EQ(ngon.faceSize(F), size_t(a));
  EXPECT_EQ(euler(ngon), 1);
  PolyMesh dome = capped(Cap::Open, Cap::Dome);
  EXPECT_EQ(dome.vertexCount(), V + kDomeRings * a + 1);
  EXPECT_EQ(dome.faceCount(), F + kDomeRings * a + a);
  EXPECT_EQ(euler(dome), 1);
  PolyMesh point = capped(Cap::Open, Cap::Point);
  EXPECT_EQ(point.vertexCount(), V);
  EXPECT_EQ(point.faceCount(), F);
  for (int i = 1; i < a; ++i) EXPECT_EQ(point.positions[V - a + i], point.positions[V - a]);  // bit-identical
  EXPECT_NE(point.positions[V - 2 * a], point.positions[V - 2 * a + 1]);
  PolyMesh sep = capped(Cap::Open, Cap::Separate);
  EXPECT_EQ(sep.vertexCount(), V + a);
  EXPECT_EQ(sep.faceCount(), F + 1);
  for (int i = 0; i < a; ++i) {
    EXPECT_EQ(sep.positions[V + i], sep.positions[V - a + i]);
    EXPECT_EQ(sep.face(F)[0] >= V, true);
  }
  EXPECT_EQ(componentSizes(sep).size(), 2u);  // not welded: a separate piece until cleaning
  for (const PolyMesh* m : {&fan, &ngon, &dome, &point, &sep}) {
    EXPECT_EQ(m->cornerUV.size(), m->faceVerts.size());
    EXPECT_TRUE(consistentlyOriented(*m));
  }
}

TEST(TubeGen, DoublyCappedIsASphere) {
  for (Cap cap : {Cap::Fan, Cap::NGon, Cap::Dome}) {
    for (Faces faces : {Faces::Quads, Faces::Triangles, Faces::NGons}) {
      TubeSpec s;
      s.around = 16;
      s.along = 20;
      s.rootCap = s.tipCap = cap;
      s.faces = faces;
      const PolyMesh m = makeTube(s);
      EXPECT_EQ(euler(m), 2);
      EXPECT_EQ(boundaryLoops(m), 0u);
      EXPECT_TRUE(consistentlyOriented(m));
      // Outward orientation: positive enclosed volume. With planar faces (not the hexagons) it is the
      // 16-gon prism's, plus roughly two hemispheres for the domes.
      const double polygon = 8 * 0.3 * 0.3 * std::sin(2 * kPi / 16);
      if (faces != Faces::NGons && cap != Cap::Dome) {
        EXPECT_NEAR(volume(m), polygon * 4.0, 1e-12);
      } else {
        const double expect = polygon * 4.0 + (cap == Cap::Dome ? 4.0 / 3.0 * kPi * 0.027 : 0.0);
        EXPECT_NEAR(volume(m), expect, 0.1 * expect);
      }
      s.flipWinding = true;
      EXPECT_LT(volume(makeTube(s)), 0);
    }
  }
}

TEST(TubeGen, OutwardAndFlippedNormals) {
  TubeSpec s;
  s.around = 12;
  s.along = 6;
  for (bool flip : {false, true}) {
    s.flipWinding = flip;
    const PolyMesh m = makeTube(s);
    for (size_t f = 0; f < m.faceCount(); ++f) {
      const Vec3 c = faceCenter(m, f);
      const double d = faceVectorArea(m, f).dot(Vec3(c.x(), c.y(), 0));
      EXPECT_EQ(d > 0, !flip) << f;
    }
  }
}

TEST(TubeGen, VariantsAreOrientedOpenTubes) {
  for (int i = 0; i < 6; ++i) {
    TubeSpec s = variant(i);
    s.faces = static_cast<Faces>(i % 4);
    s.flipWinding = i % 2 == 0;
    const PolyMesh m = makeTube(s);
    EXPECT_EQ(euler(m), 0) << i;
    EXPECT_TRUE(consistentlyOriented(m)) << i;
    for (const Vec3& p : m.positions) EXPECT_TRUE(p.allFinite());
    // The root ring is centred on the origin.
    Vec3 c = Vec3::Zero();
    for (int k = 0; k < s.around; ++k) c += m.positions[k];
    EXPECT_NEAR((c / s.around - s.origin).norm(), 0, 1e-12);
  }
}

TEST(TubeGen, BendTaperAndLength) {
  TubeSpec s;
  s.around = 8;
  s.along = 33;
  s.bend = kPi / 2;
  s.tipRadius = 0.1;
  const PolyMesh m = makeTube(s);
  // A quarter circle of radius 4/(π/2) in the x–z plane: the tip ring is centred at (R, 0, R).
  const double R = 4.0 / (kPi / 2);
  Vec3 c = Vec3::Zero();
  for (int i = 0; i < 8; ++i) c += m.positions[32 * 8 + i];
  c /= 8;
  EXPECT_NEAR((c - Vec3(R, 0, R)).norm(), 0, 1e-12);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR((m.positions[32 * 8 + i] - c).norm(), 0.1, 1e-12);
}

TEST(TubeGen, TwistFlattenRinglet) {
  TubeSpec s;
  s.around = 4;
  s.along = 2;
  s.flatten = 0.5;
  s.twist = kPi / 2;
  const PolyMesh m = makeTube(s);
  EXPECT_NEAR((m.positions[0] - Vec3(0.3, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((m.positions[1] - Vec3(0, 0.15, 0)).norm(), 0, 1e-12);
  // Twisted a quarter turn at the tip: vertex 0 is now on the y axis, with the flattened radius.
  EXPECT_NEAR((m.positions[4] - Vec3(0, 0.15, 4)).norm(), 0, 1e-12);

  TubeSpec r;
  r.ringletTurns = 3;
  r.ringletRadius = 0.4;
  r.length = 8;
  r.along = 120;
  r.around = 10;
  const PolyMesh h = makeTube(r);
  EXPECT_EQ(euler(h), 0);
  EXPECT_TRUE(consistentlyOriented(h));
  // Ring centres stay at distance 0.4 from the helix axis (x = −0.4, y = 0).
  for (int k = 0; k < 120; ++k) {
    Vec3 c = Vec3::Zero();
    for (int i = 0; i < 10; ++i) c += h.positions[k * 10 + i];
    c /= 10;
    EXPECT_NEAR(std::hypot(c.x() + 0.4, c.y()), 0.4, 1e-9);
  }
}

TEST(TubeGen, Cylinder) {
  const PolyMesh m = makeCylinder(1.5, 3.0, 20, 10);
  EXPECT_EQ(m.vertexCount(), 20u * 11u);
  EXPECT_EQ(m.faceCount(), 200u);
  for (const Vec3& p : m.positions) {
    EXPECT_NEAR(std::hypot(p.x(), p.y()), 1.5, 1e-12);
    EXPECT_GE(p.z(), 0);
    EXPECT_LE(p.z(), 3.0 + 1e-12);
  }
  EXPECT_EQ(m.positions.back().z(), 3.0);
  EXPECT_EQ(euler(m), 0);
  const PolyMesh t = makeCylinder(1.0, 2.0, 8, 4, true);
  EXPECT_EQ(t.faceCount(), 64u);
  EXPECT_EQ(t.cornerUV.size(), t.faceVerts.size());
}

TEST(TubeGen, GridAndCard) {
  const PolyMesh g = makeGrid(4, 3, 0.5);
  EXPECT_EQ(g.vertexCount(), 20u);
  EXPECT_EQ(g.faceCount(), 12u);
  EXPECT_EQ(g.positions[5 * 1 + 2], Vec3(1.0, 0.5, 0));
  EXPECT_EQ(euler(g), 1);
  EXPECT_GT(faceVectorArea(g, 0).z(), 0);
  EXPECT_EQ(makeGrid(4, 3, 1.0, true).faceCount(), 24u);
  const PolyMesh c = makeCard(0.6, 4.0, 6, 40, 0.8);
  EXPECT_EQ(c.vertexCount(), 7u * 41u);
  EXPECT_EQ(c.faceCount(), 240u);
  EXPECT_EQ(euler(c), 1);
  EXPECT_EQ(boundaryLoops(c), 1u);
  EXPECT_TRUE(consistentlyOriented(c));
  EXPECT_EQ(c.cornerUV.size(), c.faceVerts.size());
}

TEST(TubeGen, TorusBranchingNonManifold) {
  const PolyMesh t = makeTorus(2.0, 0.5, 12, 30);
  EXPECT_EQ(t.vertexCount(), 360u);
  EXPECT_EQ(t.faceCount(), 360u);
  EXPECT_EQ(euler(t), 0);
  EXPECT_EQ(boundaryLoops(t), 0u);
  EXPECT_TRUE(consistentlyOriented(t));
  EXPECT_GT(volume(t), 0);
  // Pappus on the polygonal torus: inscribed 12-gon section times a 30-gon path (within the discretization).
  const double section = 6 * 0.25 * std::sin(2 * kPi / 12), path = 30 * 2 * 2.0 * std::sin(kPi / 30);
  EXPECT_NEAR(volume(t), section * path, 0.01 * section * path);

  const PolyMesh b = makeBranching(24, 32);
  EXPECT_EQ(b.vertexCount(), 24u * 32u + 11u + 2u * 24u * 31u);
  EXPECT_EQ(componentSizes(b).size(), 1u);
  EXPECT_EQ(boundaryLoops(b), 3u);
  EXPECT_EQ(euler(b), -1);  // a pair of pants
  EXPECT_TRUE(consistentlyOriented(b));
  for (const Vec3& p : b.positions) EXPECT_TRUE(p.allFinite());

  const PolyMesh n = makeNonManifold();
  EXPECT_EQ(n.vertexCount(), 8u);
  EXPECT_EQ(n.faceCount(), 3u);
  const auto use = edgeUse(n);
  const auto& shared = use.at({0, 1});
  EXPECT_EQ(shared.first + shared.second, 3);
}

TEST(TubeGen, Merge) {
  TubeSpec s;
  s.around = 6;
  s.along = 3;
  PolyMesh a = makeTube(s), b = makeGrid(2, 2);
  const PolyMesh m = merge({a, b});
  EXPECT_EQ(m.vertexCount(), a.vertexCount() + b.vertexCount());
  EXPECT_EQ(m.faceCount(), a.faceCount() + b.faceCount());
  EXPECT_EQ(m.cornerUV.size(), m.faceVerts.size());
  EXPECT_EQ(m.face(a.faceCount())[0], b.face(0)[0] + a.vertexCount());
  EXPECT_TRUE(m.vertexColor.empty());
  b.cornerUV.clear();
  EXPECT_TRUE(merge({a, b}).cornerUV.empty());
  a.vertexColor.assign(a.vertexCount(), Vec3(1, 0, 0));
  b.vertexColor.assign(b.vertexCount(), Vec3(0, 1, 0));
  EXPECT_EQ(merge({a, b}).vertexColor.size(), m.vertexCount());
  EXPECT_EQ(merge({}).faceCount(), 0u);
}

TEST(TubeGen, BenchmarkGroom) {
  const PolyMesh g = makeBenchmarkGroom();
  EXPECT_EQ(g.vertexCount(), 100u * 2304u);
  EXPECT_EQ(g.faceCount(), 100u * 24u * 95u);
  const auto comps = componentSizes(g);
  ASSERT_EQ(comps.size(), 100u);
  for (size_t n : comps) EXPECT_EQ(n, 2304u);
  EXPECT_EQ(boundaryLoops(g), 200u);
  EXPECT_TRUE(consistentlyOriented(g));
  // Roots on the unit sphere (quantized to 1e-6), deterministic.
  for (int t = 0; t < 100; ++t) {
    Vec3 c = Vec3::Zero();
    for (int i = 0; i < 24; ++i) c += g.positions[t * 2304 + i];
    EXPECT_NEAR((c / 24).norm(), 1.0, 1e-5);
  }
  const PolyMesh again = makeBenchmarkGroom();
  EXPECT_TRUE(again.positions == g.positions);
  EXPECT_TRUE(again.faceVerts == g.faceVerts);
  EXPECT_EQ(makeBenchmarkGroom(3).vertexCount(), 3u * 2304u);
}

TEST(TubeGen, SampleGroom) {
  const PolyMesh g = makeSampleGroom();
  EXPECT_EQ(componentSizes(g).size(), 60u);
  ASSERT_EQ(g.vertexColor.size(), g.vertexCount());
  EXPECT_EQ(g.cornerUV.size(), g.faceVerts.size());
  for (const Vec3& c : g.vertexColor) EXPECT_TRUE((c.array() >= 0).all() && (c.array() <= 1).all());
  for (const Vec3& p : g.positions) {
    EXPECT_TRUE(p.allFinite());
    EXPECT_GT(p.norm(), 0.85);  // locks stay (roughly) outside the head
  }
  const size_t loops = boundaryLoops(g);
  EXPECT_GE(loops, 60u + 40u);  // mostly open at both ends
  EXPECT_LT(loops, 120u);        // a few closed tips
  EXPECT_TRUE(consistentlyOriented(g));
  const PolyMesh again = makeSampleGroom();
  EXPECT_TRUE(again.positions == g.positions);
}

TEST(TubeGen, ObjText) {
  TubeSpec s;
  s.around = 8;
  s.along = 5;
  s.tipCap = Cap::Fan;
  s.bend = 0.7;
  const PolyMesh m = makeTube(s);
  const std::string obj = toObj(m);
  EXPECT_EQ(countLines(obj, "v "), m.vertexCount());
  EXPECT_EQ(countLines(obj, "f "), m.faceCount());
  // Deduplicated UVs: 9 × 5 grid positions for the sides, plus the 8 fan centres.
  EXPECT_EQ(countLines(obj, "vt "), 9u * 5u + 8u);
  const PolyMesh back = parseObj(obj);
  EXPECT_TRUE(back.positions == m.positions);  // exact round trip
  EXPECT_TRUE(back.faceVerts == m.faceVerts);
  EXPECT_TRUE(back.faceStart == m.faceStart);
  const std::string plain = toObj(m, false);
  EXPECT_EQ(countLines(plain, "vt "), 0u);
  EXPECT_EQ(plain.find('/'), std::string::npos);
  // Colours as `v x y z r g b`.
  PolyMesh c = m;
  c.vertexColor.assign(c.vertexCount(), Vec3(0.25, 0.5, 1));
  std::string firstV = toObj(c).substr(toObj(c).find("\nv ") + 1);
  firstV = firstV.substr(0, firstV.find('\n'));
  EXPECT_EQ(firstV.substr(firstV.size() - 11), " 0.25 0.5 1");
}

TEST(TubeGen, PlyText) {
  const PolyMesh m = makeCylinder(1.0, 2.0, 6, 2);
  const std::string ascii = toPly(m, false);
  const std::string header =
      "ply\nformat ascii 1.0\ncomment hairtubes tubegen\nelement vertex 18\nproperty double x\n"
      "property double y\nproperty double z\nelement face 12\nproperty list uchar int vertex_indices\n"
      "end_header\n";
  ASSERT_EQ(ascii.compare(0, header.size(), header), 0) << ascii.substr(0, 300);
  EXPECT_EQ(countLines(ascii.substr(header.size()), "4 "), 12u);
  std::istringstream body(ascii.substr(header.size()));
  std::string line;
  size_t lines = 0;
  while (std::getline(body, line)) ++lines;
  EXPECT_EQ(lines, 18u + 12u);

  const std::string bin = toPly(m, true);
  const size_t end = bin.find("end_header\n") + 11;
  EXPECT_EQ(bin.compare(0, 36, "ply\nformat binary_little_endian 1.0\n"), 0);
  EXPECT_EQ(bin.size(), end + 18 * 24 + 12 * (1 + 16));
  double x;
  std::memcpy(&x, bin.data() + end, 8);
  EXPECT_EQ(x, m.positions[0].x());
  EXPECT_EQ(uint8_t(bin[end + 18 * 24]), 4);

  const std::string f = toPly(m, true, false);
  EXPECT_NE(f.find("property float x\n"), std::string::npos);
  EXPECT_EQ(f.size(), f.find("end_header\n") + 11 + 18 * 12 + 12 * 17);

  PolyMesh c = m;
  c.vertexColor.assign(c.vertexCount(), Vec3(1, 0, 0.5));
  const std::string cc = toPly(c, false);
  EXPECT_NE(cc.find("property uchar red\nproperty uchar green\nproperty uchar blue\n"), std::string::npos);
  EXPECT_NE(cc.find(" 255 0 128\n"), std::string::npos);
}

TEST(TubeGen, BadInputs) {
  EXPECT_TRUE(badEmpty().empty());
  const std::string g = badGarbage();
  EXPECT_NE(g.compare(0, 3, "ply"), 0);
  EXPECT_NE(g.find("v 1.0 banana 2"), std::string::npos);
  EXPECT_EQ(badGarbage(), g);

  const PolyMesh nan = parseObj(badNaNObj());
  EXPECT_EQ(componentSizes(nan).size(), 2u);
  size_t nonFinite = 0;
  for (const Vec3& p : nan.positions) nonFinite += p.allFinite() ? 0 : 1;
  EXPECT_EQ(nonFinite, 1u);
  EXPECT_FALSE(nan.positions[192 + 63].allFinite());  // in the second tube

  const PolyMesh range = parseObj(badOutOfRangeObj());
  const uint32_t* last = range.face(range.faceCount() - 1);
  EXPECT_GE(last[2], range.vertexCount());

  const PolyMesh deg = parseObj(degenerateFacesObj());
  EXPECT_EQ(deg.vertexCount(), 12u * 16u + 1u);
  EXPECT_EQ(deg.faceCount(), 12u * 15u + 4u);
  EXPECT_LT(faceVectorArea(deg, 12 * 15).norm(), 1e-15);

  const PolyMesh nm = parseObj(nonManifoldObj());
  EXPECT_EQ(componentSizes(nm).size(), 2u);
  int triple = 0;
  for (const auto& [e, use] : edgeUse(nm)) triple += use.first + use.second == 3;
  EXPECT_EQ(triple, 1);
}
