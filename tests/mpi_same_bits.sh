#!/usr/bin/env bash
# One system over MPI ranks gives the bits of one process: small 2D walls, 2D periodic
# and 3D cylinder systems run by one plain process and under mpirun -np 2, 3 and 4 must
# write the same series.csv, byte for byte, and end in the same grain state (their last
# checkpoints, scripts/checkpoint_state.py); a run stopped on 3 ranks and resumed on 2
# must equal the uninterrupted one; a decomposition finer than the cell columns, and the
# separator, are refused with exit code 2; an unstable run ends the job with exit code 3;
# run.json records the ranks.
#
#   bash tests/mpi_same_bits.sh GRANSEG_BINARY
#
# Skips (exit 77) when mpirun is not installed.
set -euo pipefail
bin=$(readlink -f "$1")
root=$(cd "$(dirname "$0")/.." && pwd)
if ! command -v mpirun >/dev/null; then
  echo "SKIP: mpirun not found (scripts/install-deps.sh installs openmpi-bin)"
  exit 77
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/granseg-mpi-bits-XXXXXX")
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
export OMP_WAIT_POLICY=passive
mpi() { mpirun --oversubscribe -np "$1" "${@:2}"; }

common="--set run.settle_cycles=1 --set output.series_every=0.5 --set output.profile_every=10
  --set output.flow_every=10 --set output.snapshot_every=10 --set output.checkpoint_every=5 --quiet --threads 1"
declare -A systems=(
  [walls2d]="--set system.width=36 --set base.teeth=4 --set grains.layers=6 --set grains.large.diameter=1.4
    --set run.cycles=6"
  [periodic2d]="--set system.width=36 --set system.sides=periodic --set base.teeth=4 --set grains.layers=6
    --set run.cycles=6"
  [cylinder3d]="--set system.dimension=3 --set system.geometry=cylinder --set system.width=16
    --set system.height=30 --set base.tooth_width=4 --set grains.layers=2 --set grains.large.diameter=1.5
    --set grains.large.fraction=0.33 --set contact.transverse=false --set run.cycles=4"
)

state() { /usr/bin/python3 "$root/scripts/checkpoint_state.py" "$1/checkpoint/state.bin" --grains; }
failed=0
same() {  # same NAME-OF-CASE DIR-A DIR-B
  local sa sb
  sa=$(state "$2") sb=$(state "$3")
  if cmp -s "$2/series.csv" "$3/series.csv" && [[ $sa == "$sb" ]]; then
    echo "same bits: $1: series.csv ($(($(wc -l <"$2/series.csv") - 1)) rows) and final state (${sa#* } grains)"
  else
    echo "DIFFERENT: $1: series.csv $(cmp -s "$2/series.csv" "$3/series.csv" && echo same || echo differs)," \
      "state ${sa%% *} vs ${sb%% *}"
    failed=1
  fi
}

for name in walls2d periodic2d cylinder3d; do
  # shellcheck disable=SC2086
  "$bin" run ${systems[$name]} $common --out "$work/$name-1"
  for n in 2 3 4; do
    # shellcheck disable=SC2086
    mpi "$n" "$bin" run ${systems[$name]} $common --out "$work/$name-$n"
    same "$name on $n ranks" "$work/$name-1" "$work/$name-$n"
  done
  # shellcheck disable=SC2086
  mpi 1 "$bin" run ${systems[$name]} $common --out "$work/$name-mpi1"
  same "$name under mpirun -np 1" "$work/$name-1" "$work/$name-mpi1"
done
# Rank 0 writes the snapshots, their collection and the geometry as one process does.
for name in walls2d cylinder3d; do
  if diff -r "$work/$name-1/snapshots" "$work/$name-4/snapshots" >/dev/null &&
    diff -r "$work/$name-1/geometry" "$work/$name-4/geometry" >/dev/null; then
    echo "same files: $name on 4 ranks: snapshots/ ($(ls "$work/$name-4/snapshots" | wc -l) files) and geometry/"
  else
    echo "DIFFERENT: $name on 4 ranks: snapshots/ or geometry/"; failed=1
  fi
done
grep -q '"mpi_ranks": 4' "$work/walls2d-4/run.json" || { echo "run.json lacks mpi_ranks = 4"; failed=1; }

# Stopped on 3 ranks at cycle 3, resumed on 2 for the last 3: the uninterrupted run's bits.
# shellcheck disable=SC2086
mpi 3 "$bin" run ${systems[walls2d]} $common --set run.cycles=3 --out "$work/walls2d-split"
mpi 2 "$bin" resume "$work/walls2d-split" --cycles 3 --quiet --threads 1
same "walls2d stopped on 3 ranks, resumed on 2" "$work/walls2d-1" "$work/walls2d-split"

# ends_with CODE PATTERN WHAT NAME ARGS...: `granseg ARGS` on 2 ranks exits with CODE and
# its stderr matches PATTERN.
ends_with() {
  local want=$1 pattern=$2 what=$3 name=$4 code
  shift 4
  set +e
  mpi 2 "$bin" "$@" --out "$work/$name" 2>"$work/$name.err"
  code=$?
  set -e
  if [[ $code != "$want" ]] || ! grep -q "$pattern" "$work/$name.err"; then
    echo "$what: exit $code, expected $want and \"$pattern\""; cat "$work/$name.err"; failed=1
  else
    echo "$what: exit $code, \"$pattern\""
  fi
}
# Refused as bad input: more ranks than cell columns along x, and the separator.
# shellcheck disable=SC2086
ends_with 2 "cell columns along x" "a box of one cell column on 2 ranks" narrow \
  run --set system.width=2 --set base.teeth=1 --set grains.layers=2 $common
# shellcheck disable=SC2086
ends_with 2 "one process only" "the separator on 2 ranks" sep \
  run --set system.width=36 --set feed.x=[16,20] --set feed.rate=4 --set outlets.0.wall=left \
  --set outlets.0.z=[3,6] $common
# A rank that fails ends the job with the failure's exit code and says which rank.
# shellcheck disable=SC2086
ends_with 3 "rank [01] of 2: unstable" "an unstable run on 2 ranks" unstable \
  run ${systems[walls2d]} $common --set contact.gamma_n=5000
exit $failed
