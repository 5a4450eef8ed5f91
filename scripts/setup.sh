#!/usr/bin/env bash
# Bring a checkout to a buildable, testable state; every npm entry point runs this first.
# Idempotent: each step is skipped when its output is already up to date (a warm run takes well under 5 s).
#   1. Debian packages (installed with apt-get when root, otherwise the exact command is printed)
#   2. npm ci, when node_modules is missing or older than package-lock.json
#   3. native build  -> build/native (core, gtest suite, bench, make_fixtures, make_samples); then fixtures ->
#      build/fixtures and the app's samples -> public/samples
#   4. wasm build    -> build/wasm/hairtubes.{mjs,wasm}
#   5. the parameter schema -> build/generated/params.schema.json (from the wasm core, for the app and tests)
#   6. with --fuzz or --fuzz-only: the libFuzzer targets -> build/fuzz (clang-14 and libclang-rt-14-dev, the
#      Debian packages only this step needs; scripts/fuzz.sh runs them)
# Usage: scripts/setup.sh [--native-only | --wasm-only | --fuzz-only] [--fuzz] [--no-browser] [--quiet] [--verbose]
# Tool output goes to build/logs/<step>.log and is shown when a step fails (--verbose streams it instead).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

DO_NATIVE=1 DO_WASM=1 DO_FUZZ=0 DO_BASE=1 BROWSER=1 QUIET=0 VERBOSE=0
for arg in "$@"; do
  case "$arg" in
    --native-only) DO_WASM=0 ;;
    --wasm-only) DO_NATIVE=0 ;;
    --fuzz) DO_FUZZ=1 ;;
    --fuzz-only) DO_NATIVE=0; DO_WASM=0; DO_FUZZ=1; DO_BASE=0 ;;
    --no-browser) BROWSER=0 ;;
    --quiet) QUIET=1 ;;
    --verbose) VERBOSE=1 ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "setup: unknown option '$arg' (try --help)" >&2; exit 2 ;;
  esac
done

# Debian's emcc needs Debian's acorn (node-acorn), which lives outside Node's default search path.
export NODE_PATH="/usr/share/nodejs${NODE_PATH:+:$NODE_PATH}"

# Every compiler call goes through ccache (g++, em++ and clang++ alike). Its cache lives outside the checkout
# (~/.cache/ccache unless CCACHE_DIR says otherwise), and paths under the checkout are hashed relative to it, so a
# fresh clone of the same sources compiles nothing that this machine has compiled before. The cache never changes
# what is built: a miss compiles exactly as without it.
export CCACHE_BASEDIR="$ROOT"
LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)

# The one list of system packages the project needs.
DEB_PACKAGES=(emscripten libeigen3-dev libspectra-dev nlohmann-json3-dev googletest libgtest-dev cmake ninja-build g++ ccache)
BROWSER_PACKAGES=(chromium)
FUZZ_PACKAGES=(clang-14 libclang-rt-14-dev cmake ninja-build libeigen3-dev libspectra-dev nlohmann-json3-dev ccache)
FUZZ_DIR="$ROOT/build/fuzz"
NATIVE_DIR="$ROOT/build/native"

LOG_DIR="$ROOT/build/logs"
NATIVE_DIR="$ROOT/build/native"
WASM_DIR="$ROOT/build/wasm"
FIXTURES_DIR="$ROOT/build/fixtures"
SAMPLES_DIR="$ROOT/public/samples"

# Each line says how long setup has run (bash's SECONDS), so a slow step shows in any log.
say() { if [ "$QUIET" = 0 ]; then echo "setup: [${SECONDS} s] $*"; fi; }

# run <step-name> <command...>: run a tool, logging its output; on failure show the log tail and stop.
run() {
  local name="$1"; shift
  mkdir -p "$LOG_DIR"
  local log="$LOG_DIR/$name.log"
  local rc=0
  if [ "$VERBOSE" = 1 ]; then
    set +e; "$@" 2>&1 | tee "$log"; rc=${PIPESTATUS[0]}; set -e
  else
    "$@" >"$log" 2>&1 || rc=$?
  fi
  if [ "$rc" != 0 ]; then
    if [ "$VERBOSE" = 0 ]; then tail -n 60 "$log" >&2; fi
    echo "setup: FAILED: $name (exit $rc; full log: ${log#"$ROOT"/})" >&2
    exit "$rc"
  fi
}

# --- 1. Debian packages --------------------------------------------------------------------------------------
wanted=()
if [ "$DO_BASE" = 1 ]; then wanted+=("${DEB_PACKAGES[@]}"); fi
if [ "$DO_BASE" = 1 ] && [ "$BROWSER" = 1 ]; then wanted+=("${BROWSER_PACKAGES[@]}"); fi
if [ "$DO_FUZZ" = 1 ]; then wanted+=("${FUZZ_PACKAGES[@]}"); fi
missing=()
if command -v dpkg-query >/dev/null 2>&1; then
  for pkg in "${wanted[@]}"; do
    status="$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)"
    if [ "$status" != "install ok installed" ]; then missing+=("$pkg"); fi
  done
else
  echo "setup: dpkg-query not found; assuming these are installed: ${wanted[*]}" >&2
fi
if [ "${#missing[@]}" -gt 0 ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    say "installing Debian packages: ${missing[*]}"
    run apt-get-update apt-get update
    run apt-get-install env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
  else
    echo "Missing Debian packages: ${missing[*]}" >&2
    echo "sudo apt-get install -y --no-install-recommends ${missing[*]}" >&2
    exit 1
  fi
else
  say "Debian packages present"
fi

# --- 2. npm dependencies -------------------------------------------------------------------------------------
if [ "$DO_BASE" = 0 ]; then
  :  # --fuzz-only needs no npm packages
elif [ -L node_modules ]; then
  # A worktree borrowing another checkout's node_modules: npm ci would empty that checkout's copy.
  say "npm dependencies: node_modules links to $(readlink node_modules); left alone"
elif [ ! -f node_modules/.package-lock.json ] || [ node_modules/.package-lock.json -ot package-lock.json ]; then
  say "npm ci"
  run npm-ci npm ci --no-audit --no-fund
else
  say "npm dependencies up to date"
fi

# configure_if_needed <name> <build-dir> <command...>: configure only a build dir that was never (fully) configured.
# Afterwards Ninja re-runs CMake by itself when a CMakeLists.txt changes or a globbed source appears.
configure_if_needed() {
  local name="$1" dir="$2"; shift 2
  if [ ! -f "$dir/CMakeCache.txt" ] || [ ! -f "$dir/build.ninja" ]; then
    say "$name: configure"
    run "$name-configure" "$@"
  fi
}

# generate <generator> <out-dir> <label>: run a generator from build/native into out-dir, only when it was rebuilt
# since its last run (a stamp file).
generate() {
  local bin="$NATIVE_DIR/$1" dir="$2" stamp="$2/.stamp"
  if [ ! -x "$bin" ]; then
    echo "setup: FAILED: the native build made no ${bin#"$ROOT"/}" >&2
    exit 1
  fi
  if [ ! -f "$stamp" ] || [ "$stamp" -ot "$bin" ]; then
    say "native: $3"
    mkdir -p "$dir"
    run "$1" "$bin" "$dir"
    touch "$stamp"
  fi
}

# --- 3. native build -----------------------------------------------------------------------------------------
if [ "$DO_NATIVE" = 1 ]; then
  configure_if_needed native "$NATIVE_DIR" \
    cmake -S wasm -B "$NATIVE_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release "${LAUNCHER[@]}"
  say "native: build"
  run native-build cmake --build "$NATIVE_DIR" -j2
  generate make_fixtures "$FIXTURES_DIR" "fixtures -> build/fixtures"
  generate make_adversarial "$FIXTURES_DIR/adversarial" "adversarial corpus -> build/fixtures/adversarial"
  generate make_samples "$SAMPLES_DIR" "samples -> public/samples"  # the app's sample grooms (git-ignored)
fi

# --- 4. wasm build -------------------------------------------------------------------------------------------
if [ "$DO_WASM" = 1 ]; then
  configure_if_needed wasm "$WASM_DIR" \
    emcmake cmake -S wasm -B "$WASM_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release "${LAUNCHER[@]}"
  say "wasm: build"
  run wasm-build cmake --build "$WASM_DIR" -j2
fi

# --- 4b. the CLI bundle -> build/cli/main.mjs ------------------------------------------------------------------
# cli/bin.mjs runs it while it is newer than its sources (else the TypeScript through tsx, half a second slower to
# start: the suites start the CLI a few hundred times). Rebuilt every time: it takes well under a second.
if [ "$DO_WASM" = 1 ]; then
  say "cli: bundle -> build/cli/main.mjs"
  run cli-bundle node scripts/build-cli.mjs
fi

# --- 5. the core's parameter schema -> build/generated/params.schema.json --------------------------------------
# Pipeline.schema() as `hairtubes params --json` prints it: the app and the tests import it (web/core/coreSchema.ts),
# so the page knows every parameter's range and default before a worker has started.
SCHEMA_FILE="$ROOT/build/generated/params.schema.json"
if [ "$DO_WASM" = 1 ] && { [ ! -f "$SCHEMA_FILE" ] || [ "$SCHEMA_FILE" -ot "$WASM_DIR/hairtubes.wasm" ]; }; then
  say "schema: build/generated/params.schema.json"
  mkdir -p "$(dirname "$SCHEMA_FILE")"
  run params-schema sh -c 'node cli/bin.mjs params --json > "$1.tmp" && mv "$1.tmp" "$1"' _ "$SCHEMA_FILE"
fi

# --- 6. libFuzzer targets -> build/fuzz ------------------------------------------------------------------------
# FUZZ_QUICK=1 (scripts/fuzz.sh --quick, npm test): build/fuzz-quick, whose params and pipeline targets link the
# uninstrumented rest of the core from the native build (which then must exist).
if [ "$DO_FUZZ" = 1 ]; then
  if [ "${FUZZ_QUICK:-0}" = 1 ]; then
    if [ ! -f "$NATIVE_DIR/libhairtubes_core.a" ]; then
      echo "setup: FAILED: the quick fuzz build links build/native/libhairtubes_core.a: run scripts/setup.sh first" >&2
      exit 1
    fi
    FUZZ_DIR="$ROOT/build/fuzz-quick"
    fuzz_native=(-DHT_FUZZ_NATIVE_CORE="$NATIVE_DIR/libhairtubes_core.a")
  else
    fuzz_native=()
  fi
  configure_if_needed fuzz "$FUZZ_DIR" \
    cmake -S wasm -B "$FUZZ_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++-14 "${LAUNCHER[@]}" \
    -DHAIRTUBES_FUZZ=ON "${fuzz_native[@]+"${fuzz_native[@]}"}"
  say "fuzz: build (${FUZZ_DIR#"$ROOT"/})"
  run fuzz-build cmake --build "$FUZZ_DIR" -j2
fi
