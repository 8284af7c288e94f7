#!/usr/bin/env bash
# Installs the dependencies, builds granseg and runs the main job: the paper's Fig. 2
# experiment in its quick form (a narrower container, fewer cycles and runs), then
# draws its figures and says where they are.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
out=runs/quickstart
build/granseg paper fig2 --quick --out "$out"
echo
echo "granseg quickstart: outputs in $out (run directories, mean/, figures/*.png)"
ls "$out"/figures/*.png 2>/dev/null || true
