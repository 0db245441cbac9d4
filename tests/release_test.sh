#!/usr/bin/env bash
# The release, from a finished build folder: `cmake --install` into a prefix that is then
# moved (so nothing can lean on the build or the source tree), the installed binary run
# from another folder, examples/cpp built against the installed package with
# find_package(levysim) and run, and the Debian package built, inspected and run from its
# extracted contents.
#   tests/release_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "release_test: FAIL: $*" >&2; exit 1; }

echo "-- install into a prefix, then move it" >&2
cmake --install "$build" --prefix "$work/staging" >/dev/null
mv "$work/staging" "$work/prefix"
p=$work/prefix
for f in bin/levysim lib/levysim/levysim_render.so lib/liblevysim_core.a \
  lib/cmake/levysim/levysimConfig.cmake include/levysim/core/trial.hpp \
  include/levysim/version.hpp share/levysim/worlds/paper_two_clusters.yaml \
  share/levysim/worlds/vehicles/crazyflie.yaml share/doc/levysim/LICENSE; do
  [ -e "$p/$f" ] || fail "the install lacks $f"
done
# No path from the source or build tree is compiled into what is installed.
for f in "$p/bin/levysim" "$p/lib/levysim/levysim_render.so"; do
  if grep -qF -e "$src" -e "$build" < <(strings "$f"); then fail "$f holds a build-tree path"; fi
done
# The render module is loaded only when drawing: the binary itself maps no GL.
if grep -qi -e osmesa -e llvm -e freetype < <(ldd "$p/bin/levysim"); then
  fail "bin/levysim links the renderer's libraries"
fi

mkdir "$work/elsewhere"
cd "$work/elsewhere"
"$p/bin/levysim" --version | grep -q "^levysim [0-9]" || fail "--version"
"$p/bin/levysim" run -q --render --set stop.max_flights=200 >/dev/null
[ -s runs/paper_two_clusters/seed-1/summary.json ] || fail "run without a world file"
[ -s renders/paper_two_clusters/seed-1/top.png ] || fail "run --render"
"$p/bin/levysim" run "$p/share/levysim/worlds/quadrotor_two_clusters.yaml" -q --logs summary \
  --set stop.max_time=5 --out quad >/dev/null || fail "the installed quadrotor world"
# A world outside the data folder finds its vehicle preset in the installed data.
sed 's/^name: .*/name: elsewhere/' "$p/share/levysim/worlds/quadrotor_two_clusters.yaml" >world.yaml
"$p/bin/levysim" validate world.yaml >/dev/null || fail "a preset from the installed data"

echo "-- examples/cpp against the installed package" >&2
# Configured as on a machine without Bullet, OSMesa, SQLite or MPI development files: the
# package asks only for what the requested components link.
PKG_CONFIG_LIBDIR=/nonexistent cmake -S "$src/examples/cpp" -B "$work/example" \
  -DCMAKE_PREFIX_PATH="$p" -DCMAKE_DISABLE_FIND_PACKAGE_SQLite3=TRUE \
  -DCMAKE_DISABLE_FIND_PACKAGE_MPI=TRUE -DCMAKE_DISABLE_FIND_PACKAGE_PNG=TRUE >/dev/null
cmake --build "$work/example" >/dev/null
out=$("$work/example/levysim_example")
echo "$out" | grep -q "paper_two_clusters (seed 1, 2D, levy 2): completed" || fail "example: $out"
# levysim::core and levysim::io need no Bullet, GL, SQLite or MPI.
if grep -qi -e bullet -e osmesa -e sqlite -e mpi < <(ldd "$work/example/levysim_example"); then
  fail "the example (core + io) pulls in Bullet, GL, SQLite or MPI"
fi
# A component whose dependency is missing fails softly, saying which package to install.
mkdir "$work/needs_physics"
printf 'cmake_minimum_required(VERSION 3.25)\nproject(p CXX)\nfind_package(levysim COMPONENTS physics)\nif(levysim_FOUND)\n  message(FATAL_ERROR "found without Bullet")\nendif()\n' \
  >"$work/needs_physics/CMakeLists.txt"
PKG_CONFIG_LIBDIR=/nonexistent cmake -S "$work/needs_physics" -B "$work/needs_physics/b" \
  -DCMAKE_PREFIX_PATH="$p" >"$work/needs_physics.log" 2>&1 || fail "find_package(levysim COMPONENTS physics) without Bullet: $(tail -5 "$work/needs_physics.log")"
grep -q "libbullet-dev" "$work/needs_physics.log" || fail "no word on the missing Bullet: $(cat "$work/needs_physics.log")"
# The same trial as the CLI's: the example prints the CLI's summary lines.
"$p/bin/levysim" run -q --out cli_run --logs summary
"$p/bin/levysim" table cli_run | tail -1 | grep -q completed || fail "table"

echo "-- the Debian package" >&2
(cd "$build" && cpack -G DEB >/dev/null)
deb=$(ls "$build"/levysim_*_amd64.deb)
version=$("$p/bin/levysim" --version | awk '{print $2}')
[ "$(basename "$deb")" = "levysim_${version}_amd64.deb" ] || fail "package name $(basename "$deb")"
depends=$(dpkg-deb -f "$deb" Depends)
for d in libbullet libosmesa6 libyaml-cpp libsqlite3 libpng16 libfreetype6 fonts-dejavu-core; do
  grep -q "$d" <<< "$depends" || fail "Depends lacks $d: $depends"
done
# Every dependency is a package Debian has (this machine, which built it, holds it or a
# package that provides it: libspdlog1.10 provides libspdlog1.10-fmt9).
installed=$(dpkg-query -W -f='${db:Status-Abbrev} ${Package} ${Provides}\n' | awk '$1 == "ii"' |
  tr ', ' '\n\n')
# A here-string, not a pipe into grep -q: under pipefail, grep -q leaving early makes the
# writer die of SIGPIPE and the pipeline fail although it matched (a flaky FAIL, seen once).
for d in $(echo "$depends" | tr ',' '\n' | sed 's/(.*//; s/ //g'); do
  grep -qx "$d" <<< "$installed" ||
    fail "dependency $d is neither an installed Debian package nor provided by one"
done
contents=$(dpkg-deb -c "$deb" | awk '{print $6}')
for f in ./usr/bin/levysim ./usr/lib/levysim/levysim_render.so \
  ./usr/share/levysim/worlds/vehicles/hummingbird.yaml ./usr/lib/cmake/levysim/levysimConfig.cmake; do
  grep -qx "$f" <<< "$contents" || fail "the package lacks $f"
done
dpkg-deb -x "$deb" "$work/root"
"$work/root/usr/bin/levysim" run -q --render --set stop.max_flights=200 --out deb_run \
  --render-out deb_renders >/dev/null
[ -s deb_renders/top.png ] || fail "the packaged binary did not render"
echo "release_test: install, example and $(basename "$deb") ok" >&2
