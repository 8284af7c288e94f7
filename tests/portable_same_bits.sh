#!/usr/bin/env bash
# The baseline build of a portable granseg (x86-64-v2: the dynamic loader told to ignore
# the glibc-hwcaps builds) against the build the loader picks for this CPU: the same
# trajectories bit for bit (scripts/same-bits.sh), and --version names the two levels.
#   tests/portable_same_bits.sh BUILD/granseg
set -euo pipefail
granseg=$(readlink -f "$1")
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
loader=$(readelf -l "$granseg" | sed -n 's/.*Requesting program interpreter: \(.*\)]/\1/p')
cat > "$work/granseg-baseline" <<WRAP
#!/bin/sh
exec $loader --glibc-hwcaps-mask none "$granseg" "\$@"
WRAP
chmod +x "$work/granseg-baseline"
base=$("$work/granseg-baseline" --version)
wide=$("$granseg" --version)
echo "baseline: $base"
echo "this CPU: $wide"
[[ $base == *"kernels x86-64-v2"* ]] || { echo "the baseline does not run x86-64-v2 kernels" >&2; exit 1; }
bash "$here/../scripts/same-bits.sh" "$work/granseg-baseline" "$granseg"
