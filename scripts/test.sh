#!/usr/bin/env bash
# Installs the dependencies, builds granseg and runs the whole test suite (CTest).
# `scripts/test.sh sanitize` runs it again under AddressSanitizer + UBSan.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
ctest --preset release -j "$(nproc)"
if [[ "${1:-}" == "sanitize" ]]; then
  cmake --preset sanitize >/dev/null
  cmake --build --preset sanitize -j "$(nproc)"
  ctest --preset sanitize -j "$(nproc)"
fi
