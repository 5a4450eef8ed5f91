#!/usr/bin/env bash
# npm run bench: setup, then the native bench and the wasm bench (METHOD.md §13). Arguments go to both.
# Prints the figures; a missed figure is not a failure (benchmarks measure, tests judge), a crash is.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

bash scripts/setup.sh --quiet

rc=0
if [ -x build/native/hairtubes_bench ]; then
  echo "bench: native (build/native/hairtubes_bench)"
  build/native/hairtubes_bench "$@" || rc=$?
else
  echo "bench: native skipped (no wasm/bench/*.cpp yet, so no build/native/hairtubes_bench)"
fi
if [ -f wasm/bench/bench-wasm.mjs ]; then
  if [ -f build/wasm/hairtubes.wasm ]; then
    echo "bench: wasm (wasm/bench/bench-wasm.mjs)"
    node wasm/bench/bench-wasm.mjs "$@" || rc=$?
  else
    echo "bench: wasm skipped (build/wasm/hairtubes.wasm not built: wasm/bindings/embind.cpp missing?)"
  fi
else
  echo "bench: wasm skipped (wasm/bench/bench-wasm.mjs does not exist yet)"
fi
exit "$rc"
