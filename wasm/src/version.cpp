#include "hairtubes/version.h"

#ifndef HT_VERSION
#error "HT_VERSION is not defined: wasm/CMakeLists.txt passes package.json's version"
#endif

namespace hairtubes {

const char* version() { return HT_VERSION; }

}  // namespace hairtubes
