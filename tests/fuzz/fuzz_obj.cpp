// libFuzzer target: the OBJ reader (io_obj.cpp). Any bytes give a well-formed mesh or a clean status.
#include <cstddef>
#include <cstdint>

#include "fuzz_check.h"
#include "hairtubes/io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const hairtubes::Result<hairtubes::PolyMesh> r = hairtubes::readObj(bytes);
  if (r.ok()) fuzzcheck::mesh(r.value);
  else fuzzcheck::status(r.status);
  return 0;
}
