#!/usr/bin/env bash
# audit_vehicle_test.sh LEVYSIM_BINARY SOURCE_DIR
#
# Quadrotor run folders with the IMU estimator and the battery (and without), audited by
# audit_vehicle.py, which was written from docs/model.md and the README alone: every
# trajectory row's attitude error against its quaternions, the battery's energy identity,
# its charge and voltage replayed from the logged rotor speeds. Then copies with one
# injected fault each must be reported. Exit 0 when the real folders are clean and every
# fault is caught. About 10 s.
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
"$PY" "$AUDIT" "$TMP"/{both,imu,battery,humming,odometry,plain}

# fault NAME BASE PYTHON: a copy of BASE edited by PYTHON (s: summary dict, rows: the
# trajectory's CSV rows, header first) must make the audit exit 1.
fail=0
fault() {
  local name=$1 base=$2 edit=$3
  mkdir -p "$TMP/f/$name"
  cp "$TMP/$base/summary.json" "$TMP/$base/trajectory.csv" "$TMP/f/$name/"
  "$PY" - "$TMP/f/$name" "$edit" <<'PYEOF'
import csv, json, os, sys
d, edit = sys.argv[1], sys.argv[2]
s = json.load(open(os.path.join(d, "summary.json")))
rows = list(csv.reader(open(os.path.join(d, "trajectory.csv"))))
col = lambda name: rows[0].index(name)
exec(edit)
json.dump(s, open(os.path.join(d, "summary.json"), "w"))
csv.writer(open(os.path.join(d, "trajectory.csv"), "w", newline=""), lineterminator="\n").writerows(rows)
PYEOF
  if "$PY" "$AUDIT" "$TMP/f/$name" > "$TMP/f/$name.log" 2>&1; then
    echo "FAULT $name: NOT reported"
    fail=1
  else
    echo "fault $name: reported: $(grep -m1 -v '^audit_vehicle:' "$TMP/f/$name.log" || true)"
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
[[ $fail -eq 0 ]] || { echo "audit_vehicle_test: FAIL: an injected fault went unreported"; exit 1; }
echo "audit_vehicle_test: real folders clean, every fault reported"
