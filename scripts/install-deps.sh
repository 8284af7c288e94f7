#!/usr/bin/env bash
# Installs what granseg needs from Debian's archive (Debian 12), as root.
# Skips apt entirely when everything is already there.
set -euo pipefail
# python3-paraview brings VTK's Python modules (vtkmodules) with ParaView's VTK; Debian's
# python3-vtk9 conflicts with it, so the VTK tests read through ParaView's.
packages=(
  cmake ninja-build g++ pkg-config git dpkg-dev
  libtomlplusplus-dev libcli11-dev libfmt-dev librandom123-dev libcairo2-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-dev pybind11-dev python3-matplotlib python3-numpy python3-pandas python3-pytest python3-ase
  povray libopenmpi-dev openmpi-bin ffmpeg
  libcpp-httplib-dev chromium curl
  zlib1g-dev paraview python3-paraview xvfb xauth
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# Node.js and npm drive the browser tests of `granseg view` (tests/view, playwright-core
# from npm): Debian's when no Node.js with npm is there already.
if ! command -v npm >/dev/null 2>&1; then
  echo "install-deps: installing nodejs npm"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends nodejs npm
fi
