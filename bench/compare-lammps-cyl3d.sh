#!/usr/bin/env bash
# granseg vs LAMMPS (GRANULAR package) on the grooved cylinder of `granseg bench --system
# cyl3d` (diameter 60, 18 466 moving spheres, linear k = 100, dt = 0.005), measured side
# by side; the LAMMPS input is bench/lammps/in.cyl3d.
#   bench/compare-lammps-cyl3d.sh [--run-in-only] [THREADS...]      (default threads: 1 2)
# Prints ns per moving grain-step over 2000 timed steps for each code and their ratio.
#
# LAMMPS models the grooved base as about 124 000 frozen grains, granseg as 220 rings
# (tori), so the figures are per moving grain-step. LAMMPS's settling and run-in (3000 +
# 10 000 steps, several minutes) run once, on every core; the restart after them is kept
# in $GRANSEG_LAMMPS_CYL3D (default build/lammps-cyl3d), and each timed run starts from it.
# --run-in-only stops after that step, so the timed part can run later on a quiet
# machine. granseg warms up from its own initial state for 20 000 steps (10 000 settling
# with a drag, as LAMMPS's `fix viscous`, then 10 000 driven: the same 20 driven cycles).
# One-core runs of both codes are pinned to the same CPU (GRANSEG_BENCH_CPU, default the
# last one).
set -euo pipefail
cd "$(dirname "$0")/.."
run_in_only=0
if [[ ${1:-} == --run-in-only ]]; then run_in_only=1; shift; fi
if [[ $# -gt 0 ]]; then threads=("$@"); else threads=(1 2); fi
inputs=bench/lammps
command -v lmp >/dev/null || { export DEBIAN_FRONTEND=noninteractive; apt-get update -qq; apt-get install -y -qq lammps; }
[[ -x build/granseg ]] || bash scripts/build.sh
cpu=${GRANSEG_BENCH_CPU:-$(( $(nproc) - 1 ))}
pin=()
command -v taskset >/dev/null && pin=(taskset -c "$cpu")
mpi=(mpirun --oversubscribe --allow-run-as-root)
work=${GRANSEG_LAMMPS_CYL3D:-build/lammps-cyl3d}
mkdir -p "$work"
steps=2000
moving=18466

restart="$work/runin.restart"
if [[ ! -f $restart ]]; then
  echo "LAMMPS settling and run-in (13 000 steps on $(nproc) ranks, untimed) into $work ..."
  /usr/bin/python3 "$inputs/make_cyl3d.py" 2024 > "$work/data.cyl3d"
  "${mpi[@]}" -np "$(nproc)" lmp -in "$inputs/in.cyl3d" -var data "$work/data.cyl3d" -var steps 0 -var save 1 \
    -var restart "$restart.tmp" -log "$work/runin.log" -screen none
  mv "$restart.tmp" "$restart"
fi
(( run_in_only )) && { echo "run-in kept at $restart"; exit 0; }

run_lammps() {  # $1 = MPI ranks; prints ns per moving grain-step
  local log="$work/timed-$1.log" cmd=("${pin[@]}" lmp)
  [[ $1 == 1 ]] || cmd=("${mpi[@]}" -np "$1" lmp)
  "${cmd[@]}" -in "$inputs/in.cyl3d" -var timed 1 -var restart "$restart" -var steps "$steps" -log "$log" -screen none
  local t
  t=$(grep "^Loop time of" "$log" | tail -1 | awk '{print $4}')
  awk -v t="$t" -v n="$steps" -v m="$moving" 'BEGIN { printf "%.1f\n", t / (m * n) * 1e9 }'
}
run_granseg() {  # $1 = threads
  local p=()
  [[ $1 == 1 ]] && p=("${pin[@]}")
  "${p[@]}" build/granseg bench --system cyl3d --threads "$1" --steps "$steps" --warmup 20000 --json \
    --set contact.law=linear --set contact.stiffness=100 --set run.dt=0.005 --set run.settle_drag=2 |
    /usr/bin/python3 -c 'import json,sys; r=json.loads(sys.stdin.readline()); print("%.1f %d" % (r["ns_per_particle_step"], r["grains"]))'
}
printf "%-40s %14s\n" "cyl3d (diameter 60), $steps timed steps" "ns/moving-grain-step"
[[ ${#pin[@]} -gt 0 ]] && echo "(one-core runs on CPU $cpu)"
for t in "${threads[@]}"; do
  l=$(run_lammps "$t")
  read -r g n <<<"$(run_granseg "$t")"
  printf "%-40s %14s\n" "LAMMPS, $t MPI rank(s), $moving grains" "$l" "granseg, $t thread(s), $n grains" "$g"
  awk -v l="$l" -v g="$g" -v t="$t" 'BEGIN { printf "%-40s %13.2fx\n", "speed-up at " t " (LAMMPS / granseg)", l / g }'
done
