#!/usr/bin/env bash
# The browser end-to-end test (web/e2e/run.mjs) on web/dist/: builds it with web/build.sh and the test's probe
# (feature e2e-probe) unless E2E_REUSE_DIST=1 and a probe build exists there, installs playwright-core (npm ci, no browser download) when missing, and passes
# the native `impedance-lab bench` figure when a release binary exists (the wasm/native ratio is reported;
# E2E_REQUIRE_BENCH_RATIO=1 makes below 50 % a failure).
# Needs Debian chromium (apt-get install chromium); exits non-zero when a check fails.
set -euo pipefail
cd "$(dirname "$0")/.."
TARGET_DIR=${CARGO_TARGET_DIR:-$PWD/target}

if [ "${E2E_REUSE_DIST:-0}" = 1 ] && [ -f web/dist/impedance_lab_bg.wasm ] \
  && grep -qw e2e-probe web/dist/FEATURES 2>/dev/null; then
  echo "== reusing web/dist"
else
  [ "${E2E_REUSE_DIST:-0}" = 1 ] && echo "note: web/dist is not a build with the e2e-probe feature: rebuilding" >&2
  WEB_FEATURES=e2e-probe bash web/build.sh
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

# the Panda page's figure against the native engine on the same model (reported)
panda=../shared/assets/menagerie_models/franka_emika_panda/scene.xml
if [ -z "${NATIVE_PANDA_STEPS_PER_S:-}" ] && [ -x "$TARGET_DIR/release/impedance-lab" ] && [ -f "$panda" ]; then
  line=$("$TARGET_DIR/release/impedance-lab" bench "$panda" --steps 20000)
  echo "native Panda $line"
  NATIVE_PANDA_STEPS_PER_S=$(echo "$line" | sed -n 's/.*: \([0-9]*\) steps\/s.*/\1/p')
  export NATIVE_PANDA_STEPS_PER_S
fi

node web/e2e/run.mjs
