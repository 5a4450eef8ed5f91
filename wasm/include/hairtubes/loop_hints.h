// Loop hints for the compilers, where their default costs time and changes no result.
#pragma once

// A loop clang must not vectorise. For the wasm target it "vectorises" stores of interleaved floats (x, y, z of a
// point) by computing each address in a vector lane and storing lane by lane, which made the strand stage's point
// writes ~1.5× slower than the plain loop (restyle B of the benchmark groom 154 → 143 ms). The same operations
// either way, so the floats do not change. GCC's x86 code is fine either way and ignores it.
#if defined(__clang__)
#define HT_SCALAR_LOOP _Pragma("clang loop vectorize(disable) interleave(disable)")
#else
#define HT_SCALAR_LOOP
#endif
