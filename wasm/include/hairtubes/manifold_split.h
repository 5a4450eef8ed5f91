// Non-manifold pieces split into manifold ones before the field (docs/method.md §1, "Non-manifold pieces"): hair
// cards meeting or crossing along an edge, fans of faces on one edge, pieces pinched at a vertex, double-sided
// cards (a card welded to its reversed copy).
#pragma once
#include <vector>

#include "hairtubes/mesh.h"

namespace hairtubes {

// What splitting one tube did.
struct ManifoldSplit {
  size_t duplicateFaces = 0;  // dropped: the same corners (up to rotation and reversal) as an earlier face
  size_t cutEdges = 0;        // edges of more than two faces at which faces were cut loose
  size_t splitVertices = 0;   // vertices given one copy per face fan
  std::vector<Tube> pieces;   // manifold; pieces[0] holds the tube's first face and keeps its id, the rest id -1
};

// The rule (manifold_split.cpp): drop duplicate faces; at an edge of more than two faces, join the faces that
// traverse it in opposite directions and continue each other most flatly, greedily, best pair first, and cut
// every other face loose there; then give each vertex one copy per fan of faces joined around it. A copy maps
// to the same clean vertex (Tube::cleanVertex), so several pieces may share a clean vertex. A manifold tube
// comes back as one piece, unchanged.
ManifoldSplit splitNonManifold(const Tube& tube);

// Every tube of a mesh: manifold (and non-finite) tubes unchanged, each non-manifold one replaced by its pieces.
// Ids: a split tube's first piece keeps its id, its other pieces get ids after all the original tubes (in tube
// order, then piece order), so the ids of untouched tubes never change and tubes[i].id == i still holds. Every
// piece of a split tube carries a warning naming the original tube, the counts and the resulting ids.
// `topology`, when given, holds analyzeTopology of each tube (the manifold test, so it is not computed twice)
// and comes back parallel to the result.
std::vector<Tube> splitNonManifoldTubes(std::vector<Tube> tubes, std::vector<Topology>* topology = nullptr);

}  // namespace hairtubes
