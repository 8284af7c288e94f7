#!/usr/bin/env bash
# granseg vs LAMMPS (GRANULAR package) on the paper's 2D sawtooth system with the same
# contact law (linear spring k = 100, the paper's damping and transverse force, dt 0.005),
# measured side by side in one go; the LAMMPS input is bench/lammps/in.saw2d.
#   bench/compare-lammps.sh [STEPS] [THREADS...]        (default 50000 steps, 1 thread)
# Prints each code's ns per particle-step over the timed steps and their ratio. With
# GRANSEG_COMPARE_REPEATS=R the two codes run alternately R times at each thread count and
# the figures are the medians, the ratio the median of the R pairs' ratios: on a shared
# machine one code alone can drift by more than the difference of two runs.
# One-core runs of both codes are pinned to the same CPU (the last one, or
# GRANSEG_BENCH_CPU): the CPUs of a virtual machine can run the same work at different
# speeds.
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-50000}
shift || true
threads=("${@:-1}")
inputs=bench/lammps
command -v lmp >/dev/null || { export DEBIAN_FRONTEND=noninteractive; apt-get update -qq; apt-get install -y -qq lammps; }
[[ -x build/granseg ]] || bash scripts/build.sh
cpu=${GRANSEG_BENCH_CPU:-$(( $(nproc) - 1 ))}
pin=()
command -v taskset >/dev/null && pin=(taskset -c "$cpu")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

/usr/bin/python3 "$inputs/make_saw2d.py" 1440 12345 > "$work/data.saw2d"
run_lammps() {  # $1 = MPI ranks
  local log="$work/lammps-$1.log" cmd=("${pin[@]}" lmp)
  [[ $1 == 1 ]] || cmd=(mpirun -np "$1" --oversubscribe --allow-run-as-root lmp)
  "${cmd[@]}" -in "$inputs/in.saw2d" -var data "$work/data.saw2d" -var steps "$steps" -log "$log" -screen none
  # The timed segment is the last run: "Loop time of T on P procs for N steps with A atoms".
  local t
  t=$(grep "^Loop time of" "$log" | tail -1 | awk '{print $4}')
  awk -v t="$t" -v n="$steps" 'BEGIN { printf "%.1f\n", t / (1440 * n) * 1e9 }'
}
run_granseg() {  # $1 = threads
  local p=()
  [[ $1 == 1 ]] && p=("${pin[@]}")
  "${p[@]}" build/granseg bench --system saw2d --threads "$1" --steps "$steps" --warmup 14000 --json \
    --set contact.law=linear --set contact.stiffness=100 --set run.dt=0.005 |
    /usr/bin/python3 -c 'import json,sys; print("%.1f" % json.loads(sys.stdin.readline())["ns_per_particle_step"])'
}
printf "%-34s %12s\n" "system saw2d, $steps timed steps" "ns/particle-step"
[[ ${#pin[@]} -gt 0 ]] && echo "(one-core runs on CPU $cpu)"
repeats=${GRANSEG_COMPARE_REPEATS:-1}
[[ $repeats =~ ^[1-9][0-9]*$ ]] || { echo "compare-lammps: GRANSEG_COMPARE_REPEATS must be a positive integer" >&2; exit 2; }
median() { tr ' ' '\n' | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2) }'; }
for t in "${threads[@]}"; do
  ls=() gs=() rs=()
  for ((r = 1; r <= repeats; ++r)); do
    l=$(run_lammps "$t")
    g=$(run_granseg "$t")
    ls+=("$l") gs+=("$g") rs+=("$(awk -v l="$l" -v g="$g" 'BEGIN { printf "%.3f", l / g }')")
    ((repeats > 1)) && printf "  %d thread(s), pair %d: LAMMPS %s, granseg %s, %sx\n" "$t" "$r" "$l" "$g" "${rs[-1]}"
  done
  label=""
  ((repeats > 1)) && label=" (median of $repeats)"
  printf "%-34s %12s\n" "LAMMPS, $t MPI rank(s)$label" "$(echo "${ls[*]}" | median)" \
    "granseg, $t thread(s)$label" "$(echo "${gs[*]}" | median)"
  printf "%-34s %12.2fx\n" "speed-up at $t (LAMMPS / granseg)$label" "$(echo "${rs[*]}" | median)"
done
