#!/usr/bin/env bash
# granseg vs LAMMPS (GRANULAR package) on a like-for-like 3D system: `granseg bench
# --system bed3d` (40 x 40, periodic sides, a flat base, 13 369 spheres, linear spring
# k = 1000, the history-free transverse force, dt 0.005, skin 0.3), both codes starting
# from the same granseg snapshot and timed over the same steps on the same pinned core.
#   bench/compare-lammps-bed3d.sh [STEPS] [THREADS...]     (default 6000 steps, 1 thread)
# granseg first runs the bed for 20 cycles (settling included) and writes its snapshot
# there; make_bed3d.py turns it into LAMMPS's data file (the base as frozen spheres
# moved as granseg's base). GRANSEG_COMPARE_REPEATS=R alternates the two codes R times
# and prints the medians and the median of the pairs' ratios.
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-6000}
shift || true
threads=("${@:-1}")
repeats=${GRANSEG_COMPARE_REPEATS:-1}
inputs=bench/lammps
command -v lmp >/dev/null || { export DEBIAN_FRONTEND=noninteractive; apt-get update -qq; apt-get install -y -qq lammps; }
[[ -x build/granseg ]] || bash scripts/build.sh
cpu=${GRANSEG_BENCH_CPU:-$(( $(nproc) - 1 ))}
pin=()
command -v taskset >/dev/null && pin=(taskset -c "$cpu")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

build/granseg run --set system.dimension=3 --set system.geometry=box --set system.width=40 --set system.depth=40 \
  --set system.sides=periodic --set base.shape=flat --set contact.law=linear --set contact.stiffness=1000 \
  --set run.cycles=20 --set output.snapshot_every=20 --out "$work/prep" --quiet
snapshot="$work/prep/snapshots/00000020.xyz"
grains=$(head -1 "$snapshot")
/usr/bin/python3 "$inputs/make_bed3d.py" "$snapshot" > "$work/data.bed3d"

run_lammps() {  # $1 = MPI ranks; prints ns per moving grain-step
  local log="$work/lammps-$1.log" cmd=("${pin[@]}" lmp)
  [[ $1 == 1 ]] || cmd=(mpirun -np "$1" --oversubscribe --allow-run-as-root lmp)
  "${cmd[@]}" -in "$inputs/in.bed3d" -var data "$work/data.bed3d" -var steps "$steps" -log "$log" -screen none
  local t
  t=$(grep "^Loop time of" "$log" | tail -1 | awk '{print $4}')
  awk -v t="$t" -v n="$steps" -v m="$grains" 'BEGIN { printf "%.1f\n", t / (m * n) * 1e9 }'
}
run_granseg() {  # $1 = threads; the snapshot's state at time 0 of the vibration
  local p=()
  [[ $1 == 1 ]] && p=("${pin[@]}")
  "${p[@]}" build/granseg bench --system bed3d --threads "$1" --steps "$steps" --warmup 0 --json \
    --set initial.file="$snapshot" |
    /usr/bin/python3 -c 'import json,sys; r=json.loads(sys.stdin.readline()); print("%.1f" % r["ns_per_particle_step"])'
}
median() { sort -g | awk '{v[NR] = $1} END { print (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2) }'; }

printf "%-44s %14s\n" "bed3d ($grains spheres), $steps timed steps" "ns/grain-step"
[[ ${#pin[@]} -gt 0 ]] && echo "(one-core runs on CPU $cpu)"
for t in "${threads[@]}"; do
  ls=() gs=() rs=()
  for ((k = 0; k < repeats; ++k)); do
    l=$(run_lammps "$t")
    g=$(run_granseg "$t")
    ls+=("$l") gs+=("$g") rs+=("$(awk -v l="$l" -v g="$g" 'BEGIN { print l / g }')")
  done
  printf "%-44s %14s\n" "LAMMPS, $t MPI rank(s)" "$(printf '%s\n' "${ls[@]}" | median)" \
    "granseg, $t thread(s)" "$(printf '%s\n' "${gs[@]}" | median)"
  printf "%-44s %13.2fx\n" "speed-up at $t (LAMMPS / granseg)" "$(printf '%s\n' "${rs[@]}" | median)"
done
