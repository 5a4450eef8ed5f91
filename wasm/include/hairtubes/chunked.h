// Long loops in calls of a few thousand iterations each. V8 moves a wasm function from its baseline code to
// optimized code only when the function is next called (it has no on-stack replacement for wasm), so a loop over a
// whole mesh in a function called once (a load's parse, weld, split) runs in baseline code to its end: 2–3× slower
// on the first load, measured. A loop body run through forChunks is its own function, optimized after a few chunks.
#pragma once
#include <algorithm>
#include <cstddef>

namespace hairtubes {

template <class Fn>
[[gnu::noinline]] void runChunk(Fn& fn, size_t begin, size_t end) {
  for (size_t i = begin; i < end; ++i) fn(i);
}

// fn(i) for i in [0, n), in order.
template <class Fn>
void forChunks(size_t n, Fn&& fn, size_t chunk = 4096) {
  for (size_t b = 0; b < n; b += chunk) runChunk(fn, b, std::min(n, b + chunk));
}

}  // namespace hairtubes
