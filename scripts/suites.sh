#!/usr/bin/env bash
# The command of each test suite, in one place: scripts/test.sh and scripts/e2e.sh run them, and
# tests/unit/suites.test.ts runs them with a filter that matches nothing, to check that such a run fails.
# Usage: scripts/suites.sh native|unit|e2e [args]
#   native  ctest on build/native; args go to ctest (e.g. -R NAME)
#   unit    vitest on tests/unit; args go to vitest (e.g. a file filter)
#   e2e     vitest on tests/e2e (vitest.e2e.config.ts); needs the served app: run it through scripts/e2e.sh
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

suite="${1:-}"
if [ $# -gt 0 ]; then shift; fi
case "$suite" in
  # --no-tests=error: ctest passes an empty selection by default; vitest fails one by itself.
  native) exec ctest --test-dir build/native --output-on-failure -j2 --no-tests=error "$@" ;;
  unit) exec npx --no-install vitest run "$@" ;;
  e2e) exec npx --no-install vitest run -c vitest.e2e.config.ts "$@" ;;
  *) echo "suites: unknown suite '$suite' (native, unit or e2e)" >&2; exit 2 ;;
esac
