#!/usr/bin/env bash
# CI: the installed wetdem works from anywhere. Installs the release build into a temporary
# prefix (cmake --install), runs a short shear cell with P/bin/wetdem in another temporary
# directory and draws its figures and pictures (wetdem plot, render); then builds the Debian
# package (cpack -G DEB) from a portable build (WETDEM_NATIVE=OFF: BUILD_DIR itself when it
# is one, else the preset "package" in build/package, built here), checks its Depends,
# Recommends, man page and copyright file, extracts it into a third temporary directory
# (dpkg-deb -x: the system is not touched) and runs the same case from there; last, a
# source tarball without .git (git archive) configures and reports its commit as "unknown".
#   scripts/ci_install.sh [BUILD_DIR]        (default build/release; a minute, plus the
#                                             portable build the first time)
set -euo pipefail
cd "$(dirname "$0")/.."
SRC=$PWD
BUILD=$(realpath "${1:-build/release}")
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
SHORT=(--set protocol.period=200 --set protocol.servo_max_cycles=1 --set protocol.fixed_max_cycles=0
       --set protocol.fixed_min_cycles=0 --set protocol.measure_cycles=2 --set output.snapshot_every=500 -q)

# run, plot and render a short case with the wetdem of prefix $1, in a fresh directory
check_prefix() {
  local P=$1 W
  W=$(mktemp -d "$TMP/work.XXXX")
  test -x "$P/bin/wetdem"
  for f in python/plot_paper.py python/render.py examples/paper_wet.toml examples/two_disks.toml; do
    test -f "$P/share/wetdem/$f" || { echo "ci_install: $P/share/wetdem/$f missing" >&2; exit 1; }
  done
  test -f "$P/share/doc/wetdem/LICENSE" && test -f "$P/share/doc/wetdem/outputs.md"
  grep -q "^License: BSD-3-Clause" "$P/share/doc/wetdem/copyright" || { echo "ci_install: no copyright file" >&2; exit 1; }
  if [ -n "$HAVE_MAN" ]; then
    zcat "$P/share/man/man1/wetdem.1.gz" | grep -- "--totals" > /dev/null || { echo "ci_install: man page missing or without plot's options" >&2; exit 1; }
  fi
  # no way back to the source tree (WETDEM_NO_SOURCE_TREE): the scripts must come from the prefix
  (cd "$W" && env -u WETDEM_PYTHON_DIR WETDEM_NO_SOURCE_TREE=1 "$P/bin/wetdem" --version && env -u WETDEM_PYTHON_DIR WETDEM_NO_SOURCE_TREE=1 "$P/bin/wetdem" run "${SHORT[@]}" --out run)
  test -f "$W/run/summary.json" && grep -q '"status": "complete"' "$W/run/summary.json"
  (cd "$W" && env -u WETDEM_PYTHON_DIR WETDEM_NO_SOURCE_TREE=1 "$P/bin/wetdem" plot run --formats png -q)
  ls "$W"/run/figures/*.png > /dev/null
  # the scripts' options in the help, and the documented "--" form (docs/sweeps.md)
  (cd "$W" && env -u WETDEM_PYTHON_DIR WETDEM_NO_SOURCE_TREE=1 "$P/bin/wetdem" plot --help) | grep -- "--totals" > /dev/null
  (cd "$W" && env -u WETDEM_PYTHON_DIR WETDEM_NO_SOURCE_TREE=1 "$P/bin/wetdem" render --help) | grep -- "--movie" > /dev/null
  (cd "$W" && env -u WETDEM_PYTHON_DIR WETDEM_NO_SOURCE_TREE=1 "$P/bin/wetdem" plot run -- --totals --formats png --out totals -q)
  ls "$W"/totals/*.png > /dev/null
  (cd "$W" && env -u WETDEM_PYTHON_DIR WETDEM_NO_SOURCE_TREE=1 "$P/bin/wetdem" render run --out pack.png)
  test -s "$W/pack.png"
  (cd "$W" && env -u WETDEM_PYTHON_DIR WETDEM_NO_SOURCE_TREE=1 "$P/bin/wetdem" run "$P/share/wetdem/examples/two_disks.toml" --out two -q)
  echo "ci_install: $P works"
}

cache() { sed -n "s/^$2:[A-Z]*=//p" "$1/CMakeCache.txt"; }
HAVE_MAN=$(cache "$BUILD" HELP2MAN | grep -v NOTFOUND || true)
cmake --install "$BUILD" --prefix "$TMP/prefix"
check_prefix "$TMP/prefix"

# the package: from a portable build only (cpack refuses a -march=native one)
PKG=$BUILD
if [ "$(cache "$BUILD" WETDEM_NATIVE)" != "OFF" ]; then
  if (cd "$BUILD" && cpack -G DEB -B "$TMP/native" > "$TMP/native.log" 2>&1); then
    echo "ci_install: cpack packaged a -march=native build" >&2; exit 1
  fi
  grep -q "WETDEM_NATIVE=OFF" "$TMP/native.log" || { cat "$TMP/native.log"; exit 1; }
  PKG=$SRC/build/package
  (cd "$SRC" && cmake --preset package > "$TMP/package.log" 2>&1 && cmake --build --preset package >> "$TMP/package.log" 2>&1) ||
    { tail -50 "$TMP/package.log"; exit 1; }
fi
if grep -q -- "-march=native" "$PKG/compile_commands.json"; then echo "ci_install: the package build uses -march=native" >&2; exit 1; fi
(cd "$PKG" && cpack -G DEB -B "$TMP/deb" > "$TMP/cpack.log") || { cat "$TMP/cpack.log"; exit 1; }
DEB=$(ls "$TMP"/deb/wetdem_*.deb)
dpkg-deb --info "$DEB" | grep -E "Package|Version|Depends|Recommends|Suggests"
DEPENDS=$(dpkg-deb -f "$DEB" Depends)
for want in python3-pandas python3-numpy python3-matplotlib libfmt libgomp1 libtomlplusplus; do
  grep -q "$want" <<< "$DEPENDS" || { echo "ci_install: Depends lacks $want: $DEPENDS" >&2; exit 1; }
done
if readelf -d "$PKG/apps/wetdem/wetdem" | grep "libhdf5" > /dev/null; then grep -q libhdf5 <<< "$DEPENDS" || { echo "ci_install: Depends lacks HDF5" >&2; exit 1; }; fi
if readelf -d "$PKG/apps/wetdem/wetdem" | grep "libmpi" > /dev/null; then grep -q libopenmpi <<< "$DEPENDS" || { echo "ci_install: Depends lacks Open MPI" >&2; exit 1; }; fi
if dpkg-deb -f "$DEB" Recommends | grep vtk > /dev/null; then echo "ci_install: the package recommends VTK" >&2; exit 1; fi
CONTENTS=$(dpkg-deb -c "$DEB")  # (grep -q on the pipe would stop dpkg-deb with SIGPIPE)
grep -q "usr/share/doc/wetdem/copyright$" <<< "$CONTENTS" || { echo "ci_install: the package has no copyright file" >&2; exit 1; }
HAVE_MAN=$(cache "$PKG" HELP2MAN | grep -v NOTFOUND || true)
if [ -n "$HAVE_MAN" ]; then
  grep -q "usr/share/man/man1/wetdem.1.gz$" <<< "$CONTENTS" || { echo "ci_install: the package has no man page" >&2; exit 1; }
fi
dpkg-deb -x "$DEB" "$TMP/debroot"
check_prefix "$TMP/debroot/usr"
# a source tarball without .git configures, and reports the commit as unknown
if git -C "$SRC" rev-parse HEAD > /dev/null 2>&1; then
  mkdir "$TMP/tarball"
  git -C "$SRC" archive HEAD | tar -x -C "$TMP/tarball"
  cmake -S "$TMP/tarball" -B "$TMP/tarball/build" -DWETDEM_BUILD_TESTS=OFF -DWETDEM_BUILD_BENCH=OFF > "$TMP/tarball.log" 2>&1 ||
    { cat "$TMP/tarball.log"; exit 1; }
  grep -q 'WETDEM_GIT_COMMIT "unknown"' "$TMP/tarball/build/generated/wetdem_version.hpp"
  echo "ci_install: a tarball without git configures (commit unknown)"
fi
echo "ci_install: OK (cmake --install and $(basename "$DEB"))"
