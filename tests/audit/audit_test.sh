#!/usr/bin/env bash
# audit_test.sh LEVYSIM_BINARY SOURCE_DIR
#
# Generates levysim run folders over a matrix of worlds (foraging x boundary x
# dimension, every search.collect value, brownian and ballistic policies, several
# seeds), audits them all with the independent brute-force auditor audit_run.py,
# then proves the auditor can fail: copies of one real run folder with injected
# faults must each be reported (non-zero exit).
# Exit status: 0 when every real folder is clean and every injected fault is caught.
set -euo pipefail

if [[ $# -ne 2 ]]; then
    echo "usage: $0 LEVYSIM_BINARY SOURCE_DIR" >&2
    exit 2
fi
BIN=$(readlink -f "$1")
SRC=$(readlink -f "$2")
PY=/usr/bin/python3            # Debian's Python with numpy (another python3 may be first on PATH)
AUDIT="$SRC/tests/audit/audit_run.py"
W="$SRC/worlds"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
START=$(date +%s.%N)

RUNS="$TMP/runs"
mkdir -p "$RUNS"
: > "$TMP/list"

# run NAME WORLD [levysim run options...]: one run folder, appended to the audit list.
run() {
    local name=$1 world=$2
    shift 2
    "$BIN" run "$W/$world" --out "$RUNS/$name" --force -q "$@"
    echo "$RUNS/$name" >> "$TMP/list"
}

# --- Worlds (all sizes chosen for many detections / revisits in a few seconds) -------
# DF 2D: the paper's two clusters (r_d = 10 m, c = 0.5 m; ~1500 rewards).
DF2=(paper_two_clusters.yaml --set stop.max_time=2500)
# DF 3D: the paper's four clusters in a cube (r_d = 10 m; 3500 rewards).
DF3=(paper_four_clusters_3d.yaml --set stop.max_time=700)
# NDF 2D: a dense Poisson field, r_d = 1, r_o = 2: ~1.3 rewards within r_d of a reward,
# ~5 within r_o, so most visits leave hidden rewards behind and many are revisited.
NDF2=(viswanathan_nondestructive.yaml --set 'arena.min=[-25,-25]' --set 'arena.max=[25,25]'
      --set rewards.poisson.density=0.4 --set search.restart_distance=2 --set stop.max_time=1200)
# NDF 3D: a dense Poisson cube, r_d = 1, r_o = 1.5.
NDF3=(viswanathan_nondestructive.yaml --set dimensions=3 --set 'start=[0,0,0]'
      --set 'arena.min=[-12,-12,-12]' --set 'arena.max=[12,12,12]'
      --set rewards.poisson.density=0.15 --set search.restart_distance=1.5 --set stop.max_time=1200)

for b in truncate reflect periodic; do
    for s in 1 2; do
        run "df2_${b}_s$s"  "${DF2[@]}"  --set arena.boundary=$b --seed $s
        run "df3_${b}_s$s"  "${DF3[@]}"  --set arena.boundary=$b --seed $s
        run "ndf2_${b}_s$s" "${NDF2[@]}" --set arena.boundary=$b --seed $s
        run "ndf3_${b}_s$s" "${NDF3[@]}" --set arena.boundary=$b --seed $s
    done
done
# Every search.collect value, destructive: the clustered worlds and a dense periodic
# Poisson field (c = 0.1, r_d = 1) where rewards are passed within c on the way.
for c in picked arrival path; do
    for s in 3 4; do
        run "df2_collect_${c}_s$s" "${DF2[@]}" --set search.collect=$c --seed $s
        run "dfp_collect_${c}_s$s" viswanathan_destructive.yaml --set 'arena.min=[-25,-25]' \
            --set 'arena.max=[25,25]' --set rewards.poisson.density=0.4 \
            --set search.collect_radius=0.3 --set stop.max_time=1000 --set search.collect=$c --seed $s
    done
    run "df3_collect_${c}_s5" "${DF3[@]}" --set search.collect=$c --set arena.boundary=reflect --seed 5
done
# NDF with clusters (cluster bookkeeping for visits) and the theory world.
run ndf_clusters_s1 paper_two_clusters.yaml --set search.foraging=non_destructive --set stop.max_time=2500 --seed 1
run poisson_field_s1 poisson_field.yaml --set 'arena.min=[-40,-40]' --set 'arena.max=[40,40]' \
    --set rewards.poisson.density=0.15 --set stop.max_time=1500 --seed 1
# Policies: brownian and ballistic, in both foraging modes.
for p in brownian ballistic; do
    for s in 6 7; do
        run "df2_${p}_s$s"  "${DF2[@]}"  --set search.policy=$p --set arena.boundary=reflect --seed $s
        run "ndf2_${p}_s$s" "${NDF2[@]}" --set search.policy=$p --set arena.boundary=periodic --seed $s
    done
done
GEN=$(date +%s.%N)

# --- Audit every real folder (two processes: the test may use 2 cores) ---------------
mapfile -t FOLDERS < "$TMP/list"
half=$(( (${#FOLDERS[@]} + 1) / 2 ))
set +e
"$PY" "$AUDIT" "${FOLDERS[@]:0:$half}" > "$TMP/audit1.txt" 2>&1 &
p1=$!
"$PY" "$AUDIT" "${FOLDERS[@]:$half}" > "$TMP/audit2.txt" 2>&1
rc2=$?
wait $p1
rc1=$?
set -e
cat "$TMP/audit1.txt" "$TMP/audit2.txt" | grep -v '^audit: ' > "$TMP/violations.txt" || true
nviol=$(wc -l < "$TMP/violations.txt")
nchecks=$(cat "$TMP/audit1.txt" "$TMP/audit2.txt" | sed -n 's/^audit: [0-9]* folders, \([0-9]*\) checks.*/\1/p' | awk '{s+=$1} END {print s+0}')
real_fail=0
if [[ $rc1 -ne 0 || $rc2 -ne 0 ]]; then
    real_fail=1
    echo "--- violations on real run folders (first 40 lines; counts per folder and kind below)"
    head -n 40 "$TMP/violations.txt"
    echo "--- violation counts (folder: kind)"
    sed -E 's#^'"$RUNS"'/##; s/(line|lines) [0-9-]+/\1 #/; s/-?[0-9][0-9.e+-]*/#/g' "$TMP/violations.txt" \
        | cut -c1-110 | sort | uniq -c | sort -rn | head -n 40
    if [[ $rc1 -eq 2 || $rc2 -eq 2 ]]; then
        echo "audit: malformed input in a real run folder" >&2
    fi
fi
echo "audit: ${#FOLDERS[@]} folders, $nchecks checks, $nviol violations"
AUD=$(date +%s.%N)

# --- Prove the auditor can fail: injected faults -------------------------------------
# Copies of real run folders with one injected fault each. A fault counts as reported
# only if the auditor exits non-zero AND reports more lines of the kind the fault must
# trigger (an extended regex) than on the untouched folder, so a fault is never
# "caught" merely by a pre-existing violation.
FAULTS="$TMP/faults"
mkdir -p "$FAULTS"
inject_fail=0
"$BIN" run "$W/paper_two_clusters.yaml" --set stop.max_time=1500 --set search.collect=arrival \
    --seed 2 --out "$FAULTS/base_df" --force -q
"$BIN" run "$W/${NDF2[0]}" "${NDF2[@]:1}" --set arena.boundary=periodic --seed 1 \
    --out "$FAULTS/base_ndf" --force -q
"$BIN" run "$W/viswanathan_destructive.yaml" --set 'arena.min=[-25,-25]' --set 'arena.max=[25,25]' \
    --set rewards.poisson.density=0.4 --set search.collect_radius=0.3 --set stop.max_time=600 \
    --set search.collect=arrival --seed 3 --out "$FAULTS/base_dfp" --force -q
cat > "$TMP/inject.py" <<'EOF'
"""Fault injectors for audit_test.sh: python3 inject.py FOLDER 'call(d)'."""
import csv, json, os, sys


def rd(d, f):
    with open(os.path.join(d, f), newline="") as fh:
        return list(csv.reader(fh))


def wr(d, f, rows):
    with open(os.path.join(d, f), "w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)


def middle(idx):
    if not idx:
        raise SystemExit("nothing to inject into")
    return idx[len(idx) // 2]


def del_detect(d):
    """Delete one detect event and its whole Mode B (events up to its mode_forage)."""
    ev = rd(d, "events.csv")
    # a detection at r_d on a real flight (not a zero-length flight right after a
    # mode_forage), with no cluster bookkeeping around it
    det = [i for i in range(1, len(ev)) if ev[i][1] == "detect"
           and not (ev[i - 1][1] == "mode_forage" and ev[i - 1][0] == ev[i][0])
           and not any(ev[j][1].startswith("cluster") for j in range(i, min(i + 4, len(ev))))]
    i = middle(det)
    j = i
    while ev[j][1] != "mode_forage":
        j += 1
    wr(d, "events.csv", ev[:i] + ev[j + 1:])


def alive(d):
    rw = rd(d, "rewards.csv")
    taken = {r[2] for r in rd(d, "events.csv")[1:] if r[1] in ("collect", "visit", "detect", "approach")}
    return rw, [i for i in range(1, len(rw)) if rw[i][5] == "" and rw[i][0] not in taken]


def reward_on_forage_segment(d):
    """Move one never-touched reward onto the midpoint of a long Mode A segment."""
    tr = rd(d, "trajectory.csv")
    segs = [i for i in range(2, len(tr)) if tr[i][4] == "forage" and float(tr[i][0]) > float(tr[i - 1][0])]
    segs.sort(key=lambda i: float(tr[i][0]) - float(tr[i - 1][0]))
    i = segs[-len(segs) // 4]   # a long one, not necessarily the longest
    mid = [(float(tr[i - 1][k]) + float(tr[i][k])) / 2 for k in (1, 2, 3)]
    rw, al = alive(d)
    r = middle(al)
    rw[r][2:5] = [repr(v) for v in mid]
    wr(d, "rewards.csv", rw)


def dup_collect(d):
    """Duplicate one collect event."""
    ev = rd(d, "events.csv")
    i = middle([i for i in range(1, len(ev)) if ev[i][1] == "collect"])
    wr(d, "events.csv", ev[:i + 1] + [list(ev[i])] + ev[i + 1:])


def shift_event(d, kind, dx):
    """Shift one `kind` event's position, and the path vertex there, by dx along x."""
    ev = rd(d, "events.csv")
    i = middle([i for i in range(1, len(ev)) if ev[i][1] == kind])
    t, x = ev[i][0], ev[i][4]
    for j in range(1, len(ev)):
        if ev[j][0] == t and ev[j][4] == x:
            ev[j][4] = repr(float(x) + dx)
    wr(d, "events.csv", ev)
    tr = rd(d, "trajectory.csv")
    for j in range(1, len(tr)):
        if tr[j][0] == t and tr[j][1] == x:
            tr[j][1] = repr(float(x) + dx)
    wr(d, "trajectory.csv", tr)


def stretch_vertex(d):
    """Move one interior forage vertex by 0.01 m (segment length != speed x time)."""
    tr = rd(d, "trajectory.csv")
    j = middle([j for j in range(2, len(tr) - 1) if tr[j][4] == "forage"
                and float(tr[j][0]) > float(tr[j - 1][0]) and float(tr[j + 1][0]) > float(tr[j][0])])
    tr[j][2] = repr(float(tr[j][2]) + 0.01)
    wr(d, "trajectory.csv", tr)


def drop_flight_row(d):
    """Delete one flights.csv row."""
    fl = rd(d, "flights.csv")
    wr(d, "flights.csv", fl[:len(fl) // 2] + fl[len(fl) // 2 + 1:])


def _summary(d, fn):
    p = os.path.join(d, "summary.json")
    with open(p) as fh:
        s = json.load(fh)
    fn(s)
    with open(p, "w") as fh:
        json.dump(s, fh, indent=2)


def bump_summary(d, key, delta):
    _summary(d, lambda s: s.__setitem__(key, s[key] + delta))


def bump_cluster(d, key, delta):
    def f(s):
        c = [c for c in s["clusters"] if c.get(key) is not None][0]
        c[key] += delta
    _summary(d, f)


def bad_header(d):
    ev = rd(d, "events.csv")
    ev[0][1] = "what"
    wr(d, "events.csv", ev)


def remove_file(d, f):
    os.remove(os.path.join(d, f))


if __name__ == "__main__":
    d = sys.argv[1]
    eval(sys.argv[2])
EOF

# fault NAME BASE 'call(d)' REGEX
fault() {
    local name=$1 base=$2 code=$3 regex=$4
    cp -r "$FAULTS/$base" "$FAULTS/$name"
    if ! "$PY" "$TMP/inject.py" "$FAULTS/$name" "$code"; then
        echo "FAULT $name: could not inject"
        inject_fail=1
        return 0
    fi
    local rc=0
    "$PY" "$AUDIT" "$FAULTS/$name" > "$FAULTS/$name.txt" 2>&1 || rc=$?
    [[ -f "$FAULTS/$base.txt" ]] || "$PY" "$AUDIT" "$FAULTS/$base" > "$FAULTS/$base.txt" 2>&1 || true
    local nf nb first
    nf=$(grep -cE -- "$regex" "$FAULTS/$name.txt" || true)
    nb=$(grep -cE -- "$regex" "$FAULTS/$base.txt" || true)
    first=$(grep -E -- "$regex" "$FAULTS/$name.txt" | head -n 1 | sed "s#$FAULTS/##" | cut -c1-200 || true)
    if [[ $rc -ne 0 && $nf -gt $nb ]]; then
        echo "fault $name: reported (exit $rc, $nf vs $nb): $first"
    else
        echo "FAULT $name: NOT reported (exit $rc, /$regex/ $nf lines vs $nb on the base)"
        inject_fail=1
    fi
}
echo "--- injected faults"
fault del_detect        base_dfp 'del_detect(d)'                     'no detect event|without a detection'
fault reward_on_segment base_df  'reward_on_forage_segment(d)'       'without a detection'
fault dup_collect       base_df  'dup_collect(d)'                    'collected again'
fault summary_collected base_df  'bump_summary(d, "rewards_collected", 1)' 'rewards_collected'
fault shift_collect     base_df  'shift_event(d, "collect", 0.01)'   'arrival .* from the point|length .* != speed'
fault traj_speed        base_df  'stretch_vertex(d)'                 'length .* != speed'
fault flights_row       base_df  'drop_flight_row(d)'                'flights'
fault cluster_time      base_df  'bump_cluster(d, "first_detection_time", 1.0)' 'first_detection_time'
fault bad_header        base_df  'bad_header(d)'                     'malformed: .*bad header'
fault missing_file      base_df  'remove_file(d, "flights.csv")'     'malformed: .*missing file'
fault ndf_del_detect    base_ndf 'del_detect(d)'                     'no detect event|without a detection'
fault ndf_on_segment    base_ndf 'reward_on_forage_segment(d)'       'without a detection'
fault shift_visit       base_ndf 'shift_event(d, "visit", 0.01)'     'visit of reward .* ends'
fault summary_visits    base_ndf 'bump_summary(d, "visits", 1)'      'visits'
END=$(date +%s.%N)

awk -v a="$START" -v b="$GEN" -v c="$AUD" -v d="$END" 'BEGIN {
    printf "audit_test: generate %.1f s, audit %.1f s, faults %.1f s, total %.1f s\n", b - a, c - b, d - c, d - a }'
if [[ $real_fail -ne 0 ]]; then
    echo "audit_test: FAIL: violations in real run folders"
fi
if [[ $inject_fail -ne 0 ]]; then
    echo "audit_test: FAIL: an injected fault went unreported"
fi
[[ $real_fail -eq 0 && $inject_fail -eq 0 ]]
