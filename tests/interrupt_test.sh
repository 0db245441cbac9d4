#!/usr/bin/env bash
# Signals sent by the test to a running levysim. Each process is started with its
# stderr on a FIFO; the test reads its start line (printed once the signal handlers are
# in place), then signals it: no sleeps, no races.
#   run + SIGINT        -> exit 130, summary.json says interrupted, the logs so far written
#   quadrotor + SIGTERM -> the same, from the middle of a long leg
#   sweep + SIGINT      -> exit 130, finished trials kept; --resume completes it to the
#                          uninterrupted sweep, byte for byte
# Usage: interrupt_test.sh LEVYSIM SOURCE_DIR
set -uo pipefail
bin=$1
root=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

# start SIGNAL NAME ARGS...: runs levysim ARGS, signals it after its first stderr line,
# and leaves its exit code in $rc and its stderr in $tmp/NAME.err.
start() {
  local sig=$1 name=$2
  shift 2
  mkfifo "$tmp/$name.fifo"
  "$bin" "$@" 2>"$tmp/$name.fifo" &
  local pid=$!
  exec 3<"$tmp/$name.fifo"
  local line
  IFS= read -r line <&3
  echo "$line" >"$tmp/$name.err"
  kill "-$sig" "$pid"
  cat <&3 >>"$tmp/$name.err"
  exec 3<&-
  wait "$pid"
  rc=$?
}

status_of() {
  grep -o '"status": *"[a-z_]*"' "$1/summary.json" | head -1 | sed -E 's/.*"([a-z_]+)"$/\1/'
}

# A kinematic run that would go on for 1e9 s.
start INT run run "$root/worlds/paper_single_cluster.yaml" --set stop.max_time=1e9 \
  --set stop.max_flights=1000000000000 --set stop.when=max_time --out "$tmp/run"
[ "$rc" = 130 ] || fail "interrupted run: exit $rc, expected 130 ($(cat "$tmp/run.err"))"
[ "$(status_of "$tmp/run")" = interrupted ] || fail "interrupted run: summary status $(status_of "$tmp/run")"
for f in trajectory.csv flights.csv events.csv rewards.csv; do
  [ -s "$tmp/run/$f" ] || fail "interrupted run: no $f"
done
grep -q "interrupted at t = " "$tmp/run.err" || fail "interrupted run: no message"
grep -q '\.tmp\.' <<<"$(ls "$tmp/run")" && fail "interrupted run: temporary files left behind"

# The quadrotor, on legs of up to 1e300 m: stopped inside a leg, not at its end.
start TERM quad run "$root/worlds/quadrotor_two_clusters.yaml" --set search.mu=1.000001 \
  --set search.max_flight=1e300 --set stop.max_time=1e9 --set stop.when=max_time --out "$tmp/quad"
[ "$rc" = 130 ] || fail "interrupted quadrotor: exit $rc, expected 130"
[ "$(status_of "$tmp/quad")" = interrupted ] || fail "interrupted quadrotor: status $(status_of "$tmp/quad")"

# One ballistic flight in an empty periodic arena, wrapping until t = 1e12 s: the signal
# acts inside the flight (it used to be seen only when the flight ended, minutes later).
start TERM wrap run "$root/worlds/paper_single_cluster.yaml" --set search.policy=ballistic \
  --set arena.boundary=periodic --set 'rewards.clusters[0].count=0' --set stop.max_time=1e12 \
  --set stop.when=max_time --logs summary --out "$tmp/wrap"
[ "$rc" = 130 ] || fail "interrupted wrapping flight: exit $rc, expected 130"
[ "$(status_of "$tmp/wrap")" = interrupted ] || fail "interrupted wrapping flight: status $(status_of "$tmp/wrap")"

# Two interrupts while the outputs are being written (a test hook raises them after the
# first block of the first file): the second ends the process at once, and no temporary
# file is left behind.
LEVYSIM_FAULT_SIGNAL_IN_WRITE=1 "$bin" run "$root/worlds/paper_single_cluster.yaml" \
  --set stop.max_time=500 --out "$tmp/twice" 2>/dev/null
rc=$?
[ "$rc" = 130 ] || fail "second interrupt in a write: exit $rc, expected 130"
grep -q '\.tmp\.' <<<"$(ls "$tmp/twice")" && fail "second interrupt left a temporary file: $(ls "$tmp/twice")"
[ ! -e "$tmp/twice/summary.json" ] || fail "second interrupt: a summary.json claims a finished run"

# A sweep of 1200 trials, interrupted, then resumed. (600 once finished, on a busy machine,
# before the test was scheduled to send its signal: then nothing was interrupted.)
spec=("$root/worlds/paper_two_clusters.yaml" --grid search.mu=1.5:2.5:0.5 --trials 400
  --no-charts --threads 2)
start INT sweep sweep "${spec[@]}" --out "$tmp/sweep"
[ "$rc" = 130 ] || fail "interrupted sweep: exit $rc, expected 130"
[ -s "$tmp/sweep/trials.csv" ] || fail "interrupted sweep: no trials.csv"
kept=$(($(wc -l <"$tmp/sweep/trials.csv") - 1))
[ "$kept" -lt 1200 ] || fail "interrupted sweep kept $kept of 1200 trials"
"$bin" sweep "${spec[@]}" --out "$tmp/sweep" --resume -q || fail "resume: exit $?"
"$bin" sweep "${spec[@]}" --out "$tmp/whole" -q || fail "whole sweep: exit $?"
cmp -s "$tmp/sweep/trials.csv" "$tmp/whole/trials.csv" || fail "resumed sweep differs from the whole"
cmp -s "$tmp/sweep/summary.csv" "$tmp/whole/summary.csv" || fail "resumed summary differs"

if [ "$failures" -ne 0 ]; then
  echo "$failures interrupt check(s) failed"
  exit 1
fi
echo "interrupts: all checks passed"
