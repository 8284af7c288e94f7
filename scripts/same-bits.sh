#!/usr/bin/env bash
# Shows that two granseg builds compute the same trajectories, bit for bit: five small
# systems (2D walls, 2D periodic, 3D cylinder, 3D box with linear grooves, and a
# separator with a feed and outlets), each at 1 and 2 threads, run by both; their
# series.csv must be byte-identical and their final checkpoints must hold the same
# grain state (scripts/checkpoint_state.py).
#
#   bash scripts/same-bits.sh OLD [NEW]
#
# OLD and NEW are granseg binaries or git revisions (a revision is built in a temporary
# worktree with the release preset). NEW defaults to build/granseg. Exit status 0 when
# every run matches, 1 otherwise.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/granseg-same-bits-XXXXXX")
trap 'git -C "$root" worktree prune >/dev/null 2>&1 || true; rm -rf "$work"' EXIT

binary_of() {  # a binary path, or a revision to build
  if [[ -x "$1" && -f "$1" ]]; then readlink -f "$1"; return; fi
  local rev=$1 tree="$work/tree-$(git -C "$root" rev-parse --short "$1")"
  git -C "$root" worktree add --detach "$tree" "$rev" >/dev/null 2>&1
  cmake -S "$tree" -B "$tree/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DGRANSEG_TESTS=OFF \
    -DGRANSEG_BENCH=OFF >/dev/null
  cmake --build "$tree/build" --target granseg -j "$(nproc)" >/dev/null
  echo "$tree/build/granseg"
}

old=$(binary_of "$1")
new=$(binary_of "${2:-$root/build/granseg}")

common="--set run.settle_cycles=4 --set output.series_every=0.5 --set output.profile_every=10
  --set output.flow_every=10 --set output.snapshot_every=10 --set output.checkpoint_every=15 --quiet"
declare -A systems=(
  [walls2d]="--set system.width=36 --set base.teeth=4 --set grains.layers=6 --set grains.large.diameter=1.4
    --set run.cycles=40"
  [periodic2d]="--set system.width=36 --set system.sides=periodic --set base.teeth=4 --set grains.layers=6
    --set run.cycles=40"
  [cylinder3d]="--set system.dimension=3 --set system.geometry=cylinder --set system.width=16
    --set system.height=30 --set base.tooth_width=4 --set grains.layers=3 --set grains.large.diameter=1.5
    --set grains.large.fraction=0.33 --set contact.transverse=false --set run.cycles=20"
  [box3d]="--set system.dimension=3 --set system.width=16 --set system.depth=6 --set system.height=30
    --set base.teeth=4 --set grains.layers=3 --set run.cycles=16"
  [separator]="--set system.width=36 --set base.teeth=4 --set grains.layers=4 --set grains.large.diameter=1.4
    --set feed.x=[16,20] --set feed.rate=4 --set outlets.0.wall=left --set outlets.0.z=[3,6]
    --set outlets.1.wall=right --set outlets.1.z=[1.5,3]
    --set run.cycles=40"
)

failed=0
for name in walls2d periodic2d cylinder3d box3d separator; do
  for threads in 1 2; do
    for side in old new; do
      bin=$old; [[ $side == new ]] && bin=$new
      # shellcheck disable=SC2086
      "$bin" run ${systems[$name]} $common --threads "$threads" --out "$work/$side-$name-$threads"
    done
    a="$work/old-$name-$threads" b="$work/new-$name-$threads"
    sa=$(/usr/bin/python3 "$root/scripts/checkpoint_state.py" "$a/checkpoint/state.bin" --grains)
    sb=$(/usr/bin/python3 "$root/scripts/checkpoint_state.py" "$b/checkpoint/state.bin" --grains)
    rows=$(($(wc -l <"$a/series.csv") - 1))
    if cmp -s "$a/series.csv" "$b/series.csv" && [[ $sa == "$sb" ]]; then
      echo "same bits: $name, $threads thread(s): series.csv ($rows rows) and final state (${sa#* } grains)"
    else
      echo "DIFFERENT: $name, $threads thread(s): series.csv $(cmp -s "$a/series.csv" "$b/series.csv" && echo same \
        || echo differs), state ${sa%% *} vs ${sb%% *}"
      failed=1
    fi
  done
done
exit $failed
