// Mesh readers working from memory buffers (docs/method.md §1). They parse; cleaning happens in cleanMesh().
#pragma once
#include <cstdint>
#include <optional>
#include <string_view>

#include "hairtubes/mesh.h"

namespace hairtubes {

// Wavefront OBJ: `v` (3 or more coordinates; a trailing r g b is read as a vertex colour), `vt`, `f` with
// `v`, `v/vt`, `v//vn`, `v/vt/vn` forms and negative (relative) indices, `o`/`g`/`s`/`usemtl` ignored,
// `l`/`p` ignored, `\` line continuations, CRLF. Polygons are kept as polygons. UVs become per-corner.
// Errors name the line: "line 12: face index 40 out of range (30 vertices)".
Result<PolyMesh> readObj(std::string_view bytes);

// PLY, ascii and binary (little and big endian): element vertex with x y z (float/double/any scalar type),
// optional u v / s t / texture_u texture_v and red green blue (uchar 0–255 or float 0–1); element face with a
// list property vertex_indices or vertex_index of any size; other elements and properties skipped.
Result<PolyMesh> readPly(std::string_view bytes);

// "obj", "ply", or "auto" (sniff: "ply\n" magic, else OBJ).
Result<PolyMesh> readMesh(std::string_view bytes, std::string_view format);

// Positions + indices, as three.js hands glTF/GLB over (already triangulated, may be split at seams:
// cleanMesh() welds). faceSizes == nullptr means triangles; otherwise nfaces sizes summing to nidx.
// uvs may be nullptr (else 2 floats per vertex, become per-corner), colors may be nullptr (3 floats per vertex).
Result<PolyMesh> meshFromIndexed(const float* positions, size_t nverts, const uint32_t* indices, size_t nidx,
                                 const uint32_t* faceSizes, size_t nfaces, const float* uvs,
                                 const float* colors);

// One decimal number token ("-1.5e3", "nan", "inf"), correctly rounded and locale-free, so native and wasm
// builds read identical doubles. Out-of-range magnitudes become ±inf or ±0. nullopt if not a number.
// Shared by the readers; exposed for tests.
std::optional<double> parseDecimal(std::string_view token);

}  // namespace hairtubes
