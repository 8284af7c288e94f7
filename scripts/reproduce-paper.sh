#!/usr/bin/env bash
# Runs the paper's experiments one after another, each into runs/paper-FIG:
#
#   scripts/reproduce-paper.sh [--quick] [--jobs J] [FIG ...]    (default: every figure)
#
# Safe to stop at any moment and to run again: `granseg paper` reuses finished runs and
# resumes interrupted ones from their checkpoints, so the full set (about a day on a
# 2-core machine) can be carried on over several days. It runs from a copy of the
# binary (build/granseg, or $GRANSEG when set), so rebuilding build/granseg meanwhile
# does not break the runs in flight.
set -euo pipefail

# One function, read whole before it runs: bash reads a script as it goes, so editing
# this file during a day-long run would otherwise make the running copy execute garbage.
main() {
  cd "$(dirname "$0")/.."

  quick=()
  jobs=()
  figs=()
  while [[ $# -gt 0 ]]; do
    case "$1" in
      --quick) quick=(--quick); shift ;;
      --jobs) jobs=(--jobs "$2"); shift 2 ;;
      -h|--help) sed -n 2,9p "$0"; exit 0 ;;
      *) figs+=("$1"); shift ;;
    esac
  done
  [[ ${#figs[@]} -gt 0 ]] || figs=(fig1 fig2 flow laws fig4 separator fig3 fig5)

  src="${GRANSEG:-build/granseg}"
  [[ -n "${GRANSEG:-}" || -x "$src" ]] || bash scripts/build.sh
  [[ -x "$src" ]] || { echo "reproduce-paper: $src is not an executable" >&2; exit 2; }
  mkdir -p runs/.bin
  bin="runs/.bin/granseg-$(sha1sum "$src" | cut -c1-12)"
  [[ -x "$bin" ]] || { cp "$src" "$bin.tmp" && mv "$bin.tmp" "$bin"; }

  status=0
  for fig in "${figs[@]}"; do
    suffix=""
    [[ ${#quick[@]} -gt 0 ]] && suffix="-quick"
    out="runs/paper-$fig$suffix"
    echo "== $(date -u +%FT%TZ) granseg paper $fig ${quick[*]} -> $out"
    # The 3D cylinder is one run on every core. Threads that spin while they wait starve
    # each other when other work shares the cores, so it waits passively (a step takes
    # tens of milliseconds there, a wake-up microseconds). The 2D runs use one thread each.
    env=()
    [[ $fig == fig5 && -z ${OMP_WAIT_POLICY:-} ]] && env=(OMP_WAIT_POLICY=PASSIVE)
    code=0
    env "${env[@]}" "$bin" paper "$fig" "${quick[@]}" "${jobs[@]}" --out "$out" || code=$?
    if (( code > 128 )); then
      # Stopped by a signal (its runs checkpointed): stop here too; the same command resumes.
      echo "== granseg paper $fig stopped by signal $((code - 128)); run this script again to carry on" >&2
      return "$code"
    elif (( code != 0 )); then
      echo "== granseg paper $fig failed (see $out/README.md); going on with the rest" >&2
      status=1
    fi
  done
  return $status
}

main "$@"
exit $?
