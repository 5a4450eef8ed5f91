#!/usr/bin/env bash
# End-to-end: build the app (vite build -> build/e2e/dist, apart from the developer's dist/), serve it with `vite preview` on a free loopback port, run the
# headless-Chromium suite (tests/e2e, vitest.e2e.config.ts) against it, and always stop the server.
# Usage: scripts/e2e.sh [--no-build] [vitest args]
#        scripts/e2e.sh [--no-build] --bench [bench args]   the page bench (tests/e2e/bench-page.ts) instead of the suite
# Needs build/wasm/hairtubes.{mjs,wasm} and public/samples (scripts/setup.sh) and /usr/bin/chromium.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

BUILD=1
if [ "${1:-}" = "--no-build" ]; then BUILD=0; shift; fi
BENCH=0
if [ "${1:-}" = "--bench" ]; then BENCH=1; shift; fi

LOG_DIR="$ROOT/build/logs"
DIST="$ROOT/build/e2e/dist"
mkdir -p "$LOG_DIR" "$ROOT/build/e2e"

for need in build/wasm/hairtubes.mjs build/wasm/hairtubes.wasm public/samples/manifest.json; do
  if [ ! -f "$need" ]; then
    echo "e2e: $need is missing; run scripts/setup.sh first" >&2
    exit 1
  fi
done
if [ ! -x /usr/bin/chromium ]; then
  echo "e2e: /usr/bin/chromium is missing (apt-get install chromium)" >&2
  exit 1
fi

if [ "$BUILD" = 1 ]; then
  echo "e2e: vite build"
  if ! npx --no-install vite build --outDir "$DIST" --emptyOutDir >"$LOG_DIR/e2e-vite-build.log" 2>&1; then
    tail -n 40 "$LOG_DIR/e2e-vite-build.log" >&2
    echo "e2e: FAILED: vite build (log: build/logs/e2e-vite-build.log)" >&2
    exit 1
  fi
fi

PORT="$(node -e 'const s=require("net").createServer();s.listen(0,"127.0.0.1",()=>{console.log(s.address().port);s.close();});')"
URL="http://127.0.0.1:$PORT/"

# The server runs in its own process group so it (and npx's child) can be stopped together, and only it.
set -m
npx --no-install vite preview --outDir "$DIST" --port "$PORT" --strictPort --host 127.0.0.1 >"$LOG_DIR/e2e-preview.log" 2>&1 &
SERVER_PID=$!
set +m
stop_server() {
  if kill -0 "$SERVER_PID" 2>/dev/null; then
    kill -TERM -- "-$SERVER_PID" 2>/dev/null || kill -TERM "$SERVER_PID" 2>/dev/null || true
    for _ in 1 2 3 4 5 6 7 8 9 10; do kill -0 "$SERVER_PID" 2>/dev/null || break; sleep 0.2; done
    kill -KILL -- "-$SERVER_PID" 2>/dev/null || true
  fi
}
trap stop_server EXIT INT TERM

for _ in $(seq 1 100); do
  if curl -fs -o /dev/null "$URL"; then break; fi
  if ! kill -0 "$SERVER_PID" 2>/dev/null; then
    cat "$LOG_DIR/e2e-preview.log" >&2
    echo "e2e: FAILED: vite preview exited" >&2
    exit 1
  fi
  sleep 0.2
done
if ! curl -fsS -o /dev/null "$URL"; then
  cat "$LOG_DIR/e2e-preview.log" >&2
  echo "e2e: FAILED: vite preview did not answer on $URL" >&2
  exit 1
fi

echo "e2e: serving $URL"
rc=0
if [ "$BENCH" = 1 ]; then
  HAIRTUBES_E2E_URL="$URL" npx --no-install tsx tests/e2e/bench-page.ts "$@" || rc=$?
  exit "$rc"
fi
HAIRTUBES_E2E_URL="$URL" bash scripts/suites.sh e2e "$@" || rc=$?
exit "$rc"
