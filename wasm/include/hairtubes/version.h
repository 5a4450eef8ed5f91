// The project's version, one for everything: package.json's, which wasm/CMakeLists.txt compiles in.
#pragma once

namespace hairtubes {

/** The version string, e.g. "0.1.0". */
const char* version();

}  // namespace hairtubes
