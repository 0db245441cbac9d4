#!/usr/bin/env bash
# audit_fleet_test.sh BUILD_DIR
#
# Teams of quadrotors (docs/model.md 9b) audited by the independent auditor
# audit_fleet.py (written from docs/model.md and README.md only). Generates flown-team
# run folders with BUILD_DIR/levysim: quadrotor_two_clusters with 2 to 6 members
# (corner starts, starts inside a cluster, spread starts), collect picked, arrival and
# path, a wind case (mean wind + light turbulence) and the drift world (air-relative
# navigation), stop by max_time, all_clusters_found, max_flights and all_collected,
# crowded small arenas where vehicles crash and approaches get cut (crazyflie and
# hummingbird), a 3D world, and members with their own search keys; audits them all
# (they must be clean); then injects one fault at a time into a copy of a real run
# folder and requires the audit to exit 1 with the expected rule reported more often
# than on the original.
# Exit status: 0 when every real folder is clean and every fault is caught; 1 otherwise.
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
AUDIT="$HERE/audit_fleet.py"
[[ -x $BIN ]] || { echo "no levysim binary at $BIN" >&2; exit 2; }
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
    [[ $world == /* ]] || world="$W/$world"
    "$BIN" run "$world" --out "$RUNS/$name" --force -q --logs full "$@" 2>> "$TMP/warnings"
    echo "$RUNS/$name" >> "$TMP/list"
}

# --- Worlds ------------------------------------------------------------------------
# A crowded 16 m arena: six crazyflies spread within 4 m of the centre over 80 rewards
# (r_d 2, c 0.3): members crash within seconds and cut each other's approaches.
cat > "$TMP/crowd.yaml" <<'YAML'
name: fleet_crowd
seed: 1
dimensions: 2
arena: {min: [-8, -8], max: [8, 8], boundary: truncate, altitude: 2.0, ground_z: 0.0}
start: [0, 0]
rewards:
  clusters:
    - {center: [0, 0], radius: 4, count: 60}
    - {center: [5, -5], radius: 2, count: 20}
search: {detection_radius: 2, collect_radius: 0.3, speed: 1.5, collect: picked}
agent: {type: quadrotor, vehicle: crazyflie}
stop: {max_time: 40}
team: {size: 6, spread: 4}
YAML
# A 30 m arena, two clusters and a sparse field, collect: path.
cat > "$TMP/mid.yaml" <<'YAML'
name: fleet_mid
seed: 1
dimensions: 2
arena: {min: [-15, -15], max: [15, 15], boundary: truncate, altitude: 2.0, ground_z: 0.0}
start: [0, 0]
rewards:
  clusters:
    - {center: [-6, 0], radius: 4, count: 40}
    - {center: [7, 6], radius: 3, count: 30}
  poisson: {density: 0.02}
search: {detection_radius: 2.5, collect_radius: 0.3, speed: 1.5, collect: path}
agent: {type: quadrotor, vehicle: crazyflie}
stop: {max_time: 60}
team: {size: 3, spread: 6}
YAML
# 3D: a 24 x 24 x 12 m box, two balls of rewards, four members.
cat > "$TMP/cube.yaml" <<'YAML'
name: fleet_cube
seed: 1
dimensions: 3
arena: {min: [-12, -12, 0], max: [12, 12, 12], boundary: truncate}
start: [0, 0, 6]
rewards:
  clusters:
    - {center: [-5, -5, 6], radius: 4, count: 60}
    - {center: [6, 6, 5], radius: 3, count: 40}
search: {detection_radius: 2.5, collect_radius: 0.3, speed: 1.5, collect: arrival}
agent: {type: quadrotor, vehicle: crazyflie}
stop: {max_time: 60}
team: {size: 4, starts: [[0, 0, 6], [-4, -4, 6], [4, 4, 6], [-3, 3, 4]]}
YAML
# Few rewards (two small clusters and two points), reflect walls, members with their own
# search keys: completes (all_collected).
cat > "$TMP/small.yaml" <<'YAML'
name: fleet_small
seed: 1
dimensions: 2
arena: {min: [-10, -10], max: [10, 10], boundary: reflect, altitude: 1.5, ground_z: 0.0}
start: [0, 0]
rewards:
  clusters:
    - {center: [-4, 3], radius: 1.5, count: 6}
    - {center: [5, -4], radius: 1.0, count: 5}
  points: [[0, 8], [-8, -8]]
search: {detection_radius: 2, collect_radius: 0.35, speed: 2.0}
agent: {type: quadrotor, vehicle: crazyflie}
stop: {max_time: 120}
team:
  size: 3
  starts: [[0, 0], [4, 0], [0, -4]]
  members:
    - {}
    - {search: {speed: 1.2, mu: 1.5}}
    - {search: {detection_radius: 3, collect_radius: 0.5}}
YAML
QTC=quadrotor_two_clusters.yaml
CORNERS='team.starts=[[-100,100],[100,100],[-100,-100],[100,-100]]'
run qtc_n4_corners $QTC --set team.size=4 --set "$CORNERS" --set stop.max_time=150 --seed 1
run qtc_n2_in1 $QTC --set team.size=2 --set 'team.starts=[[40,50],[42,50]]' --set stop.max_time=90 --seed 2
run qtc_n6_arrival $QTC --set 'start=[40,50]' --set team.size=6 --set team.spread=8 \
    --set search.collect=arrival --set stop.max_time=45 --seed 3
run qtc_n3_path $QTC --set 'start=[-50,-10]' --set team.size=3 --set team.spread=10 \
    --set search.collect=path --set stop.max_time=60 --seed 4
run qtc_n4_wind $QTC --set 'start=[40,50]' --set team.size=4 --set team.spread=10 \
    --set 'wind.mean=[1.0,-0.5,0]' --set wind.turbulence=light --set stop.max_time=50 --seed 5
run drift_n3 drift_two_clusters.yaml --set 'start=[-50,-10]' --set team.size=3 --set team.spread=12 \
    --set stop.max_time=50 --seed 6
run qtc_n4_found $QTC --set team.size=4 --set "$CORNERS" --set stop.when=all_clusters_found \
    --set stop.max_time=400 --seed 7
run qtc_n3_flights $QTC --set team.size=3 --set 'team.starts=[[-100,100],[-95,100],[-100,95]]' \
    --set stop.max_flights=4 --set stop.max_time=400 --seed 8
run crowd_n6_s1 "$TMP/crowd.yaml" --seed 1
run crowd_n6_s3 "$TMP/crowd.yaml" --seed 3
run crowd_n4_arrival "$TMP/crowd.yaml" --set team.size=4 --set search.collect=arrival \
    --set 'arena.min=[-10,-10]' --set 'arena.max=[10,10]' --seed 2
# Six members spread within 2 m inside cluster 0 with r_d 1 (many Mode A flights),
# collect: path: crashes within seconds, some in Mode A.
for s in 3 11; do
    run qtc_n6_tight_s$s $QTC --set 'start=[-50,-10]' --set team.size=6 --set team.spread=2 \
        --set search.detection_radius=1 --set search.collect_radius=0.3 --set search.collect=path \
        --set stop.max_time=60 --seed $s
done
for s in 4 6 8; do
    run crowd_n5_path_s$s "$TMP/crowd.yaml" --set team.size=5 --set search.collect=path \
        --set 'arena.min=[-12,-12]' --set 'arena.max=[12,12]' --set search.detection_radius=3 --seed $s
done
run crowd_n4_hummingbird "$TMP/crowd.yaml" --set team.size=4 --set team.spread=6 \
    --set agent.vehicle=hummingbird --seed 3
run mid_n3_path "$TMP/mid.yaml" --seed 1
run cube_n4_arrival "$TMP/cube.yaml" --seed 1
run cube_n4_arrival_s3 "$TMP/cube.yaml" --seed 3
run cube_n4_picked "$TMP/cube.yaml" --set search.collect=picked --seed 2
run cube_n3_path "$TMP/cube.yaml" --set team.size=3 --set 'team.starts=[[0,0,6],[-4,-4,6],[4,4,6]]' \
    --set search.collect=path --seed 3
run small_n3_members "$TMP/small.yaml" --seed 1
run small_n2_done "$TMP/small.yaml" --set team.size=2 --set 'team.starts=[[0,0],[1,0]]' \
    --set 'team.members=[]' --seed 2
GEN=$(date +%s.%N)
NRUNS=$(wc -l < "$TMP/list")

# --- Audit every real folder (2 processes) ------------------------------------------
fail=0
split -n l/2 "$TMP/list" "$TMP/part."
for p in "$TMP"/part.a?; do
    ( mapfile -t L < "$p"; rc=0
      "$PY" "$AUDIT" --max-per-rule 1000 "${L[@]}" > "$p.out" 2>&1 || rc=$?
      echo $rc > "$p.rc" ) &
done
wait
cat "$TMP"/part.a?.out | grep -v '^audit_fleet' > "$TMP/orig.out" || true
grep -h '^audit_fleet note' "$TMP"/part.a?.out | sed 's/^/  /' || true
ev=0; ck=0; nv=0
for p in "$TMP"/part.a?; do
    read -r e c v < <(sed -n 's/^audit_fleet: [0-9]* folders, \([0-9]*\) events, \([0-9]*\) checks, \([0-9]*\) violations.*/\1 \2 \3/p' "$p.out")
    ev=$((ev + ${e:-0})); ck=$((ck + ${c:-0})); nv=$((nv + ${v:-0}))
    rc=$(cat "$p.rc")
    if [[ $rc != 0 && $rc != 1 ]]; then
        echo "FAIL: the audit of real runs exited $rc:"; head -20 "$p.out"; fail=1
    fi
done
if [[ $nv != 0 ]]; then
    fail=1
    echo "FAIL: $nv violations in the real runs, by rule (each a disagreement with docs/model.md / README):"
    grep -o ': [a-z-]*: ' "$TMP/orig.out" | sort | uniq -c | sort -rn | sed 's/^/   /'
    echo "  first report of each rule:"
    for r in $(grep -o ': [a-z-]*: ' "$TMP/orig.out" | sort -u | tr -d ': '); do
        grep -m1 ": $r: " "$TMP/orig.out" | sed "s|$RUNS/||" | cut -c1-260 | sed 's/^/   /'
    done
fi
AUD=$(date +%s.%N)

# --- Faults -------------------------------------------------------------------------
# Helpers for the edits (python, prepended to each fault's code): the copy's folder `d`;
# rows(f)/save(f, rows) on a CSV (header first); js()/save_js(s) on summary.json;
# E columns t,kind,reward,cluster,x,y,z,agent; T columns t,x,y,z,mode,...,agent;
# cuts(E): approaches another member's collect cut, as (cut member, approach row,
# collect row, the cut member's next row, cut member later in the order than the
# collector).
HELPERS='
import csv, json, math, re, sys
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
        elif r[1] == "mode_forage":
            appr.pop(k, None)
        if r[1] == "collect":
            if k in appr and appr[k][1] == r[2]:
                del appr[k]
            for k2, (ia, j) in list(appr.items()):
                if k2 != k and j == r[2]:
                    nxt = next(q for q in range(i + 1, len(E)) if E[q][7] == k2)
                    out.append((k2, ia, i, nxt, int(k2) > int(k)))
                    del appr[k2]
    return out
def crashed(s):
    return [k for k, m in enumerate(s["team"]["members"]) if m["status"] == "crashed"]
'
# fault NAME SOURCE_RUN RULE 'python edit': copy the run and edit it; all the copies are
# then audited together (2 processes), and each must show RULE more often than its
# original did.
mkdir -p "$TMP/faults"
: > "$TMP/faults/order"
fault() {
    local name=$1 src=$2 rule=$3 code=$4
    local dst="$TMP/faults/$name"
    cp -r "$RUNS/$src" "$dst"
    if ! "$PY" -c "$HELPERS
$code" "$dst" 2> "$dst.err"; then
        echo "edit-failed" > "$dst.bad"
    fi
    printf '%s %s %s\n' "$name" "$src" "$rule" >> "$TMP/faults/order"
}
echo "faults:"
# Shared field
fault dup_collect crowd_n4_arrival collect-twice '
E = rows("events.csv"); i = next(i for i, r in enumerate(E) if r[1] == "collect")
E.insert(i + 1, list(E[i])); save("events.csv", E)'
fault collect_by_cut_member crowd_n6_s3 collect-twice '
E = rows("events.csv"); k, ia, ic, nx, later = cuts(E)[0]
r = list(E[ic]); r[7] = k; E.insert(ic + 1, r); save("events.csv", E)'
fault collect_far cube_n4_picked collect-distance '
R = rows("rewards.csv"); E = rows("events.csv")
j = int([r for r in E if r[1] == "collect"][5][2]); R[j + 1][2] = repr(float(R[j + 1][2]) + 1.0)
save("rewards.csv", R)'
fault collect_just_out mid_n3_path collect-distance '
R = rows("rewards.csv"); E = rows("events.csv"); s = js(); c = s["world"]["search"]["collect_radius"]
e = [r for r in E if r[1] == "collect"][7]; j = int(e[2]); p = [float(x) for x in e[4:6]]
q = [float(x) for x in R[j + 1][2:4]]; u = [b - a for a, b in zip(p, q)]; n = math.hypot(*u)
for a in range(2):                    # the reward 1 mm beyond collect_radius of the collector
    R[j + 1][2 + a] = repr(p[a] + u[a] / n * (c + 1e-3))
save("rewards.csv", R)'
fault cut_late crowd_n4_arrival approach-cut '
E = rows("events.csv"); k, ia, ic, nx, later = cuts(E)[0]
E[nx][0] = repr(float(E[nx][0]) + 0.003); save("events.csv", E)'
fault cut_one_step_late crowd_n4_arrival approach-cut-step '
E = rows("events.csv"); k, ia, ic, nx, later = next(c for c in cuts(E) if c[4])
t0 = E[nx][0]
for r in E[nx:]:
    if r[7] == k and r[0] == t0: r[0] = repr(float(t0) + 0.001)
save("events.csv", E)'
fault detect_dead cube_n4_picked detect-dead '
E = rows("events.csv"); done = []
for i, r in enumerate(E[1:], 1):
    if r[1] == "collect": done.append((r[2], r[3]))
    if r[1] == "detect" and len(done) > 2:
        j, c = done[0]
        for q in range(i, len(E)):
            if E[q][7] == r[7] and E[q][0] == r[0] and E[q][1] in ("detect", "mode_collect", "approach"):
                E[q][2], E[q][3] = j, c
        break
save("events.csv", E)'
fault approach_dead qtc_n6_arrival approach-dead '
E = rows("events.csv"); done = []
for i, r in enumerate(E[1:], 1):
    if r[1] == "collect": done.append((r[2], r[3]))
    if r[1] == "approach" and E[i - 1][1] == "collect" and len(done) > 5:
        r[2], r[3] = done[0]; break
save("events.csv", E)'
fault missed_detection mid_n3_path missed-detection '
T = rows("trajectory.csv"); R = rows("rewards.csv")
i = next(i for i, r in enumerate(T[1:], 1) if r[-1] == "2" and r[4] == "forage" and float(r[0]) >= 20)
j = next(q for q in range(1, len(R)) if R[q][5] == "")
R[j][2] = repr(float(T[i][1]) + 1.0); R[j][3] = T[i][2]; save("rewards.csv", R)'
fault forage_in_range mid_n3_path forage-in-range '
E = rows("events.csv"); R = rows("rewards.csv")
e = [r for r in E if r[1] == "mode_forage"][2]; j = next(q for q in range(1, len(R)) if R[q][5] == "")
R[j][2] = repr(float(e[4]) + 0.5); R[j][3] = e[5]; save("rewards.csv", R)'
fault collect_late cube_n4_picked collect-late '
s = js(); s["world"]["search"]["collect_radius"] = 0.45; save_js(s)'
fault path_pickup_missed mid_n3_path collect-late '
E = rows("events.csv"); R = rows("rewards.csv"); T = rows("trajectory.csv")
i = next(i for i, r in enumerate(T[1:], 1) if r[-1] == "1" and float(r[0]) >= 20)
j = next(q for q in range(1, len(R)) if R[q][5] == "")
R[j][2] = repr(float(T[i][1]) + 0.1); R[j][3] = T[i][2]; save("rewards.csv", R)'
fault arrival_missed qtc_n6_arrival collect-missed '
E = rows("events.csv")
i = next(i for i in range(2, len(E)) if E[i][1] == "collect" and E[i - 1][1] == "collect"
         and E[i][0] == E[i - 1][0] and E[i][7] == E[i - 1][7])
del E[i]; save("events.csv", E)'
fault picked_extra qtc_n6_arrival collect-target '
s = js(); s["world"]["search"]["collect"] = "picked"; save_js(s)'
# Contact and crashes
fault overlap qtc_n6_arrival contact '
T = rows("trajectory.csv"); E = rows("events.csv")
busy = {(r[0], r[7]) for r in E[1:]}
a = {r[0]: r for r in T[1:] if r[-1] == "0"}
i = next(i for i, r in enumerate(T[1:], 1) if r[-1] == "1" and float(r[0]) >= 10 and r[0] in a
         and (r[0], "1") not in busy and abs(float(r[0]) * 50 - round(float(r[0]) * 50)) < 1e-6)
T[i][1] = repr(float(a[T[i][0]][1]) + 0.05); T[i][2] = a[T[i][0]][2]; T[i][3] = a[T[i][0]][3]
save("trajectory.csv", T)'
fault one_crashed crowd_n6_s3 crash-pair '
s = js(); k = crashed(s)[1]; m = s["team"]["members"][k]; m["status"] = "stopped"; del m["failure"]
save_js(s)'
fault crash_apart cube_n4_arrival crash-pair '
s = js(); k = crashed(s)[1]; T = rows("trajectory.csv")
i = max(i for i, r in enumerate(T) if r[-1] == str(k)); T[i][1] = repr(float(T[i][1]) + 0.5)
save("trajectory.csv", T)'
fault crash_speed crowd_n6_s3 crash-pair '
s = js()
for k in crashed(s):
    m = s["team"]["members"][k]; m["failure"] = re.sub(r"at [0-9.]+ m/s", "at 9.99 m/s", m["failure"])
s["failure"] = re.sub(r"at [0-9.]+ m/s", "at 9.99 m/s", s["failure"]); save_js(s)'
fault crash_names_other crowd_n6_s3 crash-pair '
s = js(); a, b = crashed(s); c = next(k for k in range(6) if k not in (a, b))
m = s["team"]["members"][b]; m["failure"] = re.sub(r"member \d+", f"member {c}", m["failure"]); save_js(s)'
fault bystander_crashed cube_n4_arrival status '
s = js(); c = next(k for k in range(4) if k not in crashed(s)); s["team"]["members"][c]["status"] = "crashed"
save_js(s)'
fault stopped_by_partner crowd_n6_s3 status '
s = js(); s["team"]["stopped_by"] = crashed(s)[1]; save_js(s)'
fault event_after_crash crowd_n6_s3 last-step '
E = rows("events.csv"); s = js(); b = str(crashed(s)[1]); T = E[-1][0]
i = max(i for i, r in enumerate(E) if r[7] == b and r[1] != "end")
r = E.pop(i); r[0] = T; E.insert(len(E) - 6, r); save("events.csv", E)'
# Order and sequence
fault events_swapped mid_n3_path event-order '
E = rows("events.csv"); i = next(i for i in range(1, len(E) - 1) if float(E[i + 1][0]) > float(E[i][0]) + 1)
E[i], E[i + 1] = E[i + 1], E[i]; save("events.csv", E)'
fault step_members_swapped crowd_n4_arrival step-order '
E = rows("events.csv")
i = next(i for i in range(1, len(E) - 1) if E[i][0] == E[i + 1][0] and int(E[i][7]) < int(E[i + 1][7])
         and E[i][1] != "end" and E[i + 1][1] != "end")
E[i], E[i + 1] = E[i + 1], E[i]; save("events.csv", E)'
fault traj_rows_swapped qtc_n2_in1 traj-order '
T = rows("trajectory.csv"); i = [i for i, r in enumerate(T) if r[-1] == "1"][300]
j = next(q for q in range(i + 1, len(T)) if T[q][-1] == "1"); T[i], T[j] = T[j], T[i]
save("trajectory.csv", T)'
fault traj_mode_flipped cube_n4_picked traj-mode '
T = rows("trajectory.csv"); i = [i for i, r in enumerate(T) if r[4] == "forage" and float(r[0]) > 5][10]
T[i][4] = "collect"; save("trajectory.csv", T)'
fault end_dropped mid_n3_path member-missing '
E = rows("events.csv"); i = max(i for i, r in enumerate(E) if r[1] == "end" and r[7] == "2"); del E[i]
save("events.csv", E)'
fault mode_forage_dropped cube_n4_picked sequence '
E = rows("events.csv"); i = [i for i, r in enumerate(E) if r[1] == "mode_forage"][1]; del E[i]
save("events.csv", E)'
fault event_moved qtc_n2_in1 event-position '
E = rows("events.csv"); i = [i for i, r in enumerate(E) if r[1] == "collect"][10]
E[i][4] = repr(float(E[i][4]) + 0.001); save("events.csv", E)'
# Flights
fault detection_flight_moved cube_n4_picked flight-end '
F = rows("flights.csv"); i = next(i for i, r in enumerate(F) if r[7] == "detection")
F[i][11] = repr(float(F[i][11]) + 0.01); F[i][8] = F[i][11]; save("flights.csv", F)'
fault flight_longer mid_n3_path flight-length '
F = rows("flights.csv"); i = next(i for i, r in enumerate(F[1:], 1) if r[7] == "completed")
F[i][6] = repr(float(F[i][6]) * 1.1 + 0.1); save("flights.csv", F)'
fault flight_dropped cube_n4_picked flight-start '
F = rows("flights.csv"); i = [i for i, r in enumerate(F[1:], 1) if r[-1] == "0"][2]; del F[i]
save("flights.csv", F)'
# Summary and clusters
fault total_distance mid_n3_path summary-total '
s = js(); s["distance"] += 1.0; save_js(s)'
fault member_visits crowd_n4_arrival summary-member '
s = js(); m = s["team"]["members"]; m[0]["visits"] += 1; m[1]["visits"] -= 1; save_js(s)'
fault physics_steps mid_n3_path summary-total '
s = js(); s["physics_steps"] += 100; save_js(s)'
fault max_tilt mid_n3_path summary-total '
s = js(); s["max_tilt"] = 10.0; save_js(s)'
fault collected_time cube_n4_arrival rewards-csv '
R = rows("rewards.csv"); j = next(q for q in range(1, len(R)) if R[q][5] != "")
R[j][5] = repr(float(R[j][5]) + 1e-3); save("rewards.csv", R)'
fault first_member cube_n4_arrival cluster-found '
s = js(); c = s["clusters"][0]; c["first_member"] = (c["first_member"] + 1) % 4; save_js(s)'
fault cluster_found_dropped cube_n4_picked cluster-registration '
E = rows("events.csv"); save("events.csv", [r for r in E if r[1] != "cluster_found"])'
fault starts_too_close qtc_n2_in1 team-start '
s = js(); s["world"]["team"]["starts"][1] = [40.1, 50.0]; s["team"]["members"][1]["start"] = [40.1, 50.0]
save_js(s)'
fault status_completed mid_n3_path status '
s = js(); s["status"] = "completed"
for m in s["team"]["members"]: m["status"] = "completed"
save_js(s)'
cut -d' ' -f1 "$TMP/faults/order" | sed "s|^|$TMP/faults/|" > "$TMP/faults/list"
split -n l/2 "$TMP/faults/list" "$TMP/faults/part."
for p in "$TMP"/faults/part.a?; do
    ( mapfile -t L < "$p"; "$PY" "$AUDIT" --max-per-rule 1000 "${L[@]}" > "$p.out" 2>&1 || true ) &
done
wait
cat "$TMP"/faults/part.a?.out > "$TMP/faults/all.out"
caught=0
missed=0
while read -r name src rule; do
    dst="$TMP/faults/$name"
    before=$(grep -c "^$RUNS/$src/[a-z_.]*\(:[0-9]*\)\?: $rule: " "$TMP/orig.out" || true)
    after=$(grep -c "^$dst/[a-z_.]*\(:[0-9]*\)\?: $rule: " "$TMP/faults/all.out" || true)
    if [[ -e $dst.bad ]]; then
        missed=$((missed + 1)); echo "  MISSED $name (the edit failed: $(tail -1 "$dst.err"))"
    elif grep -q "^$dst: malformed" "$TMP/faults/all.out"; then
        missed=$((missed + 1)); echo "  MISSED $name (the copy is malformed, exit 2: $(grep -m1 "^$dst: malformed" "$TMP/faults/all.out" | cut -c1-150))"
    elif [[ $after -gt $before ]]; then
        caught=$((caught + 1))
        printf '  caught %-24s %s\n' "$name" "$(grep -m1 "^$dst/[a-z_.]*\(:[0-9]*\)\?: $rule: " "$TMP/faults/all.out" | sed "s|$TMP/faults/||" | cut -c1-150)"
    else
        missed=$((missed + 1))
        echo "  MISSED $name (rule $rule reported $after times, $before on the original):"
        grep "^$dst/" "$TMP/faults/all.out" | head -5 | sed "s|$TMP/faults/||; s/^/      /"
    fi
done < "$TMP/faults/order"
# A malformed folder exits 2.
mkdir -p "$TMP/faults/malformed"; cp -r "$RUNS/mid_n3_path" "$TMP/faults/malformed/m"
rm "$TMP/faults/malformed/m/events.csv"
rc=0; "$PY" "$AUDIT" "$TMP/faults/malformed/m" > /dev/null || rc=$?
if [[ $rc == 2 ]]; then caught=$((caught + 1)); echo "  caught malformed                 (exit 2, events.csv missing)"
else missed=$((missed + 1)); echo "  MISSED malformed (exit $rc, expected 2)"; fi
END=$(date +%s.%N)
printf 'audit_fleet_test: %d runs (%.1f s), %d events, %d checks, %d violations (audit %.1f s); %d faults caught, %d missed; total %.1f s\n' \
    "$NRUNS" "$(echo "$GEN - $START" | bc)" "$ev" "$ck" "$nv" "$(echo "$AUD - $GEN" | bc)" \
    "$caught" "$missed" "$(echo "$END - $START" | bc)"
[[ $fail == 0 && $missed == 0 ]]
