#!/usr/bin/env bash
# The MPI sweep, end to end on one machine: 2 and 3 ranks, and 2 ranks of 2 threads,
# give the threaded sweep's files byte for byte; a worker rank killed mid-sweep loses nothing that --resume does
# not finish, and duplicates nothing; an MPI shard merged with a threaded one equals the
# whole; bad input is reported once, with exit code 2.
# Usage: mpi_test.sh LEVYSIM MPIEXEC SOURCE_DIR
set -uo pipefail
bin=$1
mpiexec=$2
root=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
# OpenMPI refuses to start as root without these (CI containers run as root), and
# needs --oversubscribe for more ranks than cores.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpi=("$mpiexec" --oversubscribe)
# Under AddressSanitizer (tools/test's second run), leak checking is off for MPI ranks
# only: OpenMPI's plugins leak at MPI_Finalize and are unloaded before LeakSanitizer
# reports, so their frames cannot be named in a suppression. ASan and UBSan stay on.
if [ -n "${ASAN_OPTIONS:-}" ]; then
  mpi=(env "ASAN_OPTIONS=$ASAN_OPTIONS:detect_leaks=0" "${mpi[@]}")
fi
world=$root/worlds/paper_two_clusters.yaml
spec=(--grid search.mu=1.5:2.5:0.5 --trials 40 --no-charts -q)
failures=0
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}
same() {  # same DIR_A DIR_B: trials.csv and summary.csv byte-identical
  cmp -s "$1/trials.csv" "$2/trials.csv" || fail "$2/trials.csv differs from $1/trials.csv"
  cmp -s "$1/summary.csv" "$2/summary.csv" || fail "$2/summary.csv differs from $1/summary.csv"
}
rows() {
  sqlite3 "$1/sweep.db" "select count(*) from trials"
}

"$bin" sweep "$world" "${spec[@]}" --threads 2 --out ref || fail "threaded reference sweep"
total=$(rows ref)
[ "$total" = 120 ] || fail "reference has $total trials, expected 120"

"${mpi[@]}" -np 2 "$bin" sweep "$world" "${spec[@]}" --out np2 || fail "2 ranks: exit $?"
same ref np2
# sweep.log (rank 0 writes it) names the rank in every line, -q or not.
grep -q "^[0-9T:.-]*Z info    \[rank 0\] sweep: 120 trials to run" np2/sweep.log ||
  fail "np2/sweep.log lacks its rank: $(head -3 np2/sweep.log)"
[ "$(grep -vc "\[rank 0\]" np2/sweep.log)" = 0 ] || fail "np2/sweep.log has lines without the rank"
"${mpi[@]}" -np 3 "$bin" sweep "$world" "${spec[@]}" --threads 1 --out np3 || fail "3 ranks: exit $?"
same ref np3
# Ensemble curves cross the ranks with their rows.
"$bin" sweep "$world" "${spec[@]}" --threads 2 --curves 11 --out ref_curves || fail "threaded --curves sweep"
"${mpi[@]}" -np 3 "$bin" sweep "$world" "${spec[@]}" --threads 1 --curves 11 --out np3_curves ||
  fail "3 ranks --curves: exit $?"
cmp -s ref_curves/curves.csv np3_curves/curves.csv || fail "np3_curves/curves.csv differs from the threaded one"
[ "$(sqlite3 np3_curves/sweep.db "select count(*) from curves")" = 120 ] || fail "np3_curves: not 120 curves stored"
# One rank per "host" with a thread pool each.
"${mpi[@]}" -np 2 --bind-to none "$bin" sweep "$world" "${spec[@]}" --threads 2 --out pools ||
  fail "2 ranks x 2 threads: exit $?"
same ref pools

# A worker rank dies (SIGKILL, as a lost host would) after reporting 3 rows; mpirun
# ends the job. The trials handed to it were never committed, so some are missing.
LEVYSIM_FAULT_KILL_RANK=1:3 "${mpi[@]}" -np 3 "$bin" sweep "$world" "${spec[@]}" --threads 1 \
  --out killed >/dev/null 2>killed.err
rc=$?
[ "$rc" -ne 0 ] || fail "a killed rank should fail the job"
kept=$(rows killed)
if ! [ "$kept" -lt "$total" ]; then fail "the killed job kept $kept of $total trials"; fi
"${mpi[@]}" -np 2 "$bin" sweep "$world" --grid search.mu=1.5:2.5:0.5 --trials 40 --no-charts \
  --out killed --resume >resume.out 2>&1 || fail "resume after the kill: exit $?"
grep -q "$((total - kept)) run now, $kept already done" resume.out ||
  fail "resume should run exactly the $((total - kept)) missing trials: $(tail -1 resume.out)"
same ref killed

# Shards: one under MPI, one threaded, merged: the whole sweep.
"${mpi[@]}" -np 2 "$bin" sweep "$world" "${spec[@]}" --shard 0/2 --out s0 || fail "MPI shard"
"$bin" sweep "$world" "${spec[@]}" --shard 1/2 --out s1 || fail "threaded shard"
"$bin" merge merged s0 s1 >/dev/null || fail "merge"
same ref merged

# Bad input: exit 2, one message (from rank 0), no output folder.
"${mpi[@]}" -np 2 "$bin" sweep "$world" "${spec[@]}" --set stop.max_time=-1 --out bad \
  >bad.out 2>&1
rc=$?
[ "$rc" = 2 ] || fail "bad input under MPI: exit $rc, expected 2"
n=$(grep -c "stop.max_time: must be > 0" bad.out)
[ "$n" = 1 ] || fail "bad input reported $n times, expected once"
[ ! -e bad ] || fail "bad input created its output folder"
# An existing sweep without --resume: refused, exit 2, the database untouched.
before=$(rows np2)
"${mpi[@]}" -np 2 "$bin" sweep "$world" "${spec[@]}" --out np2 >again.out 2>&1
rc=$?
[ "$rc" = 2 ] || fail "existing sweep under MPI: exit $rc, expected 2"
grep -q "already holds a sweep" again.out || fail "no message for an existing sweep"
[ "$(rows np2)" = "$before" ] || fail "the refused run changed sweep.db"

# Rank 0 fails to store (a full disk, through a test hook) while a worker waits for
# replies: every rank ends within seconds with the reason, not a deadlock in finalize.
# (timeout only guards against that hang; it is not a sleep.)
LEVYSIM_FAULT_STORAGE_AFTER=3 timeout 120 "${mpi[@]}" -np 2 "$bin" sweep "$world" "${spec[@]}" \
  --out full >full.out 2>&1
rc=$?
[ "$rc" != 0 ] && [ "$rc" != 124 ] || fail "rank 0 failing to store: exit $rc (124: it hung)"
grep -q "storing trials failed" full.out || fail "no message when rank 0 cannot store: $(tail -3 full.out)"

if [ "$failures" -ne 0 ]; then
  echo "$failures MPI check(s) failed"
  exit 1
fi
echo "MPI sweeps: all checks passed"
