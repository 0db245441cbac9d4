#!/usr/bin/env bash
# The reduced build: core, io, sweep and the CLI without the physics, render and MPI
# layers (a sweep node without Bullet or Mesa). Builds it, checks what the binary links,
# that it gives the full build's results byte for byte, and that what it lacks is refused
# with exit 2 before any work.
#   tests/reduced_build.sh FULL_BUILD_DIR SOURCE_DIR REDUCED_BUILD_DIR
set -euo pipefail
full=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
red=$3
jobs=$(nproc 2>/dev/null || echo 2)
fail() { echo "reduced_build: FAIL: $*" >&2; exit 1; }

cmake -S "$src" -B "$red" -DCMAKE_BUILD_TYPE=Release -DLEVYSIM_PHYSICS=OFF -DLEVYSIM_RENDER=OFF \
  -DLEVYSIM_MPI=OFF -DLEVYSIM_TESTS=OFF >/dev/null
# Warnings stay on and clean here too: code used only by the layers left out must not
# linger unused (the build's stderr is kept and checked).
cmake --build "$red" -j"$jobs" --target levysim_cli >/dev/null 2>"$red/build-stderr.txt" ||
  { cat "$red/build-stderr.txt" >&2; fail "the reduced build failed"; }
if grep -q "warning:" "$red/build-stderr.txt"; then
  grep "warning:" "$red/build-stderr.txt" | head -5 >&2
  fail "the reduced build has warnings"
fi
bin=$(cd "$red" && pwd)/levysim
if grep -qi -e bullet -e osmesa -e llvm -e freetype -e png -e mpi -e cairo -e avcodec < <(ldd "$bin"); then
  fail "the reduced binary links $(ldd "$bin" | grep -i -e bullet -e osmesa -e mpi -e cairo -e avcodec | head -1)"
fi
[ ! -e "$red/levysim_render.so" ] || fail "a render module was built"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
strip_timing() { sed -E 's/"(wall_time|levysim_version)": [^,}]*//g' "$1"; }
# The idealized searcher and the sweep give exactly the full build's results.
# (The last: the idealized searcher's drift, which its agent now draws.)
for case in paper_two_clusters viswanathan_nondestructive paper_four_clusters_3d \
  "paper_single_cluster search.drift.velocity=[0.3,-0.2] search.drift.noise=0.1"; do
  read -r w sets <<<"$case"
  args=(--set stop.max_flights=3000)
  for s in $sets; do args+=(--set "$s"); done
  "$bin" run "$src/worlds/$w.yaml" -q --out "red_$w" "${args[@]}"
  "$full/levysim" run "$src/worlds/$w.yaml" -q --out "full_$w" "${args[@]}"
  for f in trajectory.csv flights.csv events.csv rewards.csv; do
    cmp -s "red_$w/$f" "full_$w/$f" || fail "$w: $f differs from the full build's"
  done
  [ "$(strip_timing "red_$w/summary.json")" = "$(strip_timing "full_$w/summary.json")" ] ||
    fail "$w: summary.json differs from the full build's"
done
"$bin" sweep "$src/worlds/paper_single_cluster.yaml" --grid search.mu=1.5,2.5 --trials 3 -q \
  --out sweep_red 2>sweep.err
"$full/levysim" sweep "$src/worlds/paper_single_cluster.yaml" --grid search.mu=1.5,2.5 --trials 3 \
  -q --out sweep_full --no-charts
cmp -s sweep_red/trials.csv sweep_full/trials.csv || fail "sweep: trials.csv differs"
grep -q "charts skipped: rendering is not available" sweep.err || fail "sweep: no word on charts"

# What the build lacks: exit 2, the reason named, nothing written.
expect_refusal() {
  local pattern=$1
  shift
  set +e
  "$bin" "$@" >out.txt 2>err.txt
  local rc=$?
  set -e
  [ "$rc" = 2 ] || fail "'$*' exited $rc, not 2: $(cat err.txt)"
  grep -q "$pattern" err.txt || fail "'$*': expected '$pattern' in: $(cat err.txt)"
}
expect_refusal "agent.type: 'quadrotor' is not available" run "$src/worlds/quadrotor_two_clusters.yaml" --out quad
[ ! -e quad/summary.json ] || fail "a refused quadrotor run wrote a summary"
expect_refusal "agent.type" validate "$src/worlds/quadrotor_two_clusters.yaml"
expect_refusal "rendering is not available" run --render --out rendered
[ ! -e rendered/summary.json ] || fail "run --render ran before refusing"
expect_refusal "rendering is not available" render red_paper_two_clusters
expect_refusal "LEVYSIM_PHYSICS=OFF" bench --quadrotor
# Obstacles are answered by the physics layer's Bullet world: refused, never ignored.
expect_refusal "obstacles: need the physics layer" run "$src/worlds/urban_blocks.yaml" --out urban
[ ! -e urban/summary.json ] || fail "a refused obstacle run wrote a summary"
expect_refusal "obstacles: need the physics layer" validate "$src/worlds/forest.yaml"
"$bin" --version | grep -q "^levysim " || fail "--version"
echo "reduced_build: core + io + sweep + CLI without physics, render, MPI: ok" >&2
