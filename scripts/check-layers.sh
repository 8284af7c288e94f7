#!/usr/bin/env bash
# Checks the arrows between the source folders (docs/ARCHITECTURE.md): a folder may
# include only the folders below it, and no header shows the TOML library's types.
# Prints each include that points the wrong way and exits 1 if there is any.
set -euo pipefail
cd "$(dirname "$0")/../src"
declare -A allowed=(
  [core]="core"
  [model]="core model"
  [geometry]="core model geometry"
  [engine]="core model geometry engine"
  [scenario]="core model geometry engine scenario"
  [measure]="core model geometry engine measure"
  [io]="core model geometry engine io"
  [app]="core model geometry engine scenario measure io app"
  [api]="core model geometry engine scenario measure io app api granseg"
)
bad=0
for dir in */; do
  dir=${dir%/}
  [[ -n ${allowed[$dir]+x} ]] || { echo "check-layers: src/$dir has no place in the layers"; bad=1; continue; }
  while IFS= read -r line; do
    file=${line%%:*}
    target=$(sed -E 's/.*#include "([^/"]+)\/.*/\1/' <<<"$line")
    [[ " ${allowed[$dir]} " == *" $target "* ]] && continue
    echo "check-layers: src/$file includes $target/ (src/$dir may include: ${allowed[$dir]})"
    bad=1
  done < <(grep -rHE '^#include "[a-z_]+/' "$dir" || true)
done
# The TOML library stays inside the config reader: no header shows its types.
if grep -rln 'toml::\|toml++' --include='*.hpp' . >/dev/null; then
  grep -rln 'toml::\|toml++' --include='*.hpp' . | sed 's|^\./|check-layers: a header shows the TOML library: src/|'
  bad=1
fi
[[ $bad == 0 ]] && echo "check-layers: every include points down, and no header shows the TOML library"
exit $bad
