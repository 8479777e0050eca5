#!/usr/bin/env bash
# Install wetdem's build and run dependencies from Debian packages (Debian 12).
# Runs apt-get directly as root, through sudo otherwise. Extra tools (LAMMPS for the
# benchmark comparison, clang for the fuzzers) are installed by the scripts that use them.
# The Python module (python/wetdem) needs pybind11-dev, python3-dev and python3-pandas; its
# notebook test needs python3-nbclient and python3-ipykernel (the python3 Jupyter kernel).
# The trajectory tests read trajectory.gsd with python3-gsd and trajectory.h5 with
# python3-h5py; help2man makes the man page at build time; scripts/ci_sanitize.sh builds
# with Ninja (ninja-build) when it is there.
set -euo pipefail
SUDO=""
[ "$(id -u)" = 0 ] || SUDO="sudo"
PKGS=(
  g++ cmake make ninja-build git pkg-config
  libtomlplusplus-dev libcli11-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libopenmpi-dev openmpi-bin
  python3 python3-numpy python3-matplotlib python3-vtk9
  ffmpeg
  libxsimd-dev nlohmann-json3-dev
  libhdf5-dev
  pybind11-dev python3-dev python3-pandas python3-nbclient python3-nbformat python3-ipykernel
  clang-format
  python3-gsd python3-h5py help2man
)
missing=()
for p in "${PKGS[@]}"; do dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "wetdem dependencies installed."
