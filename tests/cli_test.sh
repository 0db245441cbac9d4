#!/usr/bin/env bash
# End-to-end checks of the levysim command line: every shipped world runs; bad input
# exits 2 with file, line and key and writes nothing; help and validate work.
set -u
bin=$1
src=$2
mpi=${3:-ON}  # whether this build has MPI (LEVYSIM_MPI)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() {  # check NAME EXPECTED_CODE COMMAND...
  local name=$1 want=$2
  shift 2
  "$@" >"$tmp/out" 2>"$tmp/err"
  local got=$?
  if [ "$got" != "$want" ]; then
    echo "FAIL $name: exit $got, expected $want"; cat "$tmp/out" "$tmp/err"; fail=1
  else
    echo "ok   $name"
  fi
}

cd "$src" || exit 1
for w in worlds/*.yaml; do
  n=$(basename "$w" .yaml)
  check "run $n" 0 "$bin" run "$w" --set stop.max_time=3000 --out "$tmp/$n" --quiet
  for f in summary.json trajectory.csv flights.csv events.csv rewards.csv; do
    [ -s "$tmp/$n/$f" ] || { echo "FAIL $n: no $f"; fail=1; }
  done
  check "validate $n" 0 "$bin" validate "$w"
done

check "summary logs" 0 "$bin" run --logs summary --out "$tmp/lean" --quiet
[ -f "$tmp/lean/summary.json" ] && [ ! -e "$tmp/lean/trajectory.csv" ] || { echo "FAIL summary logs wrote CSVs"; fail=1; }
check "refuse to overwrite" 2 "$bin" run --logs summary --out "$tmp/lean" --quiet
check "force overwrite" 0 "$bin" run --logs summary --out "$tmp/lean" --quiet --force

printf 'name: bad\nsearch:\n  mu: 0.5\n' >"$tmp/bad.yaml"
check "bad world" 2 "$bin" run "$tmp/bad.yaml" --out "$tmp/bad_out"
grep -q "bad.yaml:3:7: search.mu: must be in (1, 3]" "$tmp/err" || { echo "FAIL bad world message: $(cat "$tmp/err")"; fail=1; }
[ ! -e "$tmp/bad_out" ] || { echo "FAIL bad world wrote output"; fail=1; }
check "bad --set" 2 "$bin" run --set search.speed=-1 --out "$tmp/bad_set"
grep -q -- "--set search.speed=-1: search.speed: must be > 0" "$tmp/err" || { echo "FAIL bad --set message"; fail=1; }
check "missing world" 2 "$bin" run "$tmp/nope.yaml"
check "bad option" 2 "$bin" run --logs sometimes
check "help" 0 "$bin" --help
check "run help" 0 "$bin" run --help
grep -q -- "--set" "$tmp/out" || { echo "FAIL run --help does not mention --set"; fail=1; }
check "render" 0 "$bin" render "$tmp/paper_four_clusters_3d" --out "$tmp/png" --size 800x600 --theme dark --color-by time
for f in top.png view3d.png charts.png; do [ -s "$tmp/png/$f" ] || { echo "FAIL render: no $f"; fail=1; }; done
check "run --render" 0 "$bin" run worlds/paper_single_cluster.yaml --set stop.max_time=500 --out "$tmp/rr" --render --render-out "$tmp/rr_png" --quiet
[ -s "$tmp/rr_png/top.png" ] || { echo "FAIL run --render wrote no top.png"; fail=1; }
check "render bad size" 2 "$bin" render "$tmp/paper_four_clusters_3d" --size 800 --out "$tmp/png2"
check "render summary-only run" 1 "$bin" render "$tmp/lean" --out "$tmp/png3"
grep -q "trajectory.csv: missing" "$tmp/err" || { echo "FAIL render of a summary-only run: $(cat "$tmp/err")"; fail=1; }
check "table" 0 "$bin" table "$tmp/paper_two_clusters" "$tmp/lean"
grep -q "paper_two_clusters" "$tmp/out" || { echo "FAIL table"; fail=1; }
check "table of nothing" 2 "$bin" table "$tmp/none"
check "sweep" 0 "$bin" sweep worlds/paper_two_clusters.yaml --grid search.mu=1.5,2.5 --trials 4 --out "$tmp/sw" --quiet
for f in sweep.db trials.csv summary.csv sweep.json; do [ -s "$tmp/sw/$f" ] || { echo "FAIL sweep: no $f"; fail=1; }; done
check "sweep refuses an existing folder" 2 "$bin" sweep worlds/paper_two_clusters.yaml --grid search.mu=1.5,2.5 --trials 4 --out "$tmp/sw" --quiet
check "sweep gate passes on the same code" 0 "$bin" sweep worlds/paper_two_clusters.yaml --grid search.mu=1.5,2.5 --trials 4 --out "$tmp/sw2" --quiet --baseline "$tmp/sw/summary.csv" --junit "$tmp/gate.xml"
grep -q 'failures="0"' "$tmp/gate.xml" || { echo "FAIL gate junit"; fail=1; }
sed 's/^0,1.5,4,[0-9.e+-]*,/0,1.5,4,1,/' "$tmp/sw/summary.csv" > "$tmp/fast.csv"
check "sweep gate fails on a regression" 1 "$bin" sweep worlds/paper_two_clusters.yaml --grid search.mu=1.5,2.5 --trials 4 --out "$tmp/sw3" --quiet --baseline "$tmp/fast.csv"
check "sweep shard 0/2" 0 "$bin" sweep worlds/paper_two_clusters.yaml --grid search.mu=1.5,2.5 --trials 4 --out "$tmp/sh0" --quiet --shard 0/2
check "sweep shard 1/2" 0 "$bin" sweep worlds/paper_two_clusters.yaml --grid search.mu=1.5,2.5 --trials 4 --out "$tmp/sh1" --quiet --shard 1/2
check "merge" 0 "$bin" merge "$tmp/shm" "$tmp/sh0" "$tmp/sh1"
cmp -s "$tmp/shm/trials.csv" "$tmp/sw/trials.csv" || { echo "FAIL merged shards differ from the whole sweep"; fail=1; }
check "sweep bad shard" 2 "$bin" sweep worlds/paper_two_clusters.yaml --trials 4 --out "$tmp/sh9" --quiet --shard 2/2
check "sweep bad grid" 2 "$bin" sweep worlds/paper_two_clusters.yaml --grid search.mu=1:2 --out "$tmp/sw4" --quiet
check "bench" 0 "$bin" bench --flights 20000 --repeats 1
if [ "$mpi" = OFF ]; then
  # Without MPI, the threaded sweep works, and a launcher's environment is refused: N
  # copies of one sweep would fight over its folder.
  check "sweep without MPI" 0 "$bin" sweep worlds/paper_two_clusters.yaml --trials 2 --out "$tmp/nompi" --quiet
  check "no MPI, under mpirun" 2 env OMPI_COMM_WORLD_SIZE=2 "$bin" sweep worlds/paper_two_clusters.yaml --trials 2 --out "$tmp/nompi2" --quiet
  grep -q "built without MPI" "$tmp/err" || { echo "FAIL no message for a launcher without MPI"; fail=1; }
fi

[ $fail = 0 ] && echo "cli: all passed"
exit $fail
