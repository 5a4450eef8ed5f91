// What every fuzz target checks besides the sanitizers: a failed status names a known code and a message the
// bindings can always send (valid UTF-8: their JSON dump would throw otherwise), and a mesh is well formed.
#pragma once
#include <cstdio>
#include <cstdlib>

#include "hairtubes/mesh.h"
#include "hairtubes/quote.h"
#include "hairtubes/status.h"

namespace fuzzcheck {

// A finding: print why and abort, so libFuzzer keeps the input as a crash artefact.
[[noreturn]] inline void fail(const char* what, const std::string& detail = "") {
  std::fprintf(stderr, "fuzz check failed: %s %s\n", what, detail.c_str());
  std::abort();
}

inline void expect(bool ok, const char* what, const std::string& detail = "") {
  if (!ok) fail(what, detail);
}

inline bool validUtf8(std::string_view s) {
  for (size_t i = 0; i < s.size();) {
    const size_t n = hairtubes::utf8SequenceLength(s.substr(i));
    if (n == 0) return false;
    i += n;
  }
  return true;
}

inline void status(const hairtubes::Status& s) {
  if (s.ok()) return;
  expect(!s.message.empty(), "a failed status without a message");
  // What json's dump (the bindings' statusJson) throws type_error.316 on; no json here: it triples the build.
  expect(validUtf8(s.message), "a status message that is not valid UTF-8", s.message);
}

inline void mesh(const hairtubes::PolyMesh& m) {
  expect(!m.faceStart.empty() && m.faceStart[0] == 0, "faceStart must start at 0");
  expect(m.faceStart.back() == m.faceVerts.size(), "faceStart must end at the corner count");
  for (size_t f = 0; f < m.faceCount(); ++f) expect(m.faceSize(f) >= 3, "a face of fewer than 3 corners");
  for (uint32_t v : m.faceVerts) expect(v < m.vertexCount(), "a corner out of range");
  expect(m.cornerUV.empty() || m.cornerUV.size() == m.faceVerts.size(), "UVs not one per corner");
  expect(m.vertexColor.empty() || m.vertexColor.size() == m.vertexCount(), "colours not one per vertex");
  for (const std::string& w : m.warnings) expect(validUtf8(w), "a warning that is not valid UTF-8", w);
}

}  // namespace fuzzcheck
