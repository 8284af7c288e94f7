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
grep -q '"mpi_ranks": 4' "$work/walls2d-4/run.json" || { echo "run.json lacks mpi_ranks = 4"; failed=1; }

# Stopped on 3 ranks at cycle 3, resumed on 2 for the last 3: the uninterrupted run's bits.
# shellcheck disable=SC2086
mpi 3 "$bin" run ${systems[walls2d]} $common --set run.cycles=3 --out "$work/walls2d-split"
mpi 2 "$bin" resume "$work/walls2d-split" --cycles 3 --quiet --threads 1
same "walls2d stopped on 3 ranks, resumed on 2" "$work/walls2d-1" "$work/walls2d-split"

# Refused: more ranks than cell columns along x, and the separator.
set +e
mpi 2 "$bin" run --set system.width=2 --set base.teeth=1 --set grains.layers=2 $common --out "$work/narrow" \
  2>"$work/narrow.err"
code=$?
set -e
if [[ $code != 2 ]] || ! grep -q "cell columns along x" "$work/narrow.err"; then
  echo "a box too narrow for 2 ranks: exit $code, expected 2 with a message"; cat "$work/narrow.err"; failed=1
else
  echo "refused as bad input: 2 ranks on a box of one cell column"
fi
set +e
mpi 2 "$bin" run --set system.width=36 --set feed.x=[16,20] --set feed.rate=4 --set outlets.0.wall=left \
  --set outlets.0.z=[3,6] $common --out "$work/sep" 2>"$work/sep.err"
code=$?
set -e
if [[ $code != 2 ]] || ! grep -q "one process only" "$work/sep.err"; then
  echo "the separator on 2 ranks: exit $code, expected 2 with a message"; cat "$work/sep.err"; failed=1
else
  echo "refused as bad input: the separator on 2 ranks"
fi
# A rank that fails ends the job with the failure's exit code and says which rank.
set +e
# shellcheck disable=SC2086
mpi 2 "$bin" run ${systems[walls2d]} $common --set contact.gamma_n=5000 --out "$work/unstable" 2>"$work/unstable.err"
code=$?
set -e
if [[ $code != 3 ]] || ! grep -q "rank [01] of 2: unstable" "$work/unstable.err"; then
  echo "an unstable run on 2 ranks: exit $code, expected 3 naming the rank"; cat "$work/unstable.err"; failed=1
else
  echo "an unstable run on 2 ranks ends the job with exit code 3, naming the rank"
fi
exit $failed
