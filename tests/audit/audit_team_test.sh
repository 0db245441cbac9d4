#!/usr/bin/env bash
# audit_team_test.sh BUILD_DIR
#
# Team runs (docs/model.md 9a) audited by the independent brute-force auditor
# audit_team.py: generates team run folders with BUILD_DIR/levysim over the paper's
# worlds (2D, 3D), Viswanathan's fields shrunk (periodic, DF and NDF, 2D and 3D), reflect
# arenas, team.size 1..16, team.spread, team.starts, members with their own search
# keys (a hand-written world), collect picked, arrival and path (pick-ups on the way,
# 2D and 3D, mixed with picked and arrival members, starts inside c balls), brownian and
# ballistic policies, runs that complete (all_collected, all_clusters_found) or stop at
# max_flights; audits them all (they must be clean), checks that NDF member 0 flies the
# single searcher's path (--solo); audits the runs of a known disagreement (only that
# disagreement may be reported; it is printed); then injects one fault into a copy of a
# real run folder at a time and checks each is reported, with exit 1 and the expected rule.
# Exit status: 0 when every real folder is clean and every fault caught; 1 otherwise.
set -euo pipefail

if [[ $# -ne 1 ]]; then
    echo "usage: $0 BUILD_DIR" >&2
    exit 2
fi
BIN=$(readlink -f "$1")/levysim
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
SRC=$(cd "$HERE/../.." && pwd)
W="$SRC/worlds"
PY=/usr/bin/python3            # Debian's Python with numpy
AUDIT="$HERE/audit_team.py"
[[ -x $BIN ]] || { echo "no levysim binary at $BIN" >&2; exit 2; }
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
START=$(date +%s.%N)
RUNS="$TMP/runs"
mkdir -p "$RUNS"
: > "$TMP/list"

# run NAME WORLD [levysim run options...]: one run folder, appended to the audit list
# (LIST=known: to the list of runs with a known disagreement, below).
run() {
    local name=$1 world=$2
    shift 2
    [[ $world == /* ]] || world="$W/$world"
    "$BIN" run "$world" --out "$RUNS/$name" --force -q "$@"
    echo "$RUNS/$name" >> "$TMP/${LIST:-list}"
}

# --- Worlds ------------------------------------------------------------------------
# DF, the paper's two clusters (r_d 10, c 0.5, 1500 rewards); entry in a corner.
TWO=(paper_two_clusters.yaml --set stop.max_time=1500)
# Starting inside the dense cluster: many members in one cluster, many cut approaches.
IN2=(paper_two_clusters.yaml --set 'start=[40,50]' --set stop.max_time=500)
# DF 3D: the paper's four clusters (3500 rewards).
FOUR=(paper_four_clusters_3d.yaml --set stop.max_time=600)
# DF periodic Poisson field, shrunk: r_d 1, c 0.3, ~1000 rewards.
DFP=(viswanathan_destructive.yaml --set 'arena.min=[-25,-25]' --set 'arena.max=[25,25]'
     --set rewards.poisson.density=0.4 --set search.collect_radius=0.3 --set stop.max_time=300)
DFP3=(viswanathan_destructive.yaml --set dimensions=3 --set 'start=[0,0,0]'
      --set 'arena.min=[-10,-10,-10]' --set 'arena.max=[10,10,10]'
      --set rewards.poisson.density=0.15 --set search.collect_radius=0.3 --set stop.max_time=300)
# NDF periodic Poisson field, r_d 1, r_o 2: many hidden rewards and revisits.
NDF=(viswanathan_nondestructive.yaml --set 'arena.min=[-25,-25]' --set 'arena.max=[25,25]'
     --set rewards.poisson.density=0.4 --set search.restart_distance=2 --set stop.max_time=300)
NDF3=(viswanathan_nondestructive.yaml --set dimensions=3 --set 'start=[0,0,0]'
      --set 'arena.min=[-12,-12,-12]' --set 'arena.max=[12,12,12]'
      --set rewards.poisson.density=0.15 --set search.restart_distance=1.5 --set stop.max_time=300)

for n in 2 4 8 16; do
    run "two_n$n" "${TWO[@]}" --set team.size=$n --seed $n
done
run two_n4_arrival "${TWO[@]}" --set team.size=4 --set search.collect=arrival --seed 11
run two_n4_reflect "${TWO[@]}" --set team.size=4 --set arena.boundary=reflect --seed 12
run two_n3_periodic "${TWO[@]}" --set team.size=3 --set arena.boundary=periodic --seed 13
run two_n1 "${TWO[@]}" --seed 14
run in2_n16_spread "${IN2[@]}" --set team.size=16 --set team.spread=15 --seed 4
run in2_n8_arrival "${IN2[@]}" --set team.size=8 --set search.collect=arrival --seed 5
run in2_n6_spread_reflect "${IN2[@]}" --set team.size=6 --set team.spread=30 --set arena.boundary=reflect --seed 6
run single_n4_spread paper_single_cluster.yaml --set stop.max_time=1200 --set team.size=4 --set team.spread=40 --seed 2
run single_n3_starts paper_single_cluster.yaml --set stop.max_time=1200 --set team.size=3 \
    --set 'team.starts=[[-100,100],[0,-90],[95,95]]' --seed 3
run four_n4_starts "${FOUR[@]}" --set team.size=4 \
    --set 'team.starts=[[0,0,0],[30,30,0],[-50,-50,30],[90,-90,90]]' --seed 2
run four_n8_spread "${FOUR[@]}" --set team.size=8 --set team.spread=30 --set search.collect=arrival --seed 3
run dfp_n4 "${DFP[@]}" --set team.size=4 --seed 1
run dfp_n8_arrival "${DFP[@]}" --set team.size=8 --set search.collect=arrival --set team.spread=10 --seed 2
run dfp3_n4_arrival "${DFP3[@]}" --set team.size=4 --set search.collect=arrival --seed 3
run dfp_n4_brownian "${DFP[@]}" --set team.size=4 --set search.policy=brownian --set arena.boundary=reflect --seed 4
run dfp_n3_ballistic "${DFP[@]}" --set team.size=3 --set search.policy=ballistic --seed 5
run ndf_n4 "${NDF[@]}" --set team.size=4 --seed 2
run ndf_n1 "${NDF[@]}" --seed 2
run ndf_n8_spread "${NDF[@]}" --set team.size=8 --set team.spread=5 --seed 3
run ndf3_n4 "${NDF3[@]}" --set team.size=4 --seed 4
run ndf3_n1 "${NDF3[@]}" --seed 4
run ndf_clusters_n4 paper_two_clusters.yaml --set search.foraging=non_destructive \
    --set stop.max_time=1500 --set team.size=4 --seed 5
run ndf_truncate_n3_brownian "${NDF[@]}" --set arena.boundary=truncate --set search.policy=brownian \
    --set team.size=3 --seed 6
# Runs that end by the stop rule: every reward collected, every cluster found, max_flights.
run done_n4 paper_two_clusters.yaml --set 'rewards.clusters[0].count=20' \
    --set 'rewards.clusters[1].count=30' --set team.size=4 --seed 3
run done_n3_arrival paper_two_clusters.yaml --set 'rewards.clusters[0].count=20' \
    --set 'rewards.clusters[1].count=30' --set team.size=3 --set search.collect=arrival --seed 4
run ndf_done_n3 paper_two_clusters.yaml --set search.foraging=non_destructive \
    --set 'rewards.clusters[0].count=5' --set 'rewards.clusters[1].count=5' --set team.size=3 --seed 6
run flights_n3 paper_two_clusters.yaml --set stop.max_flights=25 --set team.size=3 --seed 7

# Mixed members: own speed, radii, mu, policy; collect arrival; spread starts.
cat > "$TMP/mixed.yaml" <<'YAML'
name: mixed
seed: 5
dimensions: 2
arena: {min: [-30, -30], max: [30, 30], boundary: truncate}
start: [0, 0]
rewards:
  clusters:
    - {center: [-15, -10], radius: 6, count: 40}
    - {center: [12, 14], radius: 5, count: 30}
  poisson: {density: 0.01}
search: {detection_radius: 3, collect_radius: 0.5, speed: 1.0, collect: arrival}
stop: {max_time: 600}
team:
  size: 4
  spread: 5
  members:
    - {search: {speed: 2.0}}
    - {}
    - {search: {mu: 1.5, detection_radius: 4, collect_radius: 1.0}}
    - {search: {speed: 0.5, collect_radius: 2.0, policy: brownian}}
YAML
run mixed_s5 "$TMP/mixed.yaml"
run mixed_s6 "$TMP/mixed.yaml" --seed 6 --set search.collect=picked
# NDF mixed, periodic: own r_o, speed, r_d.
cat > "$TMP/mixed_ndf.yaml" <<'YAML'
name: mixed_ndf
seed: 7
dimensions: 2
arena: {min: [-20, -20], max: [20, 20], boundary: periodic}
start: [0, 0]
rewards: {poisson: {density: 0.3}}
search: {detection_radius: 1, collect_radius: 0.1, restart_distance: 1, speed: 1.0,
         foraging: non_destructive, min_flight: 1}
stop: {max_time: 300, when: max_time}
team:
  size: 3
  starts: [[0, 0], [19.5, -19.5], [-10, 10]]
  members:
    - {}
    - {search: {speed: 3.0, restart_distance: 2.5}}
    - {search: {detection_radius: 1.5, restart_distance: 1.5, min_flight: 1.5, mu: 2.5}}
YAML
run mixed_ndf "$TMP/mixed_ndf.yaml"
# stop.when all_clusters_found: the trial stops at the moment the last cluster is
# registered (docs/model.md 9a), by the member that registered it. (This audit found that
# levysim stopped at the end of that member's next move; fixed.)
: > "$TMP/known"
run found_n1 paper_two_clusters.yaml --set stop.when=all_clusters_found --seed 1
run found_n4 paper_four_clusters_3d.yaml --set stop.when=all_clusters_found --set team.size=4 --seed 5
run found_n8 paper_two_clusters.yaml --set stop.when=all_clusters_found --set team.size=8 --seed 3

# collect: path (docs/model.md 5, 9a): every pick-up on the way an event of its own, in
# time order with the other members' events; a reward another member took first is not
# taken; pick-ups cut the approaches of members heading for that reward.
P=(--set search.collect=path)
run path_two_n1 "${TWO[@]}" "${P[@]}" --set stop.max_time=400 --seed 21
run path_two_n4 "${TWO[@]}" "${P[@]}" --set team.size=4 --seed 24
run path_in2_n16_spread "${IN2[@]}" "${P[@]}" --set team.size=16 --set team.spread=15 --seed 7
run path_in2_n8_c2 "${IN2[@]}" "${P[@]}" --set team.size=8 --set search.collect_radius=2 \
    --set stop.max_time=150 --seed 8
run path_in2_n6_reflect "${IN2[@]}" "${P[@]}" --set team.size=6 --set team.spread=30 \
    --set arena.boundary=reflect --seed 10
run path_four_n4_starts "${FOUR[@]}" "${P[@]}" --set team.size=4 \
    --set 'team.starts=[[0,0,0],[30,30,0],[-50,-50,30],[90,-90,90]]' --seed 4
run path_four_n8_c3 "${FOUR[@]}" "${P[@]}" --set team.size=8 --set team.spread=30 \
    --set search.collect_radius=3 --set stop.max_time=300 --seed 5
run path_dfp3_n4 "${DFP3[@]}" "${P[@]}" --set team.size=4 --set search.detection_radius=2 \
    --set search.collect_radius=0.8 --set stop.max_time=100 --seed 8
run path_done_n4 paper_two_clusters.yaml "${P[@]}" --set 'rewards.clusters[0].count=20' \
    --set 'rewards.clusters[1].count=30' --set team.size=4 --seed 10
run path_done_n3_c3 paper_two_clusters.yaml "${P[@]}" --set 'rewards.clusters[0].count=60' \
    --set 'rewards.clusters[1].count=60' --set search.collect_radius=3 --set team.size=3 --seed 11
run path_found_n4 paper_two_clusters.yaml "${P[@]}" --set stop.when=all_clusters_found --set team.size=4 --seed 13
run path_flights_n3 paper_two_clusters.yaml "${P[@]}" --set stop.max_flights=25 --set team.size=3 --seed 14
# Mixed: path, picked and arrival members in one periodic field, own radii and speeds.
cat > "$TMP/mixed_path.yaml" <<'YAML'
name: mixed_path
seed: 8
dimensions: 2
arena: {min: [-30, -30], max: [30, 30], boundary: periodic}
start: [0, 0]
rewards:
  clusters:
    - {center: [-15, -10], radius: 6, count: 60}
    - {center: [12, 14], radius: 5, count: 50}
  poisson: {density: 0.02}
search: {detection_radius: 3, collect_radius: 0.6, speed: 1.0, collect: path}
stop: {max_time: 400}
team:
  size: 5
  spread: 8
  members:
    - {search: {speed: 2.0}}
    - {search: {collect: picked}}
    - {search: {mu: 1.5, detection_radius: 4, collect_radius: 1.2}}
    - {search: {speed: 0.5, collect_radius: 2.0, policy: brownian}}
    - {search: {collect: arrival, collect_radius: 1.0}}
YAML
run path_mixed "$TMP/mixed_path.yaml"
# Starts inside c balls: picked up at t = 0 (member 0), or approached without moving (member 1).
cat > "$TMP/path_starts.yaml" <<'YAML'
name: path_starts
seed: 1
dimensions: 2
arena: {min: [-20, -20], max: [20, 20], boundary: truncate}
start: [0, 0]
rewards:
  points: [[0, 0.2], [0.3, 0], [3, 0], [5, 1], [-2, -2], [10, 10], [10.4, 10], [15, 15]]
search: {detection_radius: 4, collect_radius: 0.5, speed: 1.0, collect: path}
stop: {max_time: 300}
team:
  size: 2
  starts: [[0, 0], [10.2, 10]]
YAML
run path_starts "$TMP/path_starts.yaml"
# Found by this audit and fixed: the last reward is member 1's approach target, member 0's
# approach to it is cut there. The target is collected on arrival, the end of member 1's
# move, so stopped_by must be 1 (as with collect: picked). Under path levysim named member
# 0 for some starts of member 1 ([x, 0.7], x = 3.4, 3.5, 3.6, 3.9): the target was taken
# as a pick-up an ulp before the arrival. Audited now, at those starts.
for x in 3.4 3.5 3.9; do
cat > "$TMP/path_tie_$x.yaml" <<YAML
name: path_tie
seed: 1
dimensions: 2
arena: {min: [-20, -20], max: [20, 20], boundary: truncate}
start: [0, 0]
rewards: {points: [[0, 0]]}
search: {detection_radius: 5, collect_radius: 0.5, speed: 1.0, collect: path}
stop: {max_time: 100}
team: {size: 2, starts: [[-4.5, 0.3], [$x, 0.7]]}
YAML
run "path_tie_$x" "$TMP/path_tie_$x.yaml"
done
GEN=$(date +%s.%N)
NRUNS=$(( $(wc -l < "$TMP/list") + $(wc -l < "$TMP/known") ))

# --- Audit every real folder (2 processes) ------------------------------------------
fail=0
split -n r/2 "$TMP/list" "$TMP/part."
for p in "$TMP"/part.a?; do
    ( mapfile -t L < "$p"; rc=0; "$PY" "$AUDIT" --stats "${L[@]}" > "$p.out" 2>&1 || rc=$?
      echo $rc > "$p.rc" ) &
done
wait
for p in "$TMP"/part.a?; do
    if [[ $(cat "$p.rc") != 0 ]]; then
        echo "FAIL: audit of real runs reported (exit $(cat "$p.rc")):"
        grep -v '^audit_team' "$p.out" | head -40
        fail=1
    fi
    grep '^audit_team' "$p.out"
done
# Known disagreements: audited; the only violation allowed is the one named above.
while read -r d; do
    rc=0; out=$("$PY" "$AUDIT" "$d" 2>&1) || rc=$?
    other=$(grep -v -e '^audit_team' -e ': status: stopped_by ' <<< "$out" || true)
    if [[ -n $other || $rc == 2 ]]; then
        echo "FAIL: known-disagreement run $(basename "$d") reports more than the known disagreement:"
        head -20 <<< "$other"; fail=1
    elif [[ $rc == 1 ]]; then
        echo "known disagreement (collect: path, stopped_by): $(grep -m1 ': status: ' <<< "$out" | sed "s|$RUNS/||")"
    else
        echo "known disagreement not reproduced by $(basename "$d") (fixed? move it to the audited runs)"
    fi
done < "$TMP/known"
# NDF: member 0 of a team flies the single searcher's path (model 9a, Streams).
for pair in ndf_n1:ndf_n4 ndf3_n1:ndf3_n4; do
    if ! out=$("$PY" "$AUDIT" --solo "$RUNS/${pair%%:*}" "$RUNS/${pair##*:}"); then
        echo "FAIL: $out"; fail=1
    else
        echo "$out (${pair##*:})"
    fi
done
AUD=$(date +%s.%N)

# --- Faults -------------------------------------------------------------------------
# Helpers for the edits (python, prepended to each fault's code): the copy's folder `d`;
# rows(f)/save(f, rows) on a CSV (header first); js()/save_js(s) on summary.json;
# E columns t,kind,reward,cluster,x,y,z,agent; cuts(E) lists the approaches another
# member's collect cut: (member, approach row, collect row, the member's next row).
HELPERS='
import csv, json, math, sys
d = sys.argv[1]
def rows(f):
    return list(csv.reader(open(f"{d}/{f}", newline="")))
def save(f, r):
    with open(f"{d}/{f}", "w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows(r)
def js():
    return json.load(open(f"{d}/summary.json"))
def save_js(s):
    json.dump(s, open(f"{d}/summary.json", "w"), indent=1)
def cuts(E):
    appr, out = {}, []
    for i, r in enumerate(E[1:], 1):
        k = r[7]
        if r[1] == "approach":
            appr[k] = (i, r[2])
        elif r[1] in ("collect", "mode_forage") and k in appr and (r[1] == "mode_forage" or appr[k][1] == r[2]):
            del appr[k]
        if r[1] == "collect":
            for k2, (ia, j) in list(appr.items()):
                if k2 != k and j == r[2]:
                    nxt = next(q for q in range(i + 1, len(E)) if E[q][7] == k2)
                    out.append((k2, ia, i, nxt))
                    del appr[k2]
    return out
'
caught=0
missed=0
# fault NAME SOURCE_RUN RULE 'python edit': copy the run, edit it, expect exit 1 and RULE.
fault() {
    local name=$1 src=$2 rule=$3 code=$4
    local dst="$TMP/faults/$name" out rc=0
    mkdir -p "$TMP/faults"
    cp -r "$RUNS/$src" "$dst"
    "$PY" -c "$HELPERS
$code" "$dst"
    out=$("$PY" "$AUDIT" "$dst" 2>&1) || rc=$?
    if [[ $rc == 1 ]] && grep -q ": $rule: " <<< "$out"; then
        caught=$((caught + 1))
        printf '  caught %-22s %s\n' "$name" "$(grep -m1 ": $rule: " <<< "$out" | sed "s|$TMP/faults/||" | cut -c1-150)"
    else
        missed=$((missed + 1))
        echo "  MISSED $name (exit $rc, expected rule $rule):"
        head -5 <<< "$out" | sed 's/^/      /'
    fi
}
echo "faults:"
# Shared field (DF)
fault dup_collect two_n4 collect-twice '
E = rows("events.csv"); i = next(i for i, r in enumerate(E) if r[1] == "collect")
E.insert(i + 1, list(E[i])); save("events.csv", E)'
fault collect_by_other in2_n8_arrival collect-twice '
E = rows("events.csv"); c = cuts(E)[0]   # the cut member collects the target too
k, ia, ic, nx = c; r = list(E[ic]); r[7] = k; E.insert(ic + 1, r); save("events.csv", E)'
fault collect_far two_n4 collect-distance '
R = rows("rewards.csv"); E = rows("events.csv")
j = int(next(r for r in E if r[1] == "collect")[2]); R[j + 1][2] = repr(float(R[j + 1][2]) + 1.0)
save("rewards.csv", R)'
fault collect_moved in2_n16_spread event-position '
E = rows("events.csv"); i = next(i for i, r in enumerate(E) if r[1] == "collect" and r[7] == "3")
E[i][4] = repr(float(E[i][4]) + 0.01); save("events.csv", E)'
fault collect_wrong_member in2_n16_spread collect-target '
E = rows("events.csv"); i = next(i for i, r in enumerate(E) if r[1] == "collect" and r[7] == "3")
E[i][7] = "5"; save("events.csv", E)'
fault cut_delayed in2_n16_spread approach-cut '
E = rows("events.csv"); k, ia, ic, nx = cuts(E)[0]
E[nx][0] = repr(float(E[nx][0]) + 0.25); save("events.csv", E)'
fault cut_overshoot in2_n8_arrival approach-cut '
E = rows("events.csv"); R = rows("rewards.csv"); Tr = rows("trajectory.csv")
k, ia, ic, nx = cuts(E)[0]; tc = E[ic][0]; j = int(E[ia][2])
p0 = [float(x) for x in E[ia][4:7]]; q = [float(x) for x in R[j + 1][2:5]]
u = [b - a for a, b in zip(p0, q)]; n = math.sqrt(sum(x * x for x in u))
for r in Tr[1:] + E[1:]:
    if r[-1] == k and r[0] == tc:          # the stop point, 0.05 m further along the line
        i0 = 1 if len(r) == 6 else 4
        for a in range(3):
            r[i0 + a] = repr(float(r[i0 + a]) + 0.05 * u[a] / n)
save("trajectory.csv", Tr); save("events.csv", E)'
fault approach_collected two_n8 approach-dead '
E = rows("events.csv"); done = []
for i, r in enumerate(E[1:], 1):
    if r[1] == "collect": done.append(r[2])
    if r[1] == "approach" and E[i - 1][1] == "collect" and len(done) > 3:
        r[2] = done[0]; r[3] = E[[q for q in range(1, i) if E[q][2] == done[0]][0]][3]; break
save("events.csv", E)'
fault detect_collected two_n16 detect-dead '
E = rows("events.csv"); done = []
for i, r in enumerate(E[1:], 1):
    if r[1] == "collect": done.append((r[2], r[3]))
    if r[1] == "detect" and done:
        r[2], r[3] = done[0]; break
save("events.csv", E)'
fault missed_detection two_n4 missed-detection '
Tr = rows("trajectory.csv"); R = rows("rewards.csv")
last = {}
for i, r in enumerate(Tr[1:], 1):
    k = r[5]
    if k in last and r[4] == "forage":
        a = [float(x) for x in Tr[last[k]][1:3]]; b = [float(x) for x in r[1:3]]
        L = math.dist(a, b)
        if L > 60 and float(r[0]) > 100 and abs(b[0]) < 90 and abs(b[1]) < 90:
            break
    last[k] = i
j = next(q for q in range(1, len(R)) if R[q][5] == "")
n = [(a[1] - b[1]) / L, (b[0] - a[0]) / L]
R[j][2] = repr((a[0] + b[0]) / 2 + 3 * n[0]); R[j][3] = repr((a[1] + b[1]) / 2 + 3 * n[1])
save("rewards.csv", R)'
fault forage_in_range dfp_n4 forage-in-range '
E = rows("events.csv"); R = rows("rewards.csv")
i = [i for i, r in enumerate(E) if r[1] == "mode_forage"][40]
j = next(q for q in range(1, len(R)) if R[q][5] == "")
R[j][2] = repr(float(E[i][4]) + 0.5); R[j][3] = E[i][5]; save("rewards.csv", R)'
fault arrival_missed in2_n8_arrival collect-missed '
E = rows("events.csv")
i = next(i for i in range(2, len(E)) if E[i][1] == "collect" and E[i - 1][1] == "collect"
         and E[i][0] == E[i - 1][0] and E[i][7] == E[i - 1][7])
del E[i]; save("events.csv", E)'
fault picked_extra in2_n8_arrival collect-target '
s = js(); s["world"]["search"]["collect"] = "picked"; save_js(s)'
fault detect_off_ball two_n8 detect-distance '
R = rows("rewards.csv"); E = rows("events.csv"); r = next(r for r in E if r[1] == "detect")
j = int(r[2]); p = [float(x) for x in r[4:6]]; q = [float(x) for x in R[j + 1][2:4]]
for a in range(2):                    # 0.01 m farther from the detection point
    R[j + 1][2 + a] = repr(q[a] + 0.001 * (q[a] - p[a]))
save("rewards.csv", R)'
fault approach_other two_n4 approach-range '
E = rows("events.csv")
i = next(i for i in range(1, len(E)) if E[i][1] == "approach" and E[i - 1][1] == "mode_collect")
E[i][2] = str(int(E[i][2]) + 1); save("events.csv", E)'
fault arrival_not_c_short two_n2 approach-path '
s = js(); s["world"]["search"]["collect_radius"] = 0.4; save_js(s)'
fault mode_forage_dropped dfp_n4 sequence '
E = rows("events.csv"); i = [i for i, r in enumerate(E) if r[1] == "mode_forage"][10]; del E[i]
save("events.csv", E)'
fault forage_as_collect two_n4 traj-mode '
Tr = rows("trajectory.csv"); i = [i for i, r in enumerate(Tr) if r[4] == "forage" and float(r[0]) > 50][5]
Tr[i][4] = "collect"; save("trajectory.csv", Tr)'
fault depleted_dropped done_n4 cluster-summary '
E = rows("events.csv"); save("events.csv", [r for r in E if r[1] != "cluster_depleted"])'
fault wrap_moved ndf_n4 traj-jump '
Tr = rows("trajectory.csv")
i = next(i for i in range(2, len(Tr)) if Tr[i][0] == Tr[i - 1][0] and Tr[i][5] == Tr[i - 1][5]
         and max(abs(float(Tr[i][a]) - float(Tr[i - 1][a])) for a in (1, 2)) > 40)
a = 2 if abs(float(Tr[i][1]) - float(Tr[i - 1][1])) > 40 else 1    # along the face
Tr[i][a] = repr(float(Tr[i][a]) + 0.01); save("trajectory.csv", Tr)'
fault ndf_restart_ignored ndf_n4 detect-hidden '
s = js(); s["world"]["search"]["restart_distance"] = 8.0; save_js(s)'
fault ndf_missed_detection ndf_clusters_n4 missed-detection '
Tr = rows("trajectory.csv"); R = rows("rewards.csv"); last = {}
for i, r in enumerate(Tr[1:], 1):
    k = r[5]
    if k in last and r[4] == "forage":
        a = [float(x) for x in Tr[last[k]][1:3]]; b = [float(x) for x in r[1:3]]
        L = math.dist(a, b)
        if L > 60 and abs(b[0]) < 90 and abs(b[1]) < 90:
            break
    last[k] = i
j = next(q for q in range(1, len(R)) if R[q][5] == "")
n = [(a[1] - b[1]) / L, (b[0] - a[0]) / L]
R[j][2] = repr((a[0] + b[0]) / 2 + 3 * n[0]); R[j][3] = repr((a[1] + b[1]) / 2 + 3 * n[1])
save("rewards.csv", R)'
# Members
fault member_rows_dropped two_n4 member-missing '
Tr = rows("trajectory.csv"); save("trajectory.csv", [r for r in Tr if r[5] != "2"])'
fault member_flights_dropped two_n8 summary-member '
F = rows("flights.csv"); save("flights.csv", [r for r in F if r[-1] != "1"])'
fault member_speed mixed_s5 traj-speed '
s = js(); s["world"]["team"]["members"][1] = {"search": {"speed": 1.5}}; save_js(s)'
fault member_end_early two_n2 traj-end '
Tr = rows("trajectory.csv"); i = max(i for i, r in enumerate(Tr) if r[5] == "1"); del Tr[i]
save("trajectory.csv", Tr)'
fault member_start single_n3_starts team-start '
s = js(); s["team"]["members"][1]["start"][0] += 0.5; save_js(s)'
fault events_out_of_order two_n4 event-order '
E = rows("events.csv"); i = next(i for i in range(1, len(E) - 1) if float(E[i + 1][0]) > float(E[i][0]) + 1)
E[i], E[i + 1] = E[i + 1], E[i]; save("events.csv", E)'
fault flight_length four_n4_starts flight-path '
F = rows("flights.csv"); F[5][6] = repr(float(F[5][6]) + 0.01); save("flights.csv", F)'
# Summary totals
fault total_distance two_n4 summary-total '
s = js(); s["distance"] += 1.0; save_js(s)'
fault total_visits dfp_n8_arrival summary-total '
s = js(); s["visits"] += 1; save_js(s)'
fault member_collected two_n8 summary-member '
s = js(); m = s["team"]["members"]; m[0]["rewards_collected"] += 1; m[1]["rewards_collected"] -= 1; save_js(s)'
fault efficiency mixed_s6 summary-total '
s = js(); s["efficiency"] *= 1.001; save_js(s)'
fault collected_time dfp3_n4_arrival rewards-csv '
R = rows("rewards.csv"); j = next(q for q in range(1, len(R)) if R[q][5] != "")
R[j][5] = repr(float(R[j][5]) + 1e-3); save("rewards.csv", R)'
fault status done_n4 status '
s = js(); s["status"] = "max_time"; [m.update(status="max_time") for m in s["team"]["members"]]; save_js(s)'
fault stopped_by done_n3_arrival status '
s = js(); s["team"]["stopped_by"] = (s["team"]["stopped_by"] + 1) % 3; save_js(s)'
# Clusters
fault first_member two_n4 cluster-found '
s = js(); c = s["clusters"][0]; c["first_member"] = (c["first_member"] + 1) % 4; save_js(s)'
fault first_detection_late two_n8 cluster-registration '
s = js(); s["clusters"][1]["first_detection_time"] += 50; save_js(s)'
fault first_detection_distance four_n8_spread cluster-summary '
s = js(); c = next(c for c in s["clusters"] if c["first_detection_distance"]); c["first_detection_distance"] += 1
save_js(s)'
# Non-destructive foraging
fault ndf_collect ndf_n4 ndf-remove '
E = rows("events.csv"); i = next(i for i, r in enumerate(E) if r[1] == "visit"); E[i][1] = "collect"
save("events.csv", E)'
fault ndf_hidden_pick ndf_n4 approach-hidden '
E = rows("events.csv")
i = next(i for i in range(2, len(E)) if E[i][1] == "approach" and E[i - 1][1] == "visit" and E[i][7] == E[i - 1][7])
E[i][2] = E[i - 1][2]; save("events.csv", E)'
fault ndf_visit_off ndf3_n4 ndf-remove '
R = rows("rewards.csv"); E = rows("events.csv"); j = int(next(r for r in E if r[1] == "visit")[2])
R[j + 1][2] = repr(float(R[j + 1][2]) + 0.01); save("rewards.csv", R)'
fault ndf_first_visitor ndf_n4 summary-member '
s = js(); m = s["team"]["members"]; m[2]["rewards_collected"] += 1; m[3]["rewards_collected"] -= 1; save_js(s)'
# collect: path (docs/model.md 5, 9a): a pick-up later than the moment the path enters the
# c ball; a pick-up of a reward another member took first; a pick-up left out (the path
# enters an alive reward's c ball and leaves it alive); a member whose approach target
# another's pick-up took flies on.
fault pickup_late path_in2_n8_c2 pickup-entry '
E = rows("events.csv"); Tr = rows("trajectory.csv"); R = rows("rewards.csv"); appr = {}
for i, r in enumerate(E[1:-1], 1):      # a pick-up mid-approach, no event in the next 0.1 s
    if r[1] == "approach":
        appr[r[7]] = r[2]
    elif r[1] == "collect" and appr.get(r[7]) not in (None, r[2]) and float(E[i + 1][0]) > float(r[0]) + 0.1:
        break
k, t = r[7], float(r[0]) + 0.05        # 0.05 s later, where the path is then (0.1 m inside the ball)
P = [(float(q[0]), [float(x) for x in q[1:4]]) for q in Tr[1:] if q[5] == k]
n = next(n for n in range(1, len(P)) if P[n][0] > t); (t0, a), (t1, b) = P[n - 1], P[n]
r[0] = repr(t); r[4:7] = [repr(a[x] + (t - t0) / (t1 - t0) * (b[x] - a[x])) for x in range(3)]
R[int(r[2]) + 1][5] = repr(t); save("events.csv", E); save("rewards.csv", R)'
fault pickup_taken path_in2_n8_c2 collect-twice '
E = rows("events.csv"); Tr = rows("trajectory.csv"); R = rows("rewards.csv")
c = js()["world"]["search"]["collect_radius"]; Q = {q[0]: [float(x) for x in q[2:5]] for q in R[1:]}
took = {}
for r in E[1:]:
    if r[1] == "collect":
        took.setdefault(r[2], (float(r[0]), r[7]))
last, hit = {}, None
for q in Tr[1:]:                       # a segment crossing the c ball of a reward another took before
    k, t1, b = q[5], float(q[0]), [float(x) for x in q[1:4]]
    if hit is None and k in last and t1 > last[k][0]:
        t0, a = last[k]; L = math.dist(a, b); dn = [(y - x) / L for x, y in zip(a, b)]
        for j, (tc, kc) in took.items():
            w = [y - x for x, y in zip(a, Q[j])]; al = sum(x * y for x, y in zip(w, dn))
            h2 = sum(x * x for x in w) - al * al
            if kc != k and tc < t0 and h2 < (c / 2) ** 2 and c < al < L:
                u = al - math.sqrt(c * c - h2)
                hit = (k, j, t0 + (t1 - t0) * u / L, [x + u * y for x, y in zip(a, dn)]); break
    last[k] = (t1, b)
k, j, t, p = hit                       # member k picks it up there, where its path enters the ball
i = next(i for i in range(1, len(E)) if float(E[i][0]) > t)
E.insert(i, [repr(t), "collect", j, R[int(j) + 1][1]] + [repr(x) for x in p] + [k]); save("events.csv", E)'
fault pickup_dropped path_in2_n8_c2 pickup-missed '
E = rows("events.csv"); R = rows("rewards.csv"); appr = {}
for i, r in enumerate(E[1:], 1):
    if r[1] == "approach":
        appr[r[7]] = r[2]
    elif r[1] == "collect" and appr.get(r[7]) not in (None, r[2]) and float(r[0]) > 50:
        break
del E[i]; R[int(r[2]) + 1][5] = ""; save("events.csv", E); save("rewards.csv", R)'
fault cut_by_pickup_ignored path_in2_n8_c2 approach-cut '
E = rows("events.csv"); C = {x[2]: x for x in cuts(E)}; appr = {}
for i, r in enumerate(E[1:], 1):       # the first cut made by a pick-up (not the picker s target)
    if r[1] == "approach":
        appr[r[7]] = r[2]
    if r[1] == "collect" and appr.get(r[7]) not in (None, r[2]) and i in C:
        break
k, ia, ic, nx = C[i]; E[nx][0] = repr(float(E[nx][0]) + 0.25); save("events.csv", E)'
# NDF: member 0 of a team is the single searcher (the --solo comparison).
mkdir -p "$TMP/faults"; cp -r "$RUNS/ndf_n4" "$TMP/faults/solo_path"
"$PY" -c "$HELPERS
Tr = rows('trajectory.csv'); i = [i for i, r in enumerate(Tr) if r[5] == '0'][50]
Tr[i][1] = repr(float(Tr[i][1]) + 1e-6); save('trajectory.csv', Tr)" "$TMP/faults/solo_path"
rc=0; out=$("$PY" "$AUDIT" --solo "$RUNS/ndf_n1" "$TMP/faults/solo_path") || rc=$?
if [[ $rc == 1 ]] && grep -q ": solo-path: " <<< "$out"; then
    caught=$((caught + 1)); echo "  caught solo_path              $(head -1 <<< "$out" | sed "s|$TMP/faults/||" | cut -c1-150)"
else
    missed=$((missed + 1)); echo "  MISSED solo_path (exit $rc)"
fi
# A malformed folder exits 2.
mkdir -p "$TMP/faults/malformed"; cp -r "$RUNS/two_n2" "$TMP/faults/malformed/m"; rm "$TMP/faults/malformed/m/events.csv"
rc=0; "$PY" "$AUDIT" "$TMP/faults/malformed/m" > /dev/null || rc=$?
if [[ $rc == 2 ]]; then caught=$((caught + 1)); echo "  caught malformed               (exit 2, events.csv missing)"
else missed=$((missed + 1)); echo "  MISSED malformed (exit $rc, expected 2)"; fi
END=$(date +%s.%N)
printf 'audit_team_test: %d runs (%.1f s), audit %.1f s, %d faults caught, %d missed, total %.1f s\n' \
    "$NRUNS" "$(echo "$GEN - $START" | bc)" "$(echo "$AUD - $GEN" | bc)" "$caught" "$missed" \
    "$(echo "$END - $START" | bc)"
[[ $fail == 0 && $missed == 0 ]]
