// libFuzzer target: the PLY reader (io_ply.cpp), ascii and both binary endians (the seeds hold all three).
// Any bytes give a well-formed mesh or a clean status.
#include <cstddef>
#include <cstdint>

#include "fuzz_check.h"
#include "hairtubes/io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const hairtubes::Result<hairtubes::PolyMesh> r = hairtubes::readPly(bytes);
  if (r.ok()) fuzzcheck::mesh(r.value);
  else fuzzcheck::status(r.status);
  return 0;
}
