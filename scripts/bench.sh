#!/usr/bin/env bash
# npm run bench: setup, then the native bench and the wasm bench (docs/method.md §13). Arguments go to both.
# Prints the figures; a missed figure is not a failure (benchmarks measure, tests judge), a crash is.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

bash scripts/setup.sh --quiet

rc=0
echo "bench: native (build/native/hairtubes_bench)"
build/native/hairtubes_bench "$@" || rc=$?
echo "bench: wasm (wasm/bench/bench-wasm.mjs)"
node wasm/bench/bench-wasm.mjs "$@" || rc=$?
exit "$rc"
