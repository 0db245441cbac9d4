#!/usr/bin/env bash
# audit_test.sh LEVYSIM_BINARY SOURCE_DIR
#
# Generates levysim run folders over a matrix of worlds (foraging x boundary x
# dimension, every search.collect value, brownian and ballistic policies, several
# seeds), audits them all with the independent brute-force auditor audit_run.py,
# then proves the auditor can fail: copies of real run folders with one injected
# fault each must each be reported (non-zero exit and a new violation of the expected
# kind).
# Exit status: 0 when every real folder is clean and every injected fault is caught.
# Set AUDIT_VIOLATIONS_OUT=FILE to keep the full list of violations on real folders.
# Runs in ~20 s on 2 cores (generation ~2 s, audit ~9 s in 2 processes, faults ~7 s).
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
# DF 2D clusters: the paper's two clusters (r_d = 10 m, c = 0.5 m; 1500 rewards): long
# Mode B chains, cluster bookkeeping, walls near the start corner.
DF2=(paper_two_clusters.yaml --set stop.max_time=2500)
# DF 3D clusters: the paper's four clusters in a cube (r_d = 10 m; 3500 rewards).
DF3=(paper_four_clusters_3d.yaml --set stop.max_time=700)
# DF Poisson fields (Viswanathan's destructive world, shrunk): r_d = 1, c = 0.3, about
# one reward per 2.5 m^2 (2D) or 7 m^3 (3D): hundreds of detections per run.
DFP2=(viswanathan_destructive.yaml --set 'arena.min=[-25,-25]' --set 'arena.max=[25,25]'
      --set rewards.poisson.density=0.4 --set search.collect_radius=0.3 --set stop.max_time=800)
DFP3=(viswanathan_destructive.yaml --set dimensions=3 --set 'start=[0,0,0]'
      --set 'arena.min=[-10,-10,-10]' --set 'arena.max=[10,10,10]'
      --set rewards.poisson.density=0.15 --set search.collect_radius=0.3 --set stop.max_time=800)
# NDF 2D: a dense Poisson field, r_d = 1, r_o = 2: ~1.3 rewards within r_d of a reward,
# ~5 within r_o, so most visits leave hidden rewards behind and many are revisited.
NDF2=(viswanathan_nondestructive.yaml --set 'arena.min=[-25,-25]' --set 'arena.max=[25,25]'
      --set rewards.poisson.density=0.4 --set search.restart_distance=2 --set stop.max_time=1200)
# NDF 3D: a dense Poisson cube, r_d = 1, r_o = 1.5 (~0.6 rewards within r_d, 2 within r_o).
NDF3=(viswanathan_nondestructive.yaml --set dimensions=3 --set 'start=[0,0,0]'
      --set 'arena.min=[-12,-12,-12]' --set 'arena.max=[12,12,12]'
      --set rewards.poisson.density=0.15 --set search.restart_distance=1.5 --set stop.max_time=1200)

# Foraging x boundary x dimension, two seeds each (clustered and Poisson worlds for DF).
for b in truncate reflect periodic; do
    for s in 1 2; do
        run "df2_${b}_s$s"  "${DF2[@]}"  --set arena.boundary=$b --seed $s
        run "df3_${b}_s$s"  "${DF3[@]}"  --set arena.boundary=$b --seed $s
        run "dfp2_${b}_s$s" "${DFP2[@]}" --set arena.boundary=$b --seed $s
        run "dfp3_${b}_s$s" "${DFP3[@]}" --set arena.boundary=$b --seed $s
        run "ndf2_${b}_s$s" "${NDF2[@]}" --set arena.boundary=$b --seed $s
        run "ndf3_${b}_s$s" "${NDF3[@]}" --set arena.boundary=$b --seed $s
    done
done
# Every search.collect value, destructive, several seeds: clusters (2D, 3D reflect),
# the dense Poisson field, and small clustered worlds that run to completion
# (status completed, depleted clusters, stop.when = all_collected).
for c in picked arrival path; do
    for s in 3 4; do
        run "df2_collect_${c}_s$s" "${DF2[@]}" --set search.collect=$c --seed $s
        run "dfp2_collect_${c}_s$s" "${DFP2[@]}" --set search.collect=$c --set arena.boundary=periodic --seed $s
        run "done_collect_${c}_s$s" paper_two_clusters.yaml --set 'rewards.clusters[0].count=20' \
            --set 'rewards.clusters[1].count=30' --set search.collect=$c --seed $s
    done
    run "df3_collect_${c}_s5" "${DF3[@]}" --set search.collect=$c --set arena.boundary=reflect --seed 5
    run "dfp3_collect_${c}_s5" "${DFP3[@]}" --set search.collect=$c --set arena.boundary=periodic --seed 5
done
# The limit c = r_d (the spec allows c <= r_d) with `path`: collection and detection
# fall on the same point.
run dfp2_path_c_eq_rd "${DFP2[@]}" --set search.collect_radius=1 --set search.collect=path --seed 9
# Start inside a cluster: Mode B at t = 0 without a detect.
run df2_start_in_cluster paper_two_clusters.yaml --set 'start=[40,50]' --set stop.max_time=800 --seed 1
# NDF with clusters (cluster bookkeeping for visits) and the theory world.
run ndf_clusters_s1 paper_two_clusters.yaml --set search.foraging=non_destructive --set stop.max_time=2500 --seed 1
run poisson_field_s1 poisson_field.yaml --set 'arena.min=[-40,-40]' --set 'arena.max=[40,40]' \
    --set rewards.poisson.density=0.15 --set stop.max_time=1500 --seed 1
# Policies: brownian and ballistic, in both foraging modes and all boundaries.
for p in brownian ballistic; do
    run "dfp2_${p}_reflect"  "${DFP2[@]}" --set search.policy=$p --set arena.boundary=reflect --seed 6
    run "dfp2_${p}_periodic" "${DFP2[@]}" --set search.policy=$p --set arena.boundary=periodic --seed 7
    run "df2_${p}_truncate"  "${DF2[@]}"  --set search.policy=$p --seed 8
    run "ndf2_${p}_periodic" "${NDF2[@]}" --set search.policy=$p --set arena.boundary=periodic --seed 6
    run "ndf3_${p}_reflect"  "${NDF3[@]}" --set search.policy=$p --set arena.boundary=reflect --seed 7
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
    echo "--- violations on real run folders, by kind: count, folders, first example"
    "$PY" - "$TMP/violations.txt" "$RUNS/" <<'EOF'
import re, sys
kinds = {}
for line in open(sys.argv[1]):
    line = line.rstrip("\n").replace(sys.argv[2], "")
    folder, _, msg = line.partition(": ")
    key = re.sub(r"-?\d[\d.e+-]*", "#", msg)[:90]
    k = kinds.setdefault(key, [0, set(), line])
    k[0] += 1
    k[1].add(re.sub(r"_s\d+$", "", folder))
for key, (n, folders, ex) in sorted(kinds.items(), key=lambda kv: -kv[1][0]):
    print(f"{n:6d} x in {len(folders)} configs ({', '.join(sorted(folders)[:4])}{', ...' if len(folders) > 4 else ''})")
    print(f"         e.g. {ex[:260]}")
EOF
    if [[ $rc1 -eq 2 || $rc2 -eq 2 ]]; then
        echo "audit: malformed input in a real run folder" >&2
    fi
fi
if [[ -n "${AUDIT_VIOLATIONS_OUT:-}" ]]; then
    sed "s#$RUNS/##" "$TMP/violations.txt" > "$AUDIT_VIOLATIONS_OUT"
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
"$BIN" run "$W/paper_two_clusters.yaml" --set stop.max_time=1000 --set search.collect=path \
    --seed 2 --out "$FAULTS/base_path" --force -q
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
    """Move one never-touched reward onto the midpoint of a Mode A segment longer than
    3 r_d (so the flight enters its ball from outside)."""
    with open(os.path.join(d, "summary.json")) as fh:
        s = json.load(fh)
    r_d, v = s["world"]["search"]["detection_radius"], s["world"]["search"]["speed"]
    tr = rd(d, "trajectory.csv")
    segs = [i for i in range(2, len(tr)) if tr[i][4] == "forage"
            and (float(tr[i][0]) - float(tr[i - 1][0])) * v > 3 * r_d]
    i = middle(segs)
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


def drop_collect(d, which):
    """Delete one collect event that is not its approach's target: `which` = "arrival"
    (one collected at the target's arrival) or "path" (one collected on the way)."""
    ev = rd(d, "events.csv")
    cands, target, t_arr = [], None, None
    for i in range(1, len(ev)):
        if ev[i][1] == "approach":
            target = ev[i][2]
            t_arr = None
            for j in range(i + 1, len(ev)):
                if ev[j][1] == "collect" and ev[j][2] == target:
                    t_arr = ev[j][0]
                    break
                if ev[j][1] in ("approach", "mode_forage", "end"):
                    break
        elif ev[i][1] == "collect" and ev[i][2] != target and t_arr is not None:
            if (which == "arrival") == (ev[i][0] == t_arr):
                cands.append(i)
    i = middle(cands)
    r = ev[i][2]
    wr(d, "events.csv", ev[:i] + ev[i + 1:])
    rw = rd(d, "rewards.csv")        # keep the bookkeeping consistent with the deletion
    rw[int(r) + 1][5] = ""
    wr(d, "rewards.csv", rw)


def move_detected_reward(d, dx):
    """Move the reward of one detect event by dx along x (detect no longer at r_d)."""
    ev = rd(d, "events.csv")
    i = middle([i for i in range(1, len(ev)) if ev[i][1] == "detect"
                and not (ev[i - 1][1] == "mode_forage" and ev[i - 1][0] == ev[i][0])])
    rw = rd(d, "rewards.csv")
    r = int(ev[i][2]) + 1
    rw[r][2] = repr(float(rw[r][2]) + dx)
    wr(d, "rewards.csv", rw)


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
    # match the messages only, not the folder names in front of them
    sed "s#^$FAULTS/$name[/:]##" "$FAULTS/$name.txt" > "$FAULTS/$name.msg"
    sed "s#^$FAULTS/$base[/:]##" "$FAULTS/$base.txt" > "$FAULTS/$base.msg"
    nf=$(grep -cE -- "$regex" "$FAULTS/$name.msg" || true)
    nb=$(grep -cE -- "$regex" "$FAULTS/$base.msg" || true)
    first=$(grep -E -- "$regex" "$FAULTS/$name.msg" | head -n 1 | sed "s#$FAULTS/##" | cut -c1-200 || true)
    if [[ $rc -ne 0 && $nf -gt $nb ]]; then
        echo "fault $name: reported (exit $rc, $nf vs $nb): $first"
    else
        echo "FAULT $name: NOT reported (exit $rc, /$regex/ $nf lines vs $nb on the base)"
        inject_fail=1
    fi
}
echo "--- injected faults"
fault del_detect        base_dfp  'del_detect(d)'                      'no detect event|without a detection'
fault reward_on_segment base_df   'reward_on_forage_segment(d)'        'without a detection'
fault dup_collect       base_df   'dup_collect(d)'                     'collected again'
fault drop_arrival      base_df   'drop_collect(d, "arrival")'         'alive rewards within c not collected'
fault drop_path_collect base_path 'drop_collect(d, "path")'            'passed within c .* left alive'
fault move_detected     base_dfp  'move_detected_reward(d, 0.01)'      'detect of reward .* at distance'
fault summary_collected base_df   'bump_summary(d, "rewards_collected", 1)' '^ ?summary.json rewards_collected'
fault shift_collect     base_df   'shift_event(d, "collect", 0.01)'    'from the point c = .* short|length .* != speed'
fault traj_speed        base_df   'stretch_vertex(d)'                  'length .* != speed'
fault flights_row       base_df   'drop_flight_row(d)'                 '^ ?(summary.json flights|flights.csv)'
fault cluster_time      base_df   'bump_cluster(d, "first_detection_time", 1.0)' 'first_detection_time .* != cluster_found'
fault bad_header        base_df   'bad_header(d)'                      'malformed: .*bad header'
fault missing_file      base_df   'remove_file(d, "flights.csv")'      'malformed: .*missing file'
fault ndf_del_detect    base_ndf  'del_detect(d)'                      'no detect event|without a detection'
fault ndf_on_segment    base_ndf  'reward_on_forage_segment(d)'        'without a detection'
fault shift_visit       base_ndf  'shift_event(d, "visit", 0.01)'      'visit of reward .* ends .* from it'
fault summary_visits    base_ndf  'bump_summary(d, "visits", 1)'       '^ ?summary.json visits'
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
