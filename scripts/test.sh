#!/usr/bin/env bash
# Installs the dependencies, builds granseg and runs the whole test suite (CTest, and the
# Python tests where the module is built).
#   scripts/test.sh                 the release build's tests
#   scripts/test.sh sanitize        then the same under AddressSanitizer + UBSan
#   scripts/test.sh sanitize-only   the sanitizer build's tests alone
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
if [[ "${1:-}" != "sanitize-only" ]]; then
  bash scripts/build.sh
  ctest --preset release -j "$(nproc)"
fi
if [[ "${1:-}" == sanitize || "${1:-}" == sanitize-only ]]; then
  cmake --preset sanitize >/dev/null
  cmake --build --preset sanitize -j "$(nproc)"
  ctest --preset sanitize -j "$(nproc)"
fi
