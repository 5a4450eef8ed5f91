#!/usr/bin/env bash
# npm run fuzz -- [SECONDS]: the libFuzzer targets of tests/fuzz (the OBJ reader, the PLY reader, the params JSON,
# the whole pipeline), built by scripts/setup.sh --fuzz-only into build/fuzz (clang-14, ASan + UBSan, -O1).
# Every regression input (tests/fuzz/regressions/<target>/) is replayed first; then each target fuzzes for SECONDS
# (default 20), JOBS at a time (default 2: one per core), from its seeds (tests/fuzz/corpus/<target>/, read only)
# and the corpus it grew on earlier runs (build/fuzz/corpus/<target>/).
# The last line is `fuzz: N targets, E executions, F findings`; the exit status is 1 on any finding. A finding's
# input is in build/fuzz/findings/<target>/: fix it, then keep it as tests/fuzz/regressions/<target>/<name>.
# --quick (npm test): build/fuzz-quick, where only the readers, params and mesh sources are instrumented and the
# rest of the core comes from the native build (a clean build in about a minute instead of ten).
# Usage: scripts/fuzz.sh [SECONDS] [--quick] [--jobs N] [--target NAME]... [--quiet]
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

SECONDS_PER_TARGET=20 JOBS=2 QUIET=0 QUICK=0 TARGETS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --jobs) JOBS="$2"; shift ;;
    --target) TARGETS+=("$2"); shift ;;
    --quiet) QUIET=1 ;;
    --quick) QUICK=1 ;;
    -h|--help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *[!0-9]*|'') echo "fuzz: unknown option '$1' (try --help)" >&2; exit 2 ;;
    *) SECONDS_PER_TARGET="$1" ;;
  esac
  shift
done
if [ "${#TARGETS[@]}" = 0 ]; then TARGETS=(obj ply params pipeline); fi

FUZZ_QUICK="$QUICK" bash scripts/setup.sh --fuzz-only --quiet

FUZZ_DIR="$ROOT/build/fuzz"
if [ "$QUICK" = 1 ]; then FUZZ_DIR="$ROOT/build/fuzz-quick"; fi
LOG_DIR="$FUZZ_DIR/logs"
mkdir -p "$LOG_DIR"
# halt on the first UB report; no leak check at exit of the replay (libFuzzer checks leaks per input itself)
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}"
export ASAN_OPTIONS="abort_on_error=1:${ASAN_OPTIONS:-}"

say() { if [ "$QUIET" = 0 ]; then echo "fuzz: $*"; fi; }

# run_target NAME: replay the regressions, then fuzz; writes LOG_DIR/NAME.{replay,fuzz}.log and NAME.result
# ("executions findings").
run_target() {
  local name="$1" bin="$FUZZ_DIR/fuzz_$1"
  local seeds="$ROOT/tests/fuzz/corpus/$name" regressions="$ROOT/tests/fuzz/regressions/$name"
  local corpus="$FUZZ_DIR/corpus/$name" findings="$FUZZ_DIR/findings/$name"
  mkdir -p "$corpus" "$findings"
  local executions=0 found=0
  local replay=()
  if [ -d "$regressions" ]; then mapfile -t replay < <(find "$regressions" -type f | sort); fi
  if [ "${#replay[@]}" -gt 0 ]; then
    if "$bin" -timeout=10 -rss_limit_mb=2048 "${replay[@]}" >"$LOG_DIR/$name.replay.log" 2>&1; then
      executions=$((executions + ${#replay[@]}))
    else
      found=$((found + 1))
      echo "fuzz: $name: a regression input fails again (${FUZZ_DIR#"$ROOT"/}/logs/$name.replay.log)" >&2
    fi
  fi
  local dict=()
  if [ -f "$ROOT/tests/fuzz/$name.dict" ]; then dict=(-dict="$ROOT/tests/fuzz/$name.dict"); fi
  local before after rc=0
  before=$(find "$findings" -type f | wc -l)
  "$bin" -max_total_time="$SECONDS_PER_TARGET" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$findings/" "${dict[@]}" "$corpus" "$seeds" >"$LOG_DIR/$name.fuzz.log" 2>&1 || rc=$?
  after=$(find "$findings" -type f | wc -l)
  local runs
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$LOG_DIR/$name.fuzz.log" | tail -n 1)
  executions=$((executions + ${runs:-0}))
  if [ "$rc" != 0 ] || [ "$after" -gt "$before" ]; then
    found=$((found + (after > before ? after - before : 1)))
    echo "fuzz: $name: FINDING (exit $rc; input in ${FUZZ_DIR#"$ROOT"/}/findings/$name/, log ${FUZZ_DIR#"$ROOT"/}/logs/$name.fuzz.log)" >&2
    grep -m 3 -E "ERROR: |runtime error|fuzz check failed" "$LOG_DIR/$name.fuzz.log" >&2 || true
  fi
  echo "$executions $found" >"$LOG_DIR/$name.result"
}

say "${#TARGETS[@]} targets, ${SECONDS_PER_TARGET} s each, $JOBS at a time"
running=0
for name in "${TARGETS[@]}"; do
  if [ ! -x "$FUZZ_DIR/fuzz_$name" ]; then echo "fuzz: no target '$name' (obj, ply, params, pipeline)" >&2; exit 2; fi
  rm -f "$LOG_DIR/$name.result"
  run_target "$name" &
  running=$((running + 1))
  if [ "$running" -ge "$JOBS" ]; then wait -n || true; running=$((running - 1)); fi
done
wait || true

executions=0 findings=0
for name in "${TARGETS[@]}"; do
  if [ ! -f "$LOG_DIR/$name.result" ]; then findings=$((findings + 1)); continue; fi
  read -r e f <"$LOG_DIR/$name.result"
  say "$name: $e executions, $f findings"
  executions=$((executions + e)) findings=$((findings + f))
done
echo "fuzz: ${#TARGETS[@]} targets, $executions executions, $findings findings"
[ "$findings" = 0 ]
