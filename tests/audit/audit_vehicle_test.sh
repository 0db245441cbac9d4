#!/usr/bin/env bash
# audit_vehicle_test.sh LEVYSIM_BINARY SOURCE_DIR
#
# Quadrotor run folders with the IMU estimator and the battery (and without), audited by
# audit_vehicle.py, which was written from docs/model.md and the README alone: every
# trajectory row's attitude error against its quaternions, the battery's energy identity,
# its charge and voltage replayed from the logged rotor speeds; and quadrotors among
# obstacles (urban_blocks truncate and reflect, the forest reflecting, a 3D world of boxes
# and cylinders, a courtyard (approaches to rewards by the walls), a crash with no margin):
# every row's clearance, the margin, line of sight at detections and approaches, obstacle
# ends, the crash's obstacle. Then copies with one injected fault each must be reported
# (by the named check, when a message is given). Exit 0 when the real folders are clean
# and every fault is caught. About 40 s.
set -euo pipefail
[[ $# -eq 2 ]] || { echo "usage: $0 LEVYSIM_BINARY SOURCE_DIR" >&2; exit 2; }
BIN=$(readlink -f "$1")
SRC=$(readlink -f "$2")
PY=/usr/bin/python3
AUDIT="$SRC/tests/audit/audit_vehicle.py"
Q="$SRC/worlds/quadrotor_two_clusters.yaml"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

run() {
  local name=$1
  shift
  "$BIN" run "$Q" --out "$TMP/$name" --force -q "$@"
}
# A depleting battery (8% of the Crazyflie's: about 20 s), the IMU, both, the Hummingbird
# with rotor noise and its own battery, odometry, and a plain run.
run both --seed 2 --set navigation.attitude=imu --set 'agent.battery={initial_charge: 0.08}' --set stop.max_time=300
run imu --seed 3 --set navigation.attitude=imu --set stop.max_time=60
run battery --seed 4 --set agent.battery=preset --set stop.max_time=60
run humming --seed 5 --set 'agent.vehicle={preset: hummingbird, motor_noise: 30, rotor_drag_at: hubs}' \
  --set agent.battery=preset --set navigation.attitude=imu --set stop.max_time=60
run odometry --seed 6 --set navigation.source=odometry --set navigation.attitude=imu --set stop.max_time=60
run plain --seed 7 --set stop.max_time=60
grep -q battery_depleted "$TMP/both/summary.json" || { echo "audit_vehicle_test: the small battery did not run out"; exit 1; }

# Among obstacles (docs/model.md 2a, "The quadrotor among obstacles"), 300 s each at most:
# a sparse Poisson field in the town's streets (detections behind corners, obstacle ends),
# the same reflecting, the forest reflecting (2D cylinders), a 3D world, the courtyard
# (approaches to rewards by the walls) and no margin with a low crash speed.
U="$SRC/worlds/urban_blocks.yaml"
SPARSE=(--set agent.type=quadrotor --set stop.max_time=300 --set 'rewards.clusters=[]' --set rewards.poisson.density=0.002)
"$BIN" run "$U" --out "$TMP/urban" --force -q "${SPARSE[@]}"
"$BIN" run "$U" --out "$TMP/urban_reflect" --force -q "${SPARSE[@]}" --set arena.boundary=reflect
"$BIN" run "$SRC/worlds/forest.yaml" --out "$TMP/forest_reflect" --force -q "${SPARSE[@]}" --set arena.boundary=reflect --set start=[0,0]
"$BIN" run "$U" --out "$TMP/courtyard" --force -q --set agent.type=quadrotor --set stop.max_time=60 --set start=[72,72]
"$BIN" run "$U" --out "$TMP/crash" --force -q --set agent.type=quadrotor --set stop.max_time=300 \
  --set agent.obstacle_margin=0 --set agent.crash_speed=0.05 2> "$TMP/crash.log" || true
cat > "$TMP/obstacles_3d.yaml" <<'YAML'
name: quadrotor_obstacles_3d
seed: 3
dimensions: 3
arena: {min: [-30, -30, 0], max: [30, 30, 16], boundary: truncate}
start: [0, 0, 6]
rewards:
  poisson: {density: 0.0008}
obstacles:
  - {box: {center: [8, 0, 6], size: [3, 14, 12]}}
  - {box: {center: [-10, 8, 4], size: [10, 3, 8], yaw_deg: 30}}
  - {box: {center: [0, -12, 10], size: [8, 8, 3], yaw_deg: -20}}
  - {box: {center: [-15, -15, 8], size: [4, 4, 16]}}
  - {box: {center: [18, 18, 3], size: [6, 6, 6], yaw_deg: 45}}
  - {cylinder: {center: [-4, 4], radius: 1.5, height: 14}}
  - {cylinder: {center: [14, -14], radius: 2.5, height: 9, base: 2}}
  - {cylinder: {center: [-20, 12], radius: 1, height: 16}}
  - {cylinder: {center: [4, 18], radius: 3, height: 5, base: 8}}
  - {cylinder: {center: [22, -4], radius: 1.2, height: 12}}
search: {policy: levy, mu: 2.0, detection_radius: 6, collect_radius: 0.5, foraging: destructive, speed: 2.0}
agent: {type: quadrotor}
stop: {max_time: 300, when: all_collected}
YAML
"$BIN" run "$TMP/obstacles_3d.yaml" --out "$TMP/obst3d" --force -q
grep -q '"status": *"crashed"' "$TMP/crash/summary.json" || { echo "audit_vehicle_test: the no-margin run did not crash"; exit 1; }
for d in urban urban_reflect forest_reflect obst3d; do
  grep -q ',detect,' "$TMP/$d/events.csv" || { echo "audit_vehicle_test: $d has no detection"; exit 1; }
done
grep -q ',obstacle,' "$TMP/urban/flights.csv" || { echo "audit_vehicle_test: urban has no obstacle end"; exit 1; }
"$PY" "$AUDIT" "$TMP"/{both,imu,battery,humming,odometry,plain,urban,urban_reflect,forest_reflect,courtyard,crash,obst3d}

# fault NAME BASE PYTHON [MESSAGE]: a copy of BASE edited by PYTHON (s: summary dict,
# rows: the trajectory's CSV rows, header first; fl, ev, rw: flights, events, rewards,
# likewise) must make the audit exit 1, with a line containing MESSAGE when given. For
# obstacle faults: G (audit_vehicle.Shapes of the world), D, P(table, i) / setP(table, i, p)
# a row's position, near(p) -> (clearance, obstacle, outward normal), hidden_spot(p, rmax)
# -> a free point within rmax of p whose line of sight to p is blocked.
fail=0
fault() {
  local name=$1 base=$2 edit=$3 expect=${4:-}
  mkdir -p "$TMP/f/$name"
  cp "$TMP/$base/summary.json" "$TMP/$base/"*.csv "$TMP/f/$name/"
  PYTHONDONTWRITEBYTECODE=1 "$PY" - "$TMP/f/$name" "$edit" "$SRC/tests/audit" <<'PYEOF'
import csv, json, math, os, sys
import numpy as np
d, edit = sys.argv[1], sys.argv[2]
sys.path.insert(0, sys.argv[3])
import audit_vehicle as av
s = json.load(open(os.path.join(d, "summary.json")))
names = [n for n in ("trajectory", "flights", "events", "rewards") if os.path.exists(os.path.join(d, n + ".csv"))]
tab = {n: list(csv.reader(open(os.path.join(d, n + ".csv")))) for n in names}
rows, fl, ev, rw = (tab.get(n) for n in ("trajectory", "flights", "events", "rewards"))
col = lambda name: rows[0].index(name)
W = s["world"]
D = int(W.get("dimensions", 2))
G = av.Shapes(W["obstacles"], D) if W.get("obstacles") else None
XYZ = {id(rows): ["x", "y", "z"], id(fl): ["x0", "y0", "z0"], id(ev): ["x", "y", "z"], id(rw): ["x", "y", "z"]}
def P(table, i):
    return np.array([float(table[i][table[0].index(c)]) for c in XYZ[id(table)][:D]])
def setP(table, i, p):
    for c, v in zip(XYZ[id(table)][:D], p):
        table[i][table[0].index(c)] = repr(float(v))
def near(p):
    sd = G.sd(np.asarray(p, float)[None])[0]
    j = int(np.argmin(sd))
    return float(sd[j]), j, G.normal(p, j)
def hidden_spot(p, rmax):
    m = 180 if D == 2 else 600                  # directions on the circle / sphere
    k = np.arange(m) + 0.5
    z = np.zeros(m) if D == 2 else 1 - 2 * k / m
    a = 2 * math.pi * k / m if D == 2 else math.pi * (1 + 5 ** 0.5) * k
    U = np.stack([np.sqrt(1 - z * z) * np.cos(a), np.sqrt(1 - z * z) * np.sin(a), z], 1)[:, :D]
    for r in np.linspace(0.3 * rmax, 0.98 * rmax, 30):
        for u in U:
            x = p + r * u
            if near(x)[0] > 0.6 and G.runs(x, p).max() > 0.05:
                return x
    return None
def move_behind(kind):
    """Move the first `kind` event whose reward can be hidden within 0.98 r_d to a free
    point behind an obstacle from it (the line of sight blocked)."""
    rd = float(W["search"]["detection_radius"])
    for k in range(1, len(ev)):
        if ev[k][1] == kind:
            r = next(r for r in range(1, len(rw)) if rw[r][0] == ev[k][2])
            x = hidden_spot(P(rw, r), rd)
            if x is not None:
                setP(ev, k, x)
                return
    raise SystemExit(f"move_behind: no {kind} event can be hidden")
exec(edit)
json.dump(s, open(os.path.join(d, "summary.json"), "w"))
for n in names:
    csv.writer(open(os.path.join(d, n + ".csv"), "w", newline=""), lineterminator="\n").writerows(tab[n])
PYEOF
  if "$PY" "$AUDIT" "$TMP/f/$name" > "$TMP/f/$name.log" 2>&1; then
    echo "FAULT $name: NOT reported"
    fail=1
  elif [[ -n $expect ]] && ! grep -q -F -- "$expect" "$TMP/f/$name.log"; then
    echo "FAULT $name: reported, but not by the check that says '$expect':"
    grep -v '^audit_vehicle:' "$TMP/f/$name.log" | head -3
    fail=1
  else
    echo "fault $name: reported: $(grep -m1 -v -e '^audit_vehicle:' -e '^NOTE' "$TMP/f/$name.log" || true)"
  fi
}
fault att_cell both 'rows[500][col("attitude_error_deg")] = repr(float(rows[500][col("attitude_error_deg")]) * 1.01)'
fault est_nonunit both 'rows[300][col("est_qw")] = repr(float(rows[300][col("est_qw")]) - 1e-5)'
fault energy both 's["battery"]["energy_wh"] *= 1 + 1e-5'
fault voltage both 's["battery"]["voltage"] = 3.2'
fault charge battery 's["battery"]["remaining_charge"] += 0.05'
fault per_wh battery 's["battery"]["rewards_per_wh"] = 1.0'
fault max_att imu 's["max_attitude_error_deg"] *= 0.5'
fault plain_battery plain 's["battery"] = {"energy_wh": 1.0}'
fault plain_att plain 's["mean_attitude_error_deg"] = 0.1'
# Obstacles. A forage row moved into its nearest building (D1a); the closest forage row
# moved 0.1 m towards its building, still clear of the body (D1b, the margin); a slow wall
# touch of the courtyard made fast (D1c); a detection and an approach moved behind a wall,
# a detection given a reward 20 m away (D2); an obstacle end (the next flight's start)
# moved 0.3 m off the clearance boundary, the flight after an obstacle end given length 0 (D3); a crash naming
# a missing obstacle, a far one, its last row moved away, a failure naming an obstacle
# without a crash (D4); the same in 3D and among the forest's trunks.
FIRST_FORAGE='i = next(k for k in range(1000, len(rows)) if rows[k][col("mode")] == "forage")'
CLOSEST='F = [k for k in range(1, len(rows)) if rows[k][col("mode")] == "forage"]
i = F[int(np.argmin(G.sd(np.array([P(rows, k) for k in F])).min(1) + np.array([float(rows[k][col("tracking_error")]) for k in F])))]'
fault obst_row_inside urban "$FIRST_FORAGE"'; setP(rows, i, G.c[near(P(rows, i))[1]])' 'the body is inside the obstacle'
fault obst_margin urban "$CLOSEST"'; c, j, n = near(P(rows, i)); setP(rows, i, P(rows, i) - 0.1 * n)' 'the margin is not kept'
fault obst_margin_reflect urban_reflect "$CLOSEST"'; c, j, n = near(P(rows, i)); setP(rows, i, P(rows, i) - 0.1 * n)' 'the margin is not kept'
fault obst_touch_fast courtyard 'i = 1 + int(np.argmin([near(P(rows, k))[0] for k in range(1, len(rows))]))
c, j, n = near(P(rows, i)); setP(rows, i, P(rows, i) - (c - 0.0602) * n)
for a, v in zip(("vx", "vy", "vz"), -1.5 * n): rows[i][col(a)] = repr(float(v))' 'but the run did not end crashed there'
fault obst_detect_behind urban 'move_behind("detect")' 'the line of sight runs'
fault obst_detect_far urban 'k = next(k for k in range(1, len(ev)) if ev[k][1] == "detect")
ev[k][2] = next(rw[r][0] for r in range(1, len(rw)) if np.linalg.norm(P(rw, r) - P(ev, k)) > 20)' '> r_d'
fault obst_approach_behind urban 'move_behind("approach")' 'the line of sight runs'
fault obst_end_off urban 'k = next(k for k in range(1, len(fl) - 1) if fl[k][7] == "obstacle" and float(fl[k][6]) > 0)
x = P(fl, k + 1); c, j, n = near(x); setP(fl, k + 1, x + 0.3 * n)' "but no obstacle's clearance lies in"
fault obst_zero_after_end urban 'k = next(k for k in range(1, len(fl) - 1) if fl[k][7] == "obstacle" and float(fl[k][6]) > 0)
fl[k + 1][6] = "0"; fl[k + 1][7] = "obstacle"' 'has length 0'
fault obst_crash_missing crash 's["failure"] = "crashed: hit obstacles[999] at 0.39 m/s"' 'names obstacles[999] but the world has'
fault obst_crash_other crash 's["failure"] = s["failure"].replace("obstacles[109]", "obstacles[0]")' 'from obstacles[0], not within'
fault obst_crash_moved crash 'c, j, n = near(P(rows, len(rows) - 1)); setP(rows, len(rows) - 1, P(rows, len(rows) - 1) + 0.3 * n)' 'not within'
fault obst_failure_no_crash urban 's["failure"] = "crashed: hit obstacles[3] at 1.5 m/s"' 'names an obstacle'
fault obst3d_row_inside obst3d "$FIRST_FORAGE"'; setP(rows, i, G.c[near(P(rows, i))[1]])' 'the body is inside the obstacle'
fault obst3d_margin obst3d "$CLOSEST"'; c, j, n = near(P(rows, i)); setP(rows, i, P(rows, i) - 0.1 * n)' 'the margin is not kept'
fault obst3d_detect_behind obst3d 'move_behind("detect")' 'the line of sight runs'
fault obst_trunk_behind forest_reflect 'move_behind("detect")' 'the line of sight runs'
[[ $fail -eq 0 ]] || { echo "audit_vehicle_test: FAIL: an injected fault went unreported"; exit 1; }
echo "audit_vehicle_test: real folders clean, every fault reported"
