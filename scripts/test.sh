#!/usr/bin/env bash
# npm test: setup, then the native GoogleTest suite (ctest), a short fuzz run (scripts/fuzz.sh --quick: every
# regression input, then 10 s per libFuzzer target), the Vitest suite (wasm in Node, TS modules) and the
# end-to-end suite (scripts/e2e.sh: the built app in headless Chromium).
# All suites always run; the exit status is non-zero if any failed. --native-only and --unit-only skip e2e;
# --unit-only and --no-fuzz skip the fuzz run.
# The suites' commands are in scripts/suites.sh.
# Usage: scripts/test.sh [--native-only | --unit-only | --no-e2e | --no-fuzz] [--] [vitest args, e.g. a file filter]
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

RUN_NATIVE=1 RUN_FUZZ=1 RUN_UNIT=1 RUN_E2E=1 SETUP_ARGS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --native-only) RUN_UNIT=0; RUN_E2E=0; SETUP_ARGS+=(--native-only) ;;
    --unit-only) RUN_NATIVE=0; RUN_FUZZ=0; RUN_E2E=0 ;;
    --no-e2e) RUN_E2E=0 ;;
    --no-fuzz) RUN_FUZZ=0 ;;  # the unit suite loads the wasm module and fixtures: it needs both builds
    --) shift; break ;;
    *) break ;;  # anything else goes to vitest (e.g. a file filter)
  esac
  shift
done

bash scripts/setup.sh "${SETUP_ARGS[@]+"${SETUP_ARGS[@]}"}"

native="skipped" fuzz="skipped" unit="skipped" e2e="skipped" failed=0
if [ "$RUN_NATIVE" = 1 ]; then
  echo "test: [${SECONDS} s] native (ctest)"
  if bash scripts/suites.sh native; then native="passed"; else native="FAILED"; failed=1; fi
fi
if [ "$RUN_FUZZ" = 1 ]; then
  echo "test: [${SECONDS} s] fuzz (libFuzzer, 10 s per target)"
  if bash scripts/fuzz.sh 10 --quick --quiet; then fuzz="passed"; else fuzz="FAILED"; failed=1; fi
fi
if [ "$RUN_UNIT" = 1 ]; then
  echo "test: [${SECONDS} s] unit (vitest)"
  if bash scripts/suites.sh unit "$@"; then unit="passed"; else unit="FAILED"; failed=1; fi
fi

if [ "$RUN_E2E" = 1 ]; then
  echo "test: [${SECONDS} s] e2e (chromium)"
  if bash scripts/e2e.sh; then e2e="passed"; else e2e="FAILED"; failed=1; fi
fi

echo "test: native $native, fuzz $fuzz, unit $unit, e2e $e2e (${SECONDS} s in all)"
exit "$failed"
