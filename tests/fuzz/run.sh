#!/bin/sh
# Fuzzes granseg's input parsers with libFuzzer (clang): the config parser, the XYZ
# reader, and the checkpoint decoder (raw bytes, and payloads wrapped in a valid header
# with a recomputed FNV-1a checksum so mutations reach the inner parsing).
#
#   tests/fuzz/run.sh [SECONDS] [TARGET...]
#
# SECONDS: time per target (default 60). TARGET: config, xyz, checkpoint,
# checkpoint_payload (default all). Crashing inputs are kept in
# tests/fuzz/regressions/TARGET/ (replayed by tests/test_fuzz_regressions.cpp in the
# normal test suite); inputs the fuzzer found interesting go to the build folder's
# corpus (GRANSEG_FUZZ_BUILD, default build-fuzz). Exit status 1 if any target found
# a crash or a kept regression input still fails.
set -eu

seconds=${1:-60}
[ $# -gt 0 ] && shift
targets=${*:-config xyz checkpoint checkpoint_payload}

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${GRANSEG_FUZZ_BUILD:-$root/build-fuzz}
jobs=${GRANSEG_FUZZ_JOBS:-2}

if ! command -v clang++ >/dev/null 2>&1 || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  echo "fuzz: installing clang and libFuzzer (clang, libclang-rt-14-dev)"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq && apt-get install -y -qq clang libclang-rt-14-dev >/dev/null
fi

cmake -S "$here" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++ >/dev/null
cmake --build "$build" -j "$jobs"

status=0
for t in $targets; do
  bin=$build/fuzz_$t
  [ -x "$bin" ] || { echo "fuzz: no target '$t'" >&2; exit 2; }
  reg=$here/regressions/$t
  work=$build/corpus/$t
  mkdir -p "$reg" "$work"
  dict=
  case $t in
    config) dict=-dict=$here/config.dict ;;
    xyz) dict=-dict=$here/xyz.dict ;;
  esac

  # Kept crashes first: each must now pass.
  kept=$(find "$reg" -type f ! -name '.*' ! -name 'README*' | sort)
  if [ -n "$kept" ]; then
    # shellcheck disable=SC2086
    if ! "$bin" -runs=0 $kept >"$build/$t-replay.log" 2>&1; then
      echo "fuzz: $t: a kept regression input still fails (see $build/$t-replay.log)"
      status=1
    fi
  fi

  # Fuzz for $seconds in all; after a crash (its input saved in $reg) go on with the
  # time left.
  start=$(date +%s)
  crashes=0
  while :; do
    left=$((seconds - ($(date +%s) - start)))
    [ "$left" -gt 0 ] || break
    # shellcheck disable=SC2086
    if "$bin" $dict -max_total_time="$left" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
        -artifact_prefix="$reg/" "$work" "$here/corpus/$t" >"$build/$t.log" 2>&1; then
      break
    fi
    crashes=$((crashes + 1))
    status=1
    echo "fuzz: $t: crash; input kept in $reg/ (log: $build/$t.log)"
    grep -m3 -E 'ERROR|SUMMARY|what\(\)|runtime error' "$build/$t.log" | sed 's/^/  /' || true
    [ "$crashes" -lt 20 ] || break
  done
  execs=$(grep -m1 'stat::number_of_executed_units' "$build/$t.log" | awk '{print $2}' || true)
  echo "fuzz: $t: ${seconds}s, ${execs:-?} executions in the last session, $crashes crash(es), corpus $(ls "$work" | wc -l) inputs"
done
exit $status
