#!/usr/bin/env bash
# Configures and builds the optimised granseg (build/granseg) with the release preset.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
