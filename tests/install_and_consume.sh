#!/usr/bin/env bash
# `cmake --install` of a build tree into an empty prefix, then what a user does with it:
# the installed granseg runs and plots, Python imports the installed module, and a
# program of its own finds the CMake package and links granseg::granseg.
#   tests/install_and_consume.sh BUILD_DIR
set -euo pipefail
build=$(readlink -f "$1")
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" --strip >/dev/null
echo "installed: $(cd "$prefix" && find . -type f | sort | tr '\n' ' ' | head -c 2000)"
[[ -x $prefix/bin/granseg ]]
[[ -f $prefix/share/granseg/scripts/paraview_state.py ]]
"$prefix/bin/granseg" --version
run=$work/run
"$prefix/bin/granseg" run --out "$run" --set system.width=24 --set base.teeth=3 --set grains.layers=4 \
  --set run.cycles=20 --set run.settle_cycles=2 --set output.profile_every=10 --set output.flow_every=10 --quiet
# The plots with the installed scripts, not the source tree's.
GRANSEG_SOURCE_HIDDEN=1 "$prefix/bin/granseg" plot "$run" >/dev/null
[[ -s $run/figures/com.png ]]
# The page of `granseg view`, installed, and served by the installed binary.
[[ -s $prefix/share/granseg/view/index.html && -s $prefix/share/granseg/view/view.js && -s $prefix/share/granseg/view/view3d.js ]]
"$prefix/bin/granseg" view "$run" --port 0 >"$work/view.out" &
view_pid=$!
for _ in $(seq 50); do grep -q http "$work/view.out" && break; sleep 0.1; done
url=$(grep -o 'http://[0-9.:]*/' "$work/view.out")
curl -sf "$url" | cmp - "$prefix/share/granseg/view/index.html"
curl -sf "${url}api/run?run=" | grep -q '"status":"finished"'
kill -INT "$view_pid"
wait "$view_pid"
PYTHONPATH=$prefix/lib/python3/dist-packages /usr/bin/python3 -c "
import granseg
r = granseg.read_run('$run')
assert r.status == 'finished' and len(r.series) > 0, r
s = granseg.Simulation(set={'system.width': 24, 'base.teeth': 3, 'grains.layers': 4}, seed=1)
s.advance(10)
print('python:', granseg.version(), s.grains, 'grains')
"
cmake -S "$here/consumer" -B "$work/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$work/consumer" >/dev/null
"$work/consumer/consumer"
echo "install and consume: every step passed"
