#!/usr/bin/env bash
# CTest entry of the browser test (view_test.mjs): skips (exit 77) only when Node.js or
# Chromium is missing; installs playwright-core from package-lock.json (npm ci) when
# node_modules is absent. Usage: run_view_tests.sh GRANSEG_BINARY
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
binary=$1
chromium=${CHROMIUM:-/usr/bin/chromium}
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "SKIP: Node.js and npm are not installed (scripts/install-deps.sh installs them)"
  exit 77
fi
if [[ ! -x $chromium ]]; then
  echo "SKIP: no Chromium at $chromium (apt-get install chromium; scripts/install-deps.sh does)"
  exit 77
fi
cd "$here"
if [[ ! -d node_modules/playwright-core ]]; then
  npm ci --no-audit --no-fund --loglevel=error
fi
export OMP_WAIT_POLICY=passive CHROMIUM=$chromium
exec node view_test.mjs "$binary"
