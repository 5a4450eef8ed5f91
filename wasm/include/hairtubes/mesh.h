// Polygon meshes, cleaning, tubes and topology (docs/method.md §1).
//
// Conventions: faces are kept as polygons (triangles, quads, n-gons) in CSR form; vertex indices are
// 0-based; a face's corners are in file order (orientation is not assumed consistent across tubes).
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "hairtubes/status.h"

namespace hairtubes {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;

struct PolyMesh {
  std::vector<Vec3> positions;          // #V
  std::vector<uint32_t> faceStart{0};   // #F+1 offsets into faceVerts; faceStart[0] == 0
  std::vector<uint32_t> faceVerts;      // corners of all faces, concatenated
  std::vector<Vec2> cornerUV;           // empty, or one per corner (parallel to faceVerts)
  std::vector<Vec3> vertexColor;        // empty, or one per vertex, linear RGB in [0,1]
  std::vector<std::string> warnings;    // reader notes (e.g. "UVs dropped: ..."); cleanMesh carries them

  size_t vertexCount() const { return positions.size(); }
  size_t faceCount() const { return faceStart.size() - 1; }
  size_t faceSize(size_t f) const { return faceStart[f + 1] - faceStart[f]; }
  const uint32_t* face(size_t f) const { return faceVerts.data() + faceStart[f]; }
  void addFace(const std::vector<uint32_t>& corners);  // appends corners, updates faceStart
};

// Vector area ½ Σ xᵢ × xᵢ₊₁ of face f (its norm is the face area, its direction the normal).
Vec3 faceVectorArea(const PolyMesh& mesh, size_t f);
// Average of the face's corner positions (the centre of the fan used by isolines and projection).
Vec3 faceCenter(const PolyMesh& mesh, size_t f);
// Axis-aligned bounding box diagonal length (0 for an empty mesh).
double boundingBoxDiagonal(const PolyMesh& mesh);

// What cleaning did (docs/method.md §1, "clean in this order").
struct CleanReport {
  size_t inputVertices = 0, inputFaces = 0;
  size_t weldedVertices = 0;        // vertices merged into another
  size_t repeatedCornersRemoved = 0;  // consecutive repeats removed cyclically
  size_t collapsedFacesDropped = 0;   // < 3 distinct vertices or a non-consecutive repeat
  size_t degenerateFacesDropped = 0;  // area < 1e-12 × mean face area
  size_t unreferencedVerticesDropped = 0;
  size_t nonFiniteVertices = 0;       // kept (unwelded) so the tube holding them can be reported
};

struct CleanMesh {
  PolyMesh mesh;                        // welded, cleaned; UVs per corner and colours carried through
  std::vector<int32_t> fileToClean;     // file vertex -> clean vertex, -1 if dropped
  std::vector<uint32_t> cleanToFile;    // clean vertex -> first file vertex welded into it
  std::vector<uint32_t> cleanFaceToFile;// clean face -> file face
  std::vector<uint8_t> nonFinite;       // per clean vertex: 1 if its coordinates are not finite
  CleanReport report;
};

// Weld (tolerance × bbox diagonal), remove repeated consecutive corners, drop collapsed and degenerate
// faces, drop unreferenced vertices. Non-finite vertices are never welded (they make their tube an error
// later, not the whole file). Fails only on an empty result.
Result<CleanMesh> cleanMesh(const PolyMesh& input, double weldTolerance = 1e-6);

// The clean vertex or face of one a repair added (a filled hole's centre and fan, repair.h): there is none.
constexpr uint32_t kNoClean = 0xFFFFFFFFu;

// One connected component of the clean mesh (by shared vertices).
struct Tube {
  int id = 0;                          // order of the component's first face in the file
  PolyMesh mesh;                       // local numbering
  // Local vertex and face -> clean ones. A tube's cover its own vertices and faces only, not those fillSmallHoles
  // appends; a segment's piece (segments.h) has one per vertex and face, kNoClean for a filled hole's.
  std::vector<uint32_t> cleanVertex;
  std::vector<uint32_t> cleanFace;
  bool hasNonFinite = false;
  std::vector<std::string> warnings;   // what the mesh stage did to it (a non-manifold split); into its report
};

std::vector<Tube> splitTubes(const CleanMesh& clean);

// Faces of more than maxCorners corners of the clean mesh become triangles before the tubes are split: the polygon
// operator of an n-gon is a dense n × n block (laplacian.cpp), so one 5,000-gon took minutes. Each is filled with
// rings of added vertices (a scaled copy of every 4th corner of the ring outside, ~n/3 in all) and a fan round its
// centre, so the triangles are well shaped and a level set crosses few of them: a fan or a strip of the corners
// alone is crossed O(n) times by each of a groom's ~100 levels (a 100,000-gon took 10 s and 1 GB), and any
// triangulation without new vertices has ears of three consecutive corners, degenerate on a straight or rounded
// side. Added vertices are clean vertices of no file vertex (cleanToFile: kNoFileVertex), after the others; the
// triangles keep the face's file face and orientation. One record per face split.
struct LargeFace {
  uint32_t cleanFace = 0;   // its first triangle in the new clean mesh
  uint32_t fileFace = 0;
  size_t corners = 0, triangles = 0, addedVertices = 0;
};
constexpr size_t kMaxPolygonCorners = 64;
constexpr uint32_t kNoFileVertex = 0xFFFFFFFFu;
std::vector<LargeFace> triangulateLargeFaces(CleanMesh& clean, size_t maxCorners = kMaxPolygonCorners);
// The warning each tube gets for the large faces it holds (its file face, 0-based, and its corner count).
void warnLargeFaces(std::vector<Tube>& tubes, const std::vector<LargeFace>& large);

// Half-edge derived facts about a mesh.
struct Topology {
  size_t edges = 0;
  size_t nonManifoldEdges = 0;     // edges with more than two incident faces
  size_t nonManifoldVertices = 0;  // vertices whose faces do not form one fan
  size_t inconsistentOrientation = 0;  // interior edges traversed the same way by both faces
  std::vector<std::vector<uint32_t>> boundaryLoops;  // each an ordered cycle of vertex indices
  int euler = 0;                   // V − E + F
  int genus = 0;                   // (2 − χ − b) / 2 when manifold, else -1
  // The faces can be wound consistently (flipping some): false for a Möbius strip or a Klein bottle, whose
  // windings conflict around a loop whatever is flipped. Non-manifold edges are not counted either way.
  bool orientable = true;
  bool manifold() const { return nonManifoldEdges == 0 && nonManifoldVertices == 0; }
};

Topology analyzeTopology(const PolyMesh& mesh);

// Per-face neighbours across edges (for local closest-point search); CSR.
struct FaceAdjacency {
  std::vector<uint32_t> start;      // #F+1
  std::vector<uint32_t> neighbours;
};
FaceAdjacency faceAdjacency(const PolyMesh& mesh);

// The validation report of one tube (docs/method.md §1), serialized by the pipeline as JSON.
struct TubeReport {
  int id = 0;
  size_t vertices = 0, faces = 0;
  std::map<int, size_t> faceSizes;   // face size -> count
  std::vector<size_t> boundaryLoopSizes;
  size_t nonManifoldEdges = 0, nonManifoldVertices = 0;
  int euler = 0, genus = 0;
  bool nonFinite = false;
  std::vector<std::string> warnings;
};

TubeReport validateTube(const Tube& tube, const Topology& topo);

}  // namespace hairtubes
