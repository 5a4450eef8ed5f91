# hairtubes core: one CMakeLists for both builds.
#   native:  cmake -S wasm -B build/native -G Ninja && cmake --build build/native   (library, gtest suite, bench, fixtures)
#   wasm:    NODE_PATH=/usr/share/nodejs emcmake cmake -S wasm -B build/wasm -G Ninja && cmake --build build/wasm
#            (library + embind module build/wasm/hairtubes.{mjs,wasm})
#   or with presets, from wasm/: cmake --preset native|native-sanitize|wasm, then cmake --build --preset <same>.
# scripts/setup.sh runs both. Native and wasm must give bit-identical floating point results, so both builds
# share the determinism flags below (no FMA contraction, no Eigen SIMD, no fast-math). The wasm build has
# -msimd128: the compiler's loop vectoriser keeps IEEE semantics (no reassociation, no contraction), so SIMD lanes
# compute what the scalar code does, and the checksums say so (tests/unit: native = wasm).
cmake_minimum_required(VERSION 3.20)
project(hairtubes LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# CMake's Release default is -O3 -DNDEBUG for GCC/Clang/emcc; say it explicitly so it never drifts.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

option(HAIRTUBES_SANITIZE "Native only: build with -fsanitize=address,undefined" OFF)

get_filename_component(HT_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)
set(HT_FIXTURES_DIR ${HT_ROOT}/tests/fixtures)

# The one version is package.json's: read here, compiled into the core (hairtubes::version(), src/version.cpp).
file(READ ${HT_ROOT}/package.json HT_PACKAGE_JSON)
string(JSON HT_VERSION GET "${HT_PACKAGE_JSON}" version)
if(NOT HT_VERSION MATCHES "^[0-9]+\\.[0-9]+\\.[0-9]+")
  message(FATAL_ERROR "package.json: version '${HT_VERSION}' is not major.minor.patch")
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${HT_ROOT}/package.json)

# --- third-party headers ------------------------------------------------------------------------------------
# Eigen lives alone in /usr/include/eigen3. Spectra and nlohmann live directly in /usr/include, which must never
# reach emcc (it would pick up glibc headers), so both builds see them through a directory of symlinks.
find_path(HT_EIGEN_DIR Eigen/Core PATHS /usr/include/eigen3 /usr/local/include/eigen3 NO_CMAKE_FIND_ROOT_PATH)
find_path(HT_SPECTRA_PARENT Spectra/SymEigsSolver.h PATHS /usr/include /usr/local/include NO_CMAKE_FIND_ROOT_PATH)
find_path(HT_NLOHMANN_PARENT nlohmann/json.hpp PATHS /usr/include /usr/local/include NO_CMAKE_FIND_ROOT_PATH)
foreach(v HT_EIGEN_DIR HT_SPECTRA_PARENT HT_NLOHMANN_PARENT)
  if(NOT ${v})
    message(FATAL_ERROR "${v} not found: run scripts/setup.sh (installs libeigen3-dev libspectra-dev nlohmann-json3-dev)")
  endif()
endforeach()
set(HT_THIRD_PARTY ${CMAKE_CURRENT_BINARY_DIR}/third_party_include)
file(MAKE_DIRECTORY ${HT_THIRD_PARTY})
file(CREATE_LINK ${HT_SPECTRA_PARENT}/Spectra ${HT_THIRD_PARTY}/Spectra SYMBOLIC)
file(CREATE_LINK ${HT_NLOHMANN_PARENT}/nlohmann ${HT_THIRD_PARTY}/nlohmann SYMBOLIC)

add_library(ht_third_party INTERFACE)
target_include_directories(ht_third_party SYSTEM INTERFACE ${HT_EIGEN_DIR} ${HT_THIRD_PARTY})
target_compile_definitions(ht_third_party INTERFACE EIGEN_DONT_VECTORIZE EIGEN_MPL2_ONLY)

# --- flags shared by everything we compile ---------------------------------------------------------------------
add_library(ht_flags INTERFACE)
# -fno-math-errno: sqrt need not set errno, so it compiles to the instruction (and vectorises); IEEE sqrt is
# correctly rounded either way, so results do not change. -fno-trapping-math: nothing here reads the FP exception
# flags, so GCC may evaluate both arms of a select and vectorise the per-point clamps (the taper, t); the values are
# the same (clang, hence emcc, assumes it already).
target_compile_options(ht_flags INTERFACE -ffp-contract=off -fno-math-errno -fno-trapping-math)
if(EMSCRIPTEN)
  # Spectra throws; emcc disables C++ exceptions unless asked, at compile and at link time.
  target_compile_options(ht_flags INTERFACE -fexceptions -msimd128)
  target_link_options(ht_flags INTERFACE -fexceptions)
elseif(HAIRTUBES_SANITIZE)
  target_compile_options(ht_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(ht_flags INTERFACE -fsanitize=address,undefined)
endif()

# Warnings on our own code only (third-party headers are SYSTEM includes).
set(HT_WARNINGS -Wall -Wextra)

# --- core library ---------------------------------------------------------------------------------------------
file(GLOB_RECURSE HT_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)

# --- libFuzzer targets (tests/fuzz; scripts/fuzz.sh configures build/fuzz with clang++-14) -----------------------
# Only the fuzz targets are built, at -O1 with ASan + UBSan, coverage and asserts on: the readers' four sources
# for the OBJ and PLY targets, every core source for the params and pipeline targets. With HT_FUZZ_NATIVE_CORE
# (the quick build npm test runs: the native build's libhairtubes_core.a) only the readers, params and mesh
# sources are instrumented, and the rest (solvers, rings, strands, style, records) comes from that library: a
# clean build in well under a minute instead of ten, at the price of no sanitizer or coverage inside the rest.
option(HAIRTUBES_FUZZ "Native clang only: the libFuzzer targets of tests/fuzz, and nothing else" OFF)
set(HT_FUZZ_NATIVE_CORE "" CACHE FILEPATH "Fuzz build: link the uninstrumented rest of the core from this library")
if(HAIRTUBES_FUZZ)
  if(EMSCRIPTEN OR NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HAIRTUBES_FUZZ needs clang (scripts/fuzz.sh configures build/fuzz with clang++-14)")
  endif()
  set(HT_FUZZ_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined)
  add_library(ht_fuzz_flags INTERFACE)
  target_compile_options(ht_fuzz_flags INTERFACE -O1 -gline-tables-only -UNDEBUG -fno-omit-frame-pointer ${HT_FUZZ_SANITIZE})
  target_link_options(ht_fuzz_flags INTERFACE ${HT_FUZZ_SANITIZE})
  set(HT_FUZZ_IO_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/io/io.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/io/io_obj.cpp
                         ${CMAKE_CURRENT_SOURCE_DIR}/src/io/io_ply.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/quote.cpp)
  if(HT_FUZZ_NATIVE_CORE)
    file(GLOB HT_FUZZ_REST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/params.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/mesh/*.cpp)
  else()
    set(HT_FUZZ_REST_SOURCES ${HT_CORE_SOURCES})
    list(REMOVE_ITEM HT_FUZZ_REST_SOURCES ${HT_FUZZ_IO_SOURCES})
    set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/src/version.cpp APPEND PROPERTY COMPILE_DEFINITIONS HT_VERSION="${HT_VERSION}")
  endif()
  foreach(lib io rest)
    string(TOUPPER ${lib} LIB)
    add_library(ht_fuzz_${lib} OBJECT ${HT_FUZZ_${LIB}_SOURCES})  # objects: always linked, never the native copy
    target_include_directories(ht_fuzz_${lib} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
    # Coverage for the fuzzer's feedback, without libFuzzer's main.
    target_compile_options(ht_fuzz_${lib} PRIVATE -fsanitize=fuzzer-no-link)
    target_link_libraries(ht_fuzz_${lib} PUBLIC ht_third_party ht_flags ht_fuzz_flags)
  endforeach()
  foreach(target obj ply params pipeline)
    add_executable(fuzz_${target} ${HT_ROOT}/tests/fuzz/fuzz_${target}.cpp)
    target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer ${HT_WARNINGS})
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
  target_link_libraries(fuzz_obj PRIVATE ht_fuzz_io)
  target_link_libraries(fuzz_ply PRIVATE ht_fuzz_io)
  # The native library only fills in what the instrumented objects do not define (whole files: no duplicates).
  foreach(target params pipeline)
    target_link_libraries(fuzz_${target} PRIVATE ht_fuzz_rest ht_fuzz_io ${HT_FUZZ_NATIVE_CORE})
  endforeach()
  return()
endif()
add_library(hairtubes_core STATIC ${HT_CORE_SOURCES})
target_compile_options(hairtubes_core PRIVATE ${HT_WARNINGS})
target_include_directories(hairtubes_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hairtubes_core PUBLIC ht_third_party ht_flags)
# Only version.cpp sees the version, so a new version recompiles one file.
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/src/version.cpp APPEND PROPERTY COMPILE_DEFINITIONS HT_VERSION="${HT_VERSION}")

# --- test mesh generator (shared by tests, fixtures and bench) ---------------------------------------------------
add_library(tubegen STATIC ${HT_FIXTURES_DIR}/tubegen.cpp ${HT_FIXTURES_DIR}/tubegen_skin.cpp)
target_include_directories(tubegen PUBLIC ${HT_FIXTURES_DIR})
target_link_libraries(tubegen PUBLIC hairtubes_core)
target_compile_options(tubegen PRIVATE ${HT_WARNINGS})

if(NOT EMSCRIPTEN)
  # --- fixtures ---------------------------------------------------------------------------------------------------
  add_executable(make_fixtures ${HT_FIXTURES_DIR}/make_fixtures.cpp)
  target_link_libraries(make_fixtures PRIVATE hairtubes_core tubegen)
  target_compile_options(make_fixtures PRIVATE ${HT_WARNINGS})

  # --- the adversarial corpus (build/fixtures/adversarial, run by scripts/setup.sh) ------------------------------
  add_executable(make_adversarial ${HT_FIXTURES_DIR}/make_adversarial.cpp)
  target_link_libraries(make_adversarial PRIVATE hairtubes_core tubegen)
  target_compile_options(make_adversarial PRIVATE ${HT_WARNINGS})

  # --- the app's sample grooms (public/samples, run by scripts/setup.sh) -----------------------------------------
  add_executable(make_samples ${HT_FIXTURES_DIR}/make_samples.cpp ${HT_FIXTURES_DIR}/samples.cpp)
  target_link_libraries(make_samples PRIVATE hairtubes_core tubegen)
  target_compile_options(make_samples PRIVATE ${HT_WARNINGS})

  # --- GoogleTest suite -------------------------------------------------------------------------------------------
  enable_testing()
  file(GLOB HT_TEST_SOURCES CONFIGURE_DEPENDS ${HT_ROOT}/tests/cpp/*.cpp)
  list(REMOVE_ITEM HT_TEST_SOURCES ${HT_ROOT}/tests/cpp/adversarial_test.cpp)  # its own executable, below
  find_package(GTest QUIET)
  if(NOT TARGET GTest::gtest_main)
    if(EXISTS /usr/src/googletest/CMakeLists.txt)
      set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
      set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
      add_subdirectory(/usr/src/googletest ${CMAKE_CURRENT_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
      if(NOT TARGET GTest::gtest_main)
        add_library(GTest::gtest_main ALIAS gtest_main)
      endif()
    else()
      message(FATAL_ERROR "GoogleTest not found: run scripts/setup.sh (installs googletest libgtest-dev)")
    endif()
  endif()
  include(GoogleTest)
  add_executable(hairtubes_tests ${HT_TEST_SOURCES})
  target_link_libraries(hairtubes_tests PRIVATE hairtubes_core tubegen GTest::gtest_main)
  # -O1: the tests' own code only sets up cases and checks answers, the work is in the -O3 core; their compile is
  # the largest part of a clean build, and -O1 compiles it in about half the time.
  target_compile_options(hairtubes_tests PRIVATE ${HT_WARNINGS} -O1)
  # Tests read generated fixtures and checked-in goldens from these directories, relative to the checkout, which
  # is their working directory (ctest's, below; run them from there by hand). Not absolute: an absolute path in a
  # -D would make every test source's compile line differ per checkout, and ccache would miss them all.
  target_compile_definitions(hairtubes_tests PRIVATE
    HT_FIXTURES_DIR="tests/fixtures"
    HT_BUILD_FIXTURES_DIR="build/fixtures")
  gtest_discover_tests(hairtubes_tests WORKING_DIRECTORY ${HT_ROOT} DISCOVERY_TIMEOUT 60)

  # The adversarial corpus: one test per case of build/fixtures/adversarial/manifest.json, which make_adversarial
  # writes after the build (scripts/setup.sh), so its cases are listed when ctest runs, not when it is built.
  add_executable(hairtubes_adversarial ${HT_ROOT}/tests/cpp/adversarial_test.cpp)
  target_link_libraries(hairtubes_adversarial PRIVATE hairtubes_core GTest::gtest_main)
  target_compile_options(hairtubes_adversarial PRIVATE ${HT_WARNINGS} -O1)  # as the other test sources
  target_compile_definitions(hairtubes_adversarial PRIVATE HT_BUILD_FIXTURES_DIR="build/fixtures")  # as above
  gtest_discover_tests(hairtubes_adversarial WORKING_DIRECTORY ${HT_ROOT} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60)

  # --- native bench -----------------------------------------------------------------------------------------------
  file(GLOB HT_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  add_executable(hairtubes_bench ${HT_BENCH_SOURCES})
  target_link_libraries(hairtubes_bench PRIVATE hairtubes_core tubegen)
  target_compile_options(hairtubes_bench PRIVATE ${HT_WARNINGS})
endif()

if(EMSCRIPTEN)
  # --- the WebAssembly module: build/wasm/hairtubes.mjs + hairtubes.wasm ------------------------------------------
  add_executable(hairtubes ${CMAKE_CURRENT_SOURCE_DIR}/bindings/embind.cpp)
  target_link_libraries(hairtubes PRIVATE hairtubes_core)
  target_compile_options(hairtubes PRIVATE ${HT_WARNINGS})
  set_target_properties(hairtubes PROPERTIES SUFFIX ".mjs")
  # Node/Vitest cannot use the glue's own fetch of the .wasm (file:// URLs, no __dirname in ESM), so the loaders
  # pass { wasmBinary } or locateFile; ENVIRONMENT stays web,worker.
  target_link_options(hairtubes PRIVATE
    --bind
    -O3
    -sMODULARIZE=1
    -sEXPORT_ES6=1
    -sENVIRONMENT=web,worker
    -sALLOW_MEMORY_GROWTH=1
    -sEXPORT_NAME=createHairtubesCore)
  # Emscripten 3.1.6 cannot emit TypeScript declarations; this one types the factory so web/core can import the
  # glue under "strict". The module's own API is typed by hand in wasm/bindings/hairtubes.d.ts.
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/hairtubes.d.mts [=[
// Generated by wasm/CMakeLists.txt. The Emscripten factory; the module it resolves to is typed in
// wasm/bindings/hairtubes.d.ts.
export interface HairtubesModuleOptions {
  /** The .wasm bytes; when given, the glue does not fetch anything (Node, Vitest, the CLI). */
  wasmBinary?: ArrayBuffer | Uint8Array;
  /** Maps a file the glue wants ("hairtubes.wasm") to a URL (the browser, via Vite's ?url). */
  locateFile?: (path: string, prefix: string) => string;
  print?: (text: string) => void;
  printErr?: (text: string) => void;
}
declare function createHairtubesCore(options?: HairtubesModuleOptions): Promise<unknown>;
export default createHairtubesCore;
]=])
endif()
