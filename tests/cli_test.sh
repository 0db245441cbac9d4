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
# shellcheck source=check.sh
source "$(dirname "${BASH_SOURCE[0]}")/check.sh"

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
printf 'name: walled\nobstacles:\n  - {box: {center: [0, 0], size: [4, 4]}}\n' >"$tmp/walled.yaml"
check "start inside an obstacle" 2 "$bin" run "$tmp/walled.yaml" --out "$tmp/walled_out"
grep -q "walled.yaml:.*start: lies inside obstacles\[0\]" "$tmp/err" || { echo "FAIL obstacle message: $(cat "$tmp/err")"; fail=1; }
[ ! -e "$tmp/walled_out" ] || { echo "FAIL refused obstacle world wrote output"; fail=1; }
check "validate obstacles" 0 "$bin" validate worlds/urban_blocks.yaml
grep -q "obstacles: 256 (256 boxes, 0 cylinders), line of sight on; free area" "$tmp/out" || { echo "FAIL validate obstacles: $(cat "$tmp/out")"; fail=1; }
check "bad option" 2 "$bin" run --logs sometimes
check "help" 0 "$bin" --help
check "version" 0 "$bin" --version
grep -q "^levysim [0-9]*\.[0-9]*\.[0-9]*" "$tmp/out" || { echo "FAIL --version: $(cat "$tmp/out")"; fail=1; }
version=$(sed 's/^levysim //' "$tmp/out")
grep -q "\"levysim_version\": \"$version\"" "$tmp/lean/summary.json" || { echo "FAIL summary.json lacks levysim_version $version"; fail=1; }
check "run help" 0 "$bin" run --help
grep -q -- "--set" "$tmp/out" || { echo "FAIL run --help does not mention --set"; fail=1; }
check "render" 0 "$bin" render "$tmp/paper_four_clusters_3d" --out "$tmp/png" --size 800x600 --theme dark --color-by time
for f in top.png view3d.png charts.png; do [ -s "$tmp/png/$f" ] || { echo "FAIL render: no $f"; fail=1; }; done
grep -aq "levysim $version" "$tmp/png/top.png" || { echo "FAIL top.png does not record the version"; fail=1; }
check "run --render" 0 "$bin" run worlds/paper_single_cluster.yaml --set stop.max_time=500 --out "$tmp/rr" --render --render-out "$tmp/rr_png" --quiet
[ -s "$tmp/rr_png/top.png" ] || { echo "FAIL run --render wrote no top.png"; fail=1; }
check "render charts in every format" 0 "$bin" render "$tmp/paper_four_clusters_3d" --out "$tmp/png_fmt" --format png,svg,pdf --figsize 3.5x4in --dpi 150 --no-title
for f in top.png view3d.png charts.png charts.svg charts.pdf; do [ -s "$tmp/png_fmt/$f" ] || { echo "FAIL render --format: no $f"; fail=1; }; done
grep -q "<text" "$tmp/png_fmt/charts.svg" || { echo "FAIL render --format: the charts SVG holds no text"; fail=1; }
check "render bad format" 2 "$bin" render "$tmp/paper_four_clusters_3d" --out "$tmp/png_badfmt" --format gif
[ ! -e "$tmp/png_badfmt" ] || { echo "FAIL render wrote something before refusing --format"; fail=1; }
check "render bad size" 2 "$bin" render "$tmp/paper_four_clusters_3d" --size 800 --out "$tmp/png2"
check "render summary-only run" 2 "$bin" render "$tmp/lean" --out "$tmp/png3"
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
check "gate baseline missing" 2 "$bin" sweep worlds/paper_two_clusters.yaml --trials 2 --out "$tmp/gm" --quiet --baseline "$tmp/nope.csv"
[ ! -e "$tmp/gm/sweep.db" ] || { echo "FAIL a sweep ran before its missing --baseline was seen"; fail=1; }
sed 's/^0,1.5,4,[0-9.e+-]*,/0,1.5,4,fast,/' "$tmp/sw/summary.csv" > "$tmp/garbled.csv"
check "gate baseline garbled" 2 "$bin" sweep worlds/paper_two_clusters.yaml --grid search.mu=1.5,2.5 --trials 4 --out "$tmp/gg" --quiet --baseline "$tmp/garbled.csv"
grep -q "is not a number" "$tmp/err" || { echo "FAIL garbled baseline message: $(cat "$tmp/err")"; fail=1; }
check "gate junit folder missing" 2 "$bin" sweep worlds/paper_two_clusters.yaml --grid search.mu=1.5,2.5 --trials 4 --out "$tmp/gj" --quiet --baseline "$tmp/sw/summary.csv" --junit "$tmp/no/such/gate.xml"
[ ! -e "$tmp/gj/sweep.db" ] || { echo "FAIL a sweep ran before its bad --junit was seen"; fail=1; }
check "sweep shard 0/2" 0 "$bin" sweep worlds/paper_two_clusters.yaml --grid search.mu=1.5,2.5 --trials 4 --out "$tmp/sh0" --quiet --shard 0/2
check "sweep shard 1/2" 0 "$bin" sweep worlds/paper_two_clusters.yaml --grid search.mu=1.5,2.5 --trials 4 --out "$tmp/sh1" --quiet --shard 1/2
check "merge" 0 "$bin" merge "$tmp/shm" "$tmp/sh0" "$tmp/sh1"
cmp -s "$tmp/shm/trials.csv" "$tmp/sw/trials.csv" || { echo "FAIL merged shards differ from the whole sweep"; fail=1; }
check "sweep bad shard" 2 "$bin" sweep worlds/paper_two_clusters.yaml --trials 4 --out "$tmp/sh9" --quiet --shard 2/2
# Figures for papers: a sweep's charts redrawn as PNG, SVG and PDF at a physical size.
check "chart" 0 "$bin" chart "$tmp/sw" --format png,svg,pdf --figsize 3.5x2.6in --dpi 200 --out "$tmp/charts"
for f in efficiency.png efficiency.svg efficiency.pdf; do [ -s "$tmp/charts/$f" ] || { echo "FAIL chart: no $f"; fail=1; }; done
/usr/bin/python3 - "$tmp/charts/efficiency.svg" <<'PYEOF' || { echo "FAIL chart: the SVG does not parse or holds no text"; fail=1; }
import sys, xml.dom.minidom
d = xml.dom.minidom.parse(sys.argv[1])
texts = [t.firstChild.data for t in d.getElementsByTagName("text") if t.firstChild]
assert "Lévy exponent μ" in texts and "efficiency (visits/m)" in texts, texts
assert d.documentElement.getAttribute("width") == "252pt", d.documentElement.getAttribute("width")
PYEOF
head -c 7 "$tmp/charts/efficiency.pdf" | grep -q "%PDF-1." || { echo "FAIL chart: not a PDF"; fail=1; }
/usr/bin/python3 -c "
import struct, sys
b = open(sys.argv[1], 'rb').read(24)
w, h = struct.unpack('>II', b[16:24])
sys.exit(0 if (w, h) == (700, 520) else 1)" "$tmp/charts/efficiency.png" || { echo "FAIL chart: the PNG is not 3.5x2.6 in at 200 dpi (700x520)"; fail=1; }
check "chart bad figsize" 2 "$bin" chart "$tmp/sw" --figsize 3.5x2.6 --out "$tmp/charts_bad"
# Ensemble figures: a sweep with --curves keeps each trial's curve, and draws them.
check "sweep --curves" 0 "$bin" sweep worlds/paper_two_clusters.yaml --grid search.mu=1.5,2.5 --trials 4 --set stop.max_time=2000 --curves 21 --out "$tmp/swc" --quiet
for f in curves.csv ensemble_rewards.png ensemble/p0_rewards.png ensemble/p1_arrivals.png; do [ -s "$tmp/swc/$f" ] || { echo "FAIL sweep --curves: no $f"; fail=1; }; done
[ "$(wc -l < "$tmp/swc/curves.csv")" = 43 ] || { echo "FAIL curves.csv: not a header and 2 x 21 rows"; fail=1; }
check "chart of curves as SVG" 0 "$bin" chart "$tmp/swc" --format svg --out "$tmp/swc_charts"
grep -q "<text" "$tmp/swc_charts/ensemble/p1_arrivals.svg" || { echo "FAIL chart: no ensemble SVG"; fail=1; }
check "curves-until without curves" 2 "$bin" sweep worlds/paper_two_clusters.yaml --trials 2 --curves-until 100 --out "$tmp/swc2" --quiet
check "curves: one sample" 2 "$bin" sweep worlds/paper_two_clusters.yaml --trials 2 --curves 1 --out "$tmp/swc3" --quiet
check "resume with other curves" 2 "$bin" sweep worlds/paper_two_clusters.yaml --grid search.mu=1.5,2.5 --trials 4 --set stop.max_time=2000 --curves 11 --out "$tmp/swc" --quiet --resume
[ ! -e "$tmp/swc2" ] && [ ! -e "$tmp/swc3" ] || { echo "FAIL a refused --curves sweep wrote a folder"; fail=1; }
check "sweep --force without curves" 0 "$bin" sweep worlds/paper_two_clusters.yaml --grid search.mu=2 --trials 2 --out "$tmp/swc" --quiet --force
[ ! -e "$tmp/swc/curves.csv" ] && [ ! -e "$tmp/swc/ensemble" ] && [ ! -e "$tmp/swc/ensemble_rewards.png" ] || { echo "FAIL the old sweep's curves stayed beside the new one"; fail=1; }
[ ! -e "$tmp/charts_bad" ] || { echo "FAIL chart wrote something before refusing --figsize"; fail=1; }
check "chart bad format" 2 "$bin" chart "$tmp/sw" --format png,jpg --out "$tmp/charts_bad"
check "chart bad metric" 2 "$bin" chart "$tmp/sw" --metric speed --out "$tmp/charts_bad"
check "chart not a sweep" 2 "$bin" chart "$tmp" --out "$tmp/charts_bad"
check "sweep bad figsize" 2 "$bin" sweep worlds/paper_two_clusters.yaml --grid search.mu=1.5,2.5 --trials 2 --out "$tmp/swf" --quiet --figsize 1x1mm
[ ! -e "$tmp/swf/sweep.db" ] || { echo "FAIL a sweep ran before its bad --figsize was seen"; fail=1; }
check "sweep bad grid" 2 "$bin" sweep worlds/paper_two_clusters.yaml --grid search.mu=1:2 --out "$tmp/sw4" --quiet
check "bench" 0 "$bin" bench --flights 20000 --repeats 1

# Seeds are unsigned 64-bit: a trial seed of a sweep (half are >= 2^63) re-runs as given.
check "seed above 2^63" 0 "$bin" run --seed 18446744073709551615 --set stop.max_time=100 --logs summary --out "$tmp/bigseed" --quiet
grep -q '"seed": 18446744073709551615' "$tmp/bigseed/summary.json" || { echo "FAIL seed not kept: $(grep seed "$tmp/bigseed/summary.json" | head -2)"; fail=1; }
check "seed too big" 2 "$bin" run --seed 18446744073709551616 --out "$tmp/seed2"
check "negative seed" 2 "$bin" run --seed -1 --out "$tmp/seed3"
[ ! -e "$tmp/seed2" ] && [ ! -e "$tmp/seed3" ] || { echo "FAIL a refused seed wrote output"; fail=1; }
# Options are checked before any work.
check "render needs full logs" 2 "$bin" run --logs summary --render --out "$tmp/rs"
[ ! -e "$tmp/rs" ] || { echo "FAIL --render --logs summary ran"; fail=1; }
check "render bad size before the run" 2 "$bin" run --render --size 12 --out "$tmp/rsz"
[ ! -e "$tmp/rsz" ] || { echo "FAIL a bad --size ran first"; fail=1; }
touch "$tmp/afile"
check "out is a file" 2 "$bin" run --out "$tmp/afile" --quiet
check "empty world" 2 "$bin" validate /dev/null
check "folder as world" 2 "$bin" validate /
# --force removes the old run's files first: no old trajectory beside a new summary.
check "full run" 0 "$bin" run --set stop.max_time=200 --out "$tmp/fr" --quiet
check "force summary over full" 0 "$bin" run --set stop.max_time=100 --logs summary --out "$tmp/fr" --quiet --force
[ ! -e "$tmp/fr/trajectory.csv" ] || { echo "FAIL --force left the old trajectory.csv"; fail=1; }
# A run holds its folder: a second one into it at the same time is refused (flock(1)
# holds the lock here, as a running levysim would).
mkdir -p "$tmp/locked"
check "locked folder" 2 flock "$tmp/locked" "$bin" run --set stop.max_time=100 --out "$tmp/locked" --quiet
grep -q "another levysim run is writing" "$tmp/err" || { echo "FAIL lock message: $(cat "$tmp/err")"; fail=1; }
[ ! -e "$tmp/locked/summary.json" ] || { echo "FAIL a locked folder was written"; fail=1; }
# Sweeps: one axis per key; merges are complete or say what is missing, and never
# change their inputs.
check "grid key twice" 2 "$bin" sweep worlds/paper_two_clusters.yaml --grid search.mu=1.5 --grid search.mu=2.5 --out "$tmp/dup" --quiet
grep -q "given twice" "$tmp/err" || { echo "FAIL duplicate grid message: $(cat "$tmp/err")"; fail=1; }
sum_before=$(cd "$tmp/sh0" && ls -lA --time-style=full-iso && md5sum *)
check "merge of one shard of two" 2 "$bin" merge "$tmp/shp" "$tmp/sh0"
grep -q "4 of the sweep's 8 trials are in none of these shards" "$tmp/err" || { echo "FAIL partial merge message: $(cat "$tmp/err")"; fail=1; }
[ ! -e "$tmp/shp/trials.csv" ] || { echo "FAIL a refused merge wrote trials.csv"; fail=1; }
check "merge --partial" 0 "$bin" merge "$tmp/shp2" "$tmp/sh0" --partial
grep -q "4 trials of the sweep are missing" "$tmp/out" || { echo "FAIL --partial does not say what is missing"; fail=1; }
[ "$sum_before" = "$(cd "$tmp/sh0" && ls -lA --time-style=full-iso && md5sum *)" ] || { echo "FAIL merge modified its input shard"; fail=1; }
# The identity of a sweep is its worlds' content: an edited world file is refused on resume.
cp worlds/paper_two_clusters.yaml "$tmp/edit.yaml"
check "sweep to resume" 0 "$bin" sweep "$tmp/edit.yaml" --trials 2 --out "$tmp/swe" --quiet
sed -i 's/detection_radius: 10/detection_radius: 9/' "$tmp/edit.yaml"
check "resume after the world changed" 2 "$bin" sweep "$tmp/edit.yaml" --trials 2 --out "$tmp/swe" --quiet --resume
grep -q "world's content" "$tmp/err" || { echo "FAIL edited world not named: $(cat "$tmp/err")"; fail=1; }
# What is read back from disk is input: a corrupt sweep.db row is exit 2 with the file.
cp -r "$tmp/sh1" "$tmp/bad_shard"
sqlite3 "$tmp/bad_shard/sweep.db" "update trials set point = 99 where rowid = (select min(rowid) from trials); update trials set status = NULL where rowid = (select max(rowid) from trials)"
cp -r "$tmp/paper_two_clusters" "$tmp/bad_run"
sed -i 's/"arrival_order": \[/"arrival_order": [7, /' "$tmp/bad_run/summary.json"
check "render of a corrupt summary" 2 "$bin" render "$tmp/bad_run" --out "$tmp/png_bad"
grep -q "arrival_order names cluster 7" "$tmp/err" || { echo "FAIL corrupt arrival_order: $(cat "$tmp/err")"; fail=1; }
[ ! -e "$tmp/png_bad/top.png" ] || { echo "FAIL a corrupt run was half rendered"; fail=1; }
sed -i 's/"status": "[a-z_]*"/"status": 5/' "$tmp/bad_run/summary.json"
check "table of a corrupt summary" 2 "$bin" table "$tmp/bad_run"
cp -r "$tmp/sh1" "$tmp/wal_shard"
printf 'not yet checkpointed' > "$tmp/wal_shard/sweep.db-wal"
check "merge of a shard with a pending WAL" 2 "$bin" merge "$tmp/shw" "$tmp/sh0" "$tmp/wal_shard"
grep -q "sweep.db-wal holds trials" "$tmp/err" || { echo "FAIL pending WAL not refused: $(cat "$tmp/err")"; fail=1; }
check "merge of a corrupt shard" 2 "$bin" merge "$tmp/shb" "$tmp/sh0" "$tmp/bad_shard"
grep -q "bad_shard/sweep.db: trials row" "$tmp/err" || { echo "FAIL corrupt shard not named: $(cat "$tmp/err")"; fail=1; }
if [ "$mpi" = OFF ]; then
  # Without MPI, the threaded sweep works, and a launcher's environment is refused: N
  # copies of one sweep would fight over its folder.
  check "sweep without MPI" 0 "$bin" sweep worlds/paper_two_clusters.yaml --trials 2 --out "$tmp/nompi" --quiet
  check "no MPI, under mpirun" 2 env OMPI_COMM_WORLD_SIZE=2 "$bin" sweep worlds/paper_two_clusters.yaml --trials 2 --out "$tmp/nompi2" --quiet
  grep -q "built without MPI" "$tmp/err" || { echo "FAIL no message for a launcher without MPI"; fail=1; }
fi

# Logging: run.log and sweep.log take every level; -q and --log-level govern stderr only.
check "run -q" 0 "$bin" run --logs summary --out "$tmp/logged" -q --set stop.max_flights=20
[ ! -s "$tmp/err" ] || { echo "FAIL run -q wrote to stderr: $(cat "$tmp/err")"; fail=1; }
grep -q "debug   levysim $version: .* run --logs summary" "$tmp/logged/run.log" || { echo "FAIL run.log lacks the version and command: $(cat "$tmp/logged/run.log")"; fail=1; }
grep -q "info    run: paper_two_clusters, seed 1" "$tmp/logged/run.log" || { echo "FAIL run.log lacks the info line"; fail=1; }
grep -q "debug   run: status max_flights" "$tmp/logged/run.log" || { echo "FAIL run.log lacks the status"; fail=1; }
check "run --log-level debug" 0 "$bin" --log-level debug run --logs summary --out "$tmp/logged" --force --set stop.max_flights=20
grep -q "^run: status max_flights" "$tmp/err" || { echo "FAIL --log-level debug: $(cat "$tmp/err")"; fail=1; }
[ "$(grep -c "levysim $version:" "$tmp/logged/run.log")" = 1 ] || { echo "FAIL --force kept the old run.log"; fail=1; }
check "run -v after the subcommand" 0 "$bin" run -v --logs summary --out "$tmp/logged" --force --set stop.max_flights=20
grep -q "^run: world " "$tmp/err" || { echo "FAIL -v: $(cat "$tmp/err")"; fail=1; }
check "run --log-level off" 0 "$bin" run --log-level off --logs summary --out "$tmp/logged" --force --set stop.max_flights=20
[ ! -s "$tmp/err" ] || { echo "FAIL --log-level off wrote to stderr"; fail=1; }
check "bad --log-level" 2 "$bin" run --log-level loud --out "$tmp/never"
[ ! -e "$tmp/never" ] || { echo "FAIL a bad --log-level made the output folder"; fail=1; }
grep -q "info    sweep: 8 trials to run" "$tmp/sw/sweep.log" || { echo "FAIL sweep.log: $(cat "$tmp/sw/sweep.log")"; fail=1; }
check "bench --startup" 0 "$bin" bench --startup --repeats 1
grep -q "levysim validate (paper world)" "$tmp/out" || { echo "FAIL bench --startup: $(cat "$tmp/out")"; fail=1; }

[ $fail = 0 ] && echo "cli: all passed"
exit $fail
