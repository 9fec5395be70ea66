#!/usr/bin/env bash
# The browser end-to-end test (web/e2e/run.mjs) on web/dist/: builds it with web/build.sh unless
# E2E_REUSE_DIST=1 and it exists, installs playwright-core (npm ci, no browser download) when missing, and passes
# the native `impedance-lab bench` figure when a release binary exists (the wasm/native ratio is reported;
# E2E_REQUIRE_BENCH_RATIO=1 makes below 50 % a failure).
# Needs Debian chromium (apt-get install chromium); exits non-zero when a check fails.
set -euo pipefail
cd "$(dirname "$0")/.."
TARGET_DIR=${CARGO_TARGET_DIR:-$PWD/target}

if [ "${E2E_REUSE_DIST:-0}" = 1 ] && [ -f web/dist/impedance_lab_bg.wasm ]; then
  echo "== reusing web/dist"
else
  bash web/build.sh
fi

if [ ! -d web/e2e/node_modules/playwright-core ]; then
  (cd web/e2e && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund)
fi

if [ -z "${NATIVE_STEPS_PER_S:-}" ] && [ -x "$TARGET_DIR/release/impedance-lab" ]; then
  line=$("$TARGET_DIR/release/impedance-lab" bench --steps 100000)
  echo "native $line"
  NATIVE_STEPS_PER_S=$(echo "$line" | sed -n 's/.*: \([0-9]*\) steps\/s.*/\1/p')
  export NATIVE_STEPS_PER_S
fi

node web/e2e/run.mjs
