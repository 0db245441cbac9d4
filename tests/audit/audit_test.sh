#!/usr/bin/env bash
# audit_test.sh LEVYSIM_BINARY SOURCE_DIR
#
# Generates levysim run folders over a matrix of worlds (foraging x boundary x
# dimension, every search.collect value, brownian and ballistic policies, several
# seeds; worlds with obstacles: the town grid, the forest, a 3D world of turned boxes
# and cylinders, a cluttered one of overlapping obstacles; worlds with terrain: the
# hills and a ridged terrain under a box and a cylinder; worlds without line of sight:
# those with search.line_of_sight false, and a hand-built world of walls hiding rewards
# near the start and a walled courtyard; collect: path among obstacles: the town, the
# forest, the 3D world, the ridges, a fence of thin walls and walled pockets, with line
# of sight on and off), audits them all with the independent
# brute-force auditor audit_run.py,
# then proves the auditor can fail: copies of real run folders with one injected
# fault each must each be reported (non-zero exit and a new violation of the expected
# kind).
# Exit status: 0 when every real folder is clean and every injected fault is caught.
# Set AUDIT_VIOLATIONS_OUT=FILE to keep the full list of violations on real folders.
# Runs in ~27 s on 2 cores (generation ~1.5 s, audit ~11 s in 2 processes, faults ~15 s;
# the obstacle runs and faults add ~12 s; the terrain runs and faults add ~10 s: 7 runs,
# 7 faults; the line-of-sight-off runs and faults add ~9 s: 15 runs
# in 1.2 s, their audit 3.4 s in 2 processes, 6 faults 4.6 s; the pick-up runs and
# faults add ~9 s: 14 runs in 0.6 s, their audit 2.8 s in 2 processes, 6 faults 5.5 s).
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
    [[ $world == /* ]] || world="$W/$world"
    "$BIN" run "$world" --out "$RUNS/$name" --force -q "$@"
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

# --- Worlds with obstacles (model 2a; truncate and reflect only, line of sight on) ---
# A 3D world: turned boxes (one reaching past the walls) and cylinders standing on the
# ground or floating (base > 0), two clusters among them, r_d = 4 m.
cat > "$TMP/obstacles_3d.yaml" <<'YAML'
name: obstacles_3d
seed: 1
dimensions: 3
arena: {min: [-30, -30, 0], max: [30, 30, 24], boundary: truncate}
start: [0, 0, 12]
rewards:
  clusters:
    - {center: [12, 12, 8], radius: 9, count: 300}
    - {center: [-14, -10, 14], radius: 8, count: 300}
obstacles:
  - {box: {center: [10, 10, 6], size: [6, 4, 12], yaw_deg: 30}}
  - {box: {center: [16, 14, 10], size: [3, 8, 4], yaw_deg: -20}}
  - {box: {center: [-12, -12, 12], size: [5, 5, 24]}}
  - {box: {center: [-16, -6, 16], size: [8, 2, 3], yaw_deg: 45}}
  - {box: {center: [0, 20, 5], size: [20, 2, 10], yaw_deg: 10}}
  - {box: {center: [28, -28, 12], size: [10, 10, 30], yaw_deg: 15}}
  - {cylinder: {center: [8, 16], radius: 1.5, height: 20, base: 0}}
  - {cylinder: {center: [14, 6], radius: 1, height: 6, base: 4}}
  - {cylinder: {center: [-8, -14], radius: 2, height: 8, base: 10}}
  - {cylinder: {center: [-18, -12], radius: 1.2, height: 24}}
  - {cylinder: {center: [-10, -4], radius: 0.8, height: 10, base: 12}}
  - {cylinder: {center: [5, -5], radius: 3, height: 4, base: 2}}
search: {policy: levy, mu: 2.0, detection_radius: 4, collect_radius: 0.3, foraging: destructive, speed: 2.0}
agent: {type: kinematic}
stop: {max_time: 1500, when: all_collected}
YAML
# A small cluttered 2D world: overlapping boxes forming V-shaped corners, touching
# cylinders, obstacles reaching past the walls; a dense NDF Poisson field, r_d = 1 m.
cat > "$TMP/clutter.yaml" <<'YAML'
name: clutter
seed: 1
dimensions: 2
arena: {min: [-20, -20], max: [20, 20], boundary: reflect}
start: [0, 0]
rewards: {poisson: {density: 0.3}}
obstacles:
  - {box: {center: [-10, 10], size: [12, 1], yaw_deg: 20}}
  - {box: {center: [-10, 10], size: [12, 1], yaw_deg: -20}}
  - {box: {center: [10, 10], size: [8, 8], yaw_deg: 45}}
  - {box: {center: [14, 14], size: [8, 2]}}
  - {cylinder: {center: [10, -10], radius: 3}}
  - {box: {center: [10, -14], size: [6, 6], yaw_deg: 10}}
  - {box: {center: [-20, -10], size: [6, 6], yaw_deg: 30}}
  - {cylinder: {center: [20, 0], radius: 2}}
  - {box: {center: [-5, -12], size: [10, 0.5], yaw_deg: 80}}
  - {box: {center: [-3, -12], size: [10, 0.5], yaw_deg: 100}}
  - {cylinder: {center: [0, 8], radius: 1.5}}
  - {cylinder: {center: [2.5, 8], radius: 1.5}}
  - {box: {center: [0, 19.5], size: [10, 3]}}
search: {policy: levy, mu: 1.6, detection_radius: 1, collect_radius: 0.2, foraging: non_destructive,
         restart_distance: 2, speed: 1.0}
agent: {type: kinematic}
stop: {max_time: 3000, when: max_time}
YAML
# The town with a sparse Poisson field and r_d = 20 m (longer than a building): many
# rewards lie within r_d behind buildings and come into sight inside their balls.
UBP=(urban_blocks.yaml --set rewards.poisson.density=0.003 --set search.detection_radius=20
     --set search.min_flight=5 --set stop.max_time=3000)
# The forest with a Poisson field and r_d = 3 m: detections among the trunks.
FOP=(forest.yaml --set stop.max_time=1500 --set rewards.poisson.density=0.02 --set search.detection_radius=3)
run ob_urban_s1           urban_blocks.yaml --set stop.max_time=3000 --seed 1
run ob_urban_reflect_s2   urban_blocks.yaml --set stop.max_time=3000 --set arena.boundary=reflect --seed 2
run ob_urban_arrival_s3   urban_blocks.yaml --set stop.max_time=1500 --set search.collect=arrival \
    --set search.collect_radius=1.5 --set 'start=[-96,30]' --seed 3
run ob_urbanp_s2          "${UBP[@]}" --seed 2
run ob_urbanp_reflect_s4  "${UBP[@]}" --set arena.boundary=reflect --seed 4
run ob_urbanp_ndf_s3      "${UBP[@]}" --set search.foraging=non_destructive --set search.restart_distance=30 --seed 3
run ob_forest_s1          forest.yaml --set stop.max_time=3000 --seed 1
run ob_forestp_ndf_s2     "${FOP[@]}" --set search.foraging=non_destructive --set search.restart_distance=6 --seed 2
run ob_forestp_arrival_reflect_s4 "${FOP[@]}" --set search.collect=arrival --set search.collect_radius=1.5 \
    --set arena.boundary=reflect --seed 4
run ob_3d_s1              "$TMP/obstacles_3d.yaml" --seed 1
run ob_3d_reflect_s5      "$TMP/obstacles_3d.yaml" --set arena.boundary=reflect --set rewards.poisson.density=0.01 --seed 5
run ob_3d_ndf_s2          "$TMP/obstacles_3d.yaml" --set search.foraging=non_destructive \
    --set search.restart_distance=6 --set stop.max_time=1000 --seed 2
# Few rewards and long flights: hundreds of reflections on obstacle faces (3D: box
# tops, cylinder caps and sides), each checked as a mirror on the normal.
run ob_3d_bounce_s1       "$TMP/obstacles_3d.yaml" --set arena.boundary=reflect --set 'rewards.clusters[0].count=3' \
    --set 'rewards.clusters[1].count=3' --set search.mu=1.2 --set search.detection_radius=1 \
    --set search.min_flight=1 --set stop.max_time=3000 --set stop.when=max_time --seed 1
run ob_clutter_bounce_s3  "$TMP/clutter.yaml" --set rewards.poisson.density=0.002 --set search.mu=1.1 \
    --set stop.max_time=10000 --seed 3
run ob_clutter_ndf_reflect_s1  "$TMP/clutter.yaml" --set stop.max_time=1500 --seed 1
run ob_clutter_df_truncate_s2  "$TMP/clutter.yaml" --set stop.max_time=1500 --set search.foraging=destructive \
    --set arena.boundary=truncate --seed 2

# --- Worlds with terrain (model 2a, "Terrain"; 3D, truncate and reflect) -------------
# A ridged terrain smaller than the arena (its footprint's vertical sides are faces a
# flight can end or reflect on), under a box and a cylinder (the prisms' indices come
# after theirs), with a peak through the ceiling and a hollow below the floor; ridges
# 13-15 m high every 16 m hide the valleys from each other; written inline (heights:).
"$PY" - > "$TMP/ridges.yaml" <<'EOF'
import math
nx, ny = 16, 18            # 4 m cells from (-30, -35): the footprint is [-30, 30] x [-35, 33]
rows = []
for j in range(ny):
    r = []
    for i in range(nx):
        h = 1.0 + 0.8 * math.sin(0.7 * i + 0.3 * j) + 0.5 * math.cos(0.45 * j)
        if i % 4 == 2:
            h = 13.0 + 2.0 * math.sin(0.5 * j)       # a ridge along y
        if (i, j) in ((10, 8), (10, 9)):
            h = 24.0                                 # through the ceiling (z = 20)
        if (i, j) in ((5, 12), (6, 12), (5, 13)):
            h = -2.5                                 # below the floor (z = 0)
        r.append(round(h, 3))
    rows.append(r)
print(f"""name: ridges
seed: 1
dimensions: 3
arena: {{min: [-40, -40, 0], max: [40, 40, 20], boundary: truncate}}
start: [-36, 0, 10]
rewards:
  clusters:
    - {{center: [8, 10, 4], radius: 8, count: 40}}
    - {{center: [-20, -20, 3], radius: 6, count: 40}}
  poisson: {{density: 0.002}}
obstacles:
  - {{box: {{center: [-36, -30, 5], size: [4, 6, 10], yaw_deg: 20}}}}
  - {{cylinder: {{center: [34, 30], radius: 2, height: 12}}}}
  - {{terrain: {{origin: [-30, -35], cell: 4, heights: {rows}}}}}
search: {{policy: levy, mu: 1.8, detection_radius: 12, collect_radius: 0.3, foraging: destructive, speed: 2.0}}
agent: {{type: kinematic}}
stop: {{max_time: 3000, when: max_time}}""")
EOF
# Low ceiling (16 m, just over the ridges) and r_d = 20 m: rewards come into sight over
# the ridges inside their balls.
RLOW=("$TMP/ridges.yaml" --set search.detection_radius=20 --set 'arena.max=[40,40,16]' --set 'start=[-36,0,8]')
run te_hills_s1          hills.yaml --seed 1
run te_hills_reflect_s2  hills.yaml --set arena.boundary=reflect --seed 2
run te_hills_ndf_s3      hills.yaml --set search.foraging=non_destructive --set stop.max_time=3000 --seed 3
run te_ridges_s1         "$TMP/ridges.yaml" --seed 1
run te_ridges_reflect_s2 "$TMP/ridges.yaml" --set arena.boundary=reflect --seed 2
run te_ridges_low_s3     "${RLOW[@]}" --seed 3
run te_ridges_ndf_s4     "$TMP/ridges.yaml" --set search.foraging=non_destructive --set search.restart_distance=15 \
    --set search.detection_radius=6 --seed 4

# --- Line of sight off (model 2a, "Without line of sight") -----------------------------
# Detection through obstacles as in open space, Mode B only along free straight lines,
# blocked rewards passed by until the path leaves their r_d ball. A hand-built world:
# walls hide two rewards within r_d of the start, a walled courtyard (one gap) holds a
# cluster the searcher senses from outside, a cylinder and a turned wall in the other.
cat > "$TMP/wall_at_start.yaml" <<'YAML'
name: wall_at_start
seed: 1
dimensions: 2
arena: {min: [-30, -30], max: [30, 30], boundary: truncate}
start: [0, 0]
rewards:
  clusters:
    - {center: [16, 16], radius: 3, count: 30}
    - {center: [-15, -15], radius: 5, count: 30}
  points: [[5, 0], [0, -6.5]]
obstacles:
  - {box: {center: [3, 0], size: [0.5, 8]}}
  - {box: {center: [0, -4], size: [6, 0.5]}}
  - {box: {center: [16, 11], size: [10, 0.4]}}
  - {box: {center: [16, 21], size: [10, 0.4]}}
  - {box: {center: [11, 16], size: [0.4, 10]}}
  - {box: {center: [21, 13], size: [0.4, 4]}}
  - {box: {center: [21, 19.5], size: [0.4, 3]}}
  - {cylinder: {center: [-15, -15], radius: 1.5}}
  - {box: {center: [-9, -15], size: [0.4, 8], yaw_deg: 20}}
search: {policy: levy, mu: 1.8, detection_radius: 8, collect_radius: 0.5, foraging: destructive, speed: 1.0,
         line_of_sight: false}
agent: {type: kinematic}
stop: {max_time: 4000, when: all_collected}
YAML
# Two thin crossing walls through a cluster, collect: arrival with c = 1.5 m: rewards
# within c lie behind a wall (not collected) or were passed by (collected).
cat > "$TMP/thin_walls.yaml" <<'YAML'
name: thin_walls
seed: 1
dimensions: 2
arena: {min: [-20, -20], max: [20, 20], boundary: truncate}
start: [-15, 0]
rewards:
  clusters:
    - {center: [0, 0], radius: 4, count: 120}
obstacles:
  - {box: {center: [0, 0], size: [0.2, 12]}}
  - {box: {center: [0, 0], size: [12, 0.2]}}
search: {policy: levy, mu: 2.0, detection_radius: 5, collect_radius: 1.5, collect: arrival,
         foraging: destructive, speed: 1.0, line_of_sight: false}
agent: {type: kinematic}
stop: {max_time: 3000, when: all_collected}
YAML
NL=(--set search.line_of_sight=false)
run nl_urban_s1            urban_blocks.yaml "${NL[@]}" --set stop.max_time=3000 --seed 1
run nl_urban_reflect_s2    urban_blocks.yaml "${NL[@]}" --set stop.max_time=3000 --set arena.boundary=reflect --seed 2
run nl_urban_arrival_s3    urban_blocks.yaml "${NL[@]}" --set stop.max_time=1500 --set search.collect=arrival \
    --set search.collect_radius=1.5 --set 'start=[-96,30]' --seed 3
run nl_urbanp_s2           "${UBP[@]}" "${NL[@]}" --seed 2
run nl_urbanp_ndf_s3       "${UBP[@]}" "${NL[@]}" --set search.foraging=non_destructive --set search.restart_distance=30 --seed 3
run nl_forestp_ndf_s2      "${FOP[@]}" "${NL[@]}" --set search.foraging=non_destructive --set search.restart_distance=6 --seed 2
run nl_forestp_reflect_s4  "${FOP[@]}" "${NL[@]}" --set arena.boundary=reflect --seed 4
run nl_3d_s1               "$TMP/obstacles_3d.yaml" "${NL[@]}" --seed 1
run nl_ridges_low_s3       "${RLOW[@]}" "${NL[@]}" --seed 3
run nl_wall_s1             "$TMP/wall_at_start.yaml" --seed 1
run nl_wall_reflect_s2     "$TMP/wall_at_start.yaml" --set arena.boundary=reflect --seed 2
run nl_wall_ndf_s3         "$TMP/wall_at_start.yaml" --set search.foraging=non_destructive --set search.restart_distance=10 \
    --set stop.max_time=3000 --set stop.when=max_time --seed 3
# a third reward within r_d of the start in sight: Mode B at t = 0, the hidden two passed by
run nl_wall_free_arrival_s4 "$TMP/wall_at_start.yaml" --set 'rewards.points=[[5,0],[0,-6.5],[2.9,5]]' \
    --set search.collect=arrival --set search.collect_radius=1.5 --seed 4
# the start 3 m outside the courtyard's wall: only hidden rewards within r_d at t = 0
run nl_wall_court_s5       "$TMP/wall_at_start.yaml" --set 'start=[14,8]' --seed 5
run nl_thin_arrival_s3     "$TMP/thin_walls.yaml" --seed 3

# --- Pick-ups on the way among obstacles (model 2a, "Pick-ups on the way"; collect: path)
# A pick-up needs a free line (whatever line_of_sight says): at the first moment of the
# chord through the c ball from which the line is free. A fence of 81 thin walls (2.2 m x
# 5 cm, alternately turned, 3 m apart) through a cluster, c = 1.5 m, r_d = 2 m: thin walls
# hide rewards close to the flight and approach lines, which are picked up inside the c
# ball as the line clears past a wall's end.
"$PY" - > "$TMP/fence.yaml" <<'EOF'
print("""name: fence
seed: 1
dimensions: 2
arena: {min: [-15, -15], max: [15, 15], boundary: reflect}
start: [-14, -14]
rewards:
  clusters:
    - {center: [0, 0], radius: 10, count: 150}
    - {center: [9, -9], radius: 3, count: 30}
obstacles:""")
for i in range(-4, 5):
    for j in range(-4, 5):
        yaw = 0 if (i + j) % 2 == 0 else 90
        print(f"  - {{box: {{center: [{3.0 * i}, {3.0 * j}], size: [2.2, 0.05], yaw_deg: {yaw}}}}}")
print("""search: {policy: levy, mu: 1.8, detection_radius: 2, collect_radius: 1.5, collect: path, foraging: destructive,
         speed: 1.0}
agent: {type: kinematic}
stop: {max_time: 2000, when: all_collected}""")
EOF
# Pockets: eight clusters of two rewards tucked 0.3 m behind the ends of four thin walls
# around a large cluster (r_d = 3 m, c = 1.5 m): a pocket hidden from every look is picked
# up on an approach past the wall's end, and its cluster is registered at that collection.
cat > "$TMP/pockets.yaml" <<'YAML'
name: pockets
seed: 1
dimensions: 2
arena: {min: [-15, -15], max: [15, 15], boundary: reflect}
start: [-12, -12]
rewards:
  clusters:
    - {center: [0, 0], radius: 7, count: 160}
    - {center: [-2.3, 2.6], radius: 0.15, count: 2}
    - {center: [2.3, -2.6], radius: 0.15, count: 2}
    - {center: [2.6, 2.3], radius: 0.15, count: 2}
    - {center: [-2.6, -2.3], radius: 0.15, count: 2}
    - {center: [-1.7, -2.6], radius: 0.15, count: 2}
    - {center: [1.7, 2.6], radius: 0.15, count: 2}
    - {center: [2.6, -1.7], radius: 0.15, count: 2}
    - {center: [-2.6, 1.7], radius: 0.15, count: 2}
obstacles:
  - {box: {center: [-2, 0], size: [0.05, 6]}}
  - {box: {center: [2, 0], size: [0.05, 6]}}
  - {box: {center: [0, 2], size: [6, 0.05]}}
  - {box: {center: [0, -2], size: [6, 0.05]}}
search: {policy: levy, mu: 1.8, detection_radius: 3, collect_radius: 1.5, collect: path, foraging: destructive,
         speed: 1.0}
agent: {type: kinematic}
stop: {max_time: 2000, when: all_collected}
YAML
PKU=(urban_blocks.yaml --set search.collect=path --set search.collect_radius=3 --set stop.max_time=3000)
PKF=(forest.yaml --set search.collect=path --set search.collect_radius=1.5 --set stop.max_time=2000)
run pk_urban_s1              "${PKU[@]}" --seed 1
run pk_urban_reflect_s2      "${PKU[@]}" --set arena.boundary=reflect --seed 2
run pk_urban_nl_s3           "${PKU[@]}" "${NL[@]}" --seed 3
run pk_forest_s1             "${PKF[@]}" --seed 1
run pk_forest_nl_reflect_s2  "${PKF[@]}" "${NL[@]}" --set arena.boundary=reflect --seed 2
run pk_3d_s1                 "$TMP/obstacles_3d.yaml" --set search.collect=path --set search.collect_radius=1.5 \
    --set stop.max_time=1000 --seed 1
run pk_ridges_s2             "$TMP/ridges.yaml" --set search.collect=path --set search.collect_radius=3 \
    --set search.detection_radius=6 --seed 2
run pk_fence_s1              "$TMP/fence.yaml" --seed 1
run pk_fence_nl_s2           "$TMP/fence.yaml" "${NL[@]}" --seed 2
run pk_fence_truncate_s3     "$TMP/fence.yaml" --set arena.boundary=truncate --seed 3
run pk_fence_c_eq_rd_s4      "$TMP/fence.yaml" --set search.collect_radius=2 --seed 4
run pk_pockets_s3            "$TMP/pockets.yaml" --seed 3
run pk_pockets_s4            "$TMP/pockets.yaml" --seed 4
run pk_pockets_nl_s1         "$TMP/pockets.yaml" "${NL[@]}" --seed 1
GEN=$(date +%s.%N)

# --- Audit every real folder (two processes: the test may use 2 cores) ---------------
mapfile -t FOLDERS < "$TMP/list"
# alternate folders between the two processes (the obstacle runs, listed last, are
# the slowest to audit)
F1=() F2=()
for i in "${!FOLDERS[@]}"; do
    if (( i % 2 == 0 )); then F1+=("${FOLDERS[$i]}"); else F2+=("${FOLDERS[$i]}"); fi
done
set +e
"$PY" "$AUDIT" "${F1[@]}" > "$TMP/audit1.txt" 2>&1 &
p1=$!
"$PY" "$AUDIT" "${F2[@]}" > "$TMP/audit2.txt" 2>&1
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
# obstacle bases: the town (truncate, reflect, arrival), its sparse field with r_d = 20
# m (rewards coming into sight inside their balls), the 3D world
"$BIN" run "$W/urban_blocks.yaml" --set stop.max_time=1500 --seed 1 --out "$FAULTS/base_ob_urban" --force -q
"$BIN" run "$W/urban_blocks.yaml" --set stop.max_time=1500 --set arena.boundary=reflect --seed 2 \
    --out "$FAULTS/base_ob_reflect" --force -q
"$BIN" run "$W/urban_blocks.yaml" --set stop.max_time=600 --set search.collect=arrival \
    --set search.collect_radius=1.5 --set 'start=[-96,30]' --seed 3 --out "$FAULTS/base_ob_arrival" --force -q
"$BIN" run "$W/${UBP[0]}" "${UBP[@]:1}" --set stop.max_time=2000 --seed 2 --out "$FAULTS/base_ob_urbanp" --force -q
"$BIN" run "$TMP/obstacles_3d.yaml" --set stop.max_time=800 --seed 1 --out "$FAULTS/base_ob_3d" --force -q
# terrain bases: copies of audited terrain runs (the hills in truncate, reflect and NDF,
# the latter leaving rewards untouched; the low ridges, rewards coming into sight over a
# ridge)
for b in hills:te_hills_s1 reflect:te_hills_reflect_s2 ndf:te_hills_ndf_s3 ridges:te_ridges_low_s3; do
    cp -r "$RUNS/${b#*:}" "$FAULTS/base_te_${b%%:*}"
done
# line of sight off bases: copies of audited runs (the walled world, the town's sparse
# field with r_d = 20 m, the walled world started by the courtyard)
for b in wall:nl_wall_s1 urbanp:nl_urbanp_s2 court:nl_wall_court_s5; do
    cp -r "$RUNS/${b#*:}" "$FAULTS/base_nl_${b%%:*}"
done
# pick-up bases: copies of audited path runs (the fence, pick-ups inside the c ball; the
# town, pick-ups on the ball's surface; the pockets, clusters registered at looks and at
# a collection)
for b in fence:pk_fence_s1 urban:pk_urban_s1 pockets:pk_pockets_s3; do
    cp -r "$RUNS/${b#*:}" "$FAULTS/base_pk_${b%%:*}"
done
cat > "$TMP/inject.py" <<'EOF'
"""Fault injectors for audit_test.sh: python3 inject.py FOLDER 'call(d)'."""
import csv, json, math, os, sys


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


def reward_on_forage_segment(d, k=3):
    """Move one never-touched reward onto the midpoint of a Mode A segment longer than
    k r_d (k = 3: the flight enters its ball from outside)."""
    with open(os.path.join(d, "summary.json")) as fh:
        s = json.load(fh)
    r_d, v = s["world"]["search"]["detection_radius"], s["world"]["search"]["speed"]
    tr = rd(d, "trajectory.csv")
    segs = [i for i in range(2, len(tr)) if tr[i][4] == "forage"
            and (float(tr[i][0]) - float(tr[i - 1][0])) * v > k * r_d]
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


# --- obstacles (model 2a) -------------------------------------------------------------

def _world(d):
    with open(os.path.join(d, "summary.json")) as fh:
        return json.load(fh)["world"]


def _pt(row, i0):
    return [float(v) for v in row[i0:i0 + 3]]


def reward_into_obstacle(d, kind):
    """Move one never-touched reward to the centre of an obstacle of `kind` (box or
    cylinder; a 3D cylinder's centre at mid-height)."""
    w = _world(d)
    D = w["dimensions"]
    o = middle([o[kind] for o in w["obstacles"] if kind in o])
    if kind == "box":
        c = list(o["center"][:D])
    else:
        c = list(o["center"][:2]) + ([o.get("base", 0.0) + 0.5 * o["height"]] if D == 3 else [])
    c += [0.0] * (3 - len(c))
    rw, al = alive(d)
    r = middle(al)
    rw[r][2:5] = [repr(v) for v in c]
    wr(d, "rewards.csv", rw)


def _inside_ball_detects(d):
    """detect events of a reward strictly inside its r_d ball (it came into sight
    there): (event row, reward, position, incoming unit direction, a distance dl back
    along the incoming segment over which the reward was within r_d and not yet seen)."""
    r_d = _world(d)["search"]["detection_radius"]
    ev, tr, rw = rd(d, "events.csv"), rd(d, "trajectory.csv"), rd(d, "rewards.csv")
    out = []
    for i in range(1, len(ev)):
        if ev[i][1] != "detect":
            continue
        r = int(ev[i][2])
        q, x = _pt(rw[r + 1], 2), _pt(ev[i], 4)
        if math.dist(q, x) > r_d - 1e-3:
            continue
        js = [j for j in range(1, len(tr)) if tr[j][0] == ev[i][0] and tr[j][1:4] == ev[i][4:7]]
        if not js:
            continue
        k = js[0] - 1
        while k >= 1 and tr[k][1:4] == ev[i][4:7]:
            k -= 1
        if k < 1:
            continue
        p0 = _pt(tr[k], 1)
        L = math.dist(p0, x)
        u = [(x[m] - p0[m]) / L for m in range(3)]
        wv = [q[m] - p0[m] for m in range(3)]
        along = sum(wv[m] * u[m] for m in range(3))
        half = math.sqrt(max(r_d * r_d - sum(v * v for v in wv) + along * along, 0.0))
        u_in = max(0.0, along - half)
        out.append((i, r, x, u, min(0.2, 0.5 * (L - u_in))))
    return out


def detect_back_into_shadow(d):
    """Move one detect that happened inside the reward's ball (the moment it came into
    sight), with its Mode B events and its path vertex, back along the flight to where
    the reward was still hidden."""
    i, r, x, u, dl = middle(_inside_ball_detects(d))
    ev, tr = rd(d, "events.csv"), rd(d, "trajectory.csv")
    t, key = ev[i][0], list(ev[i][4:7])
    new = [repr(x[m] - dl * u[m]) for m in range(3)]
    for row in ev[1:]:
        if row[0] == t and row[4:7] == key:
            row[4:7] = new
    for row in tr[1:]:
        if row[0] == t and row[1:4] == key:
            row[1:4] = new
    wr(d, "events.csv", ev)
    wr(d, "trajectory.csv", tr)


def _run2d(o, a, b):
    """Length of 2D segment a->b inside obstacle o ({box: ...} or {cylinder: ...})."""
    if "box" in o:
        bx = o["box"]
        t = math.radians(bx.get("yaw_deg", 0.0))
        cs, sn = math.cos(t), math.sin(t)
        rel = [a[0] - bx["center"][0], a[1] - bx["center"][1]]
        dv = [b[0] - a[0], b[1] - a[1]]
        al = [cs * rel[0] + sn * rel[1], -sn * rel[0] + cs * rel[1]]
        dl = [cs * dv[0] + sn * dv[1], -sn * dv[0] + cs * dv[1]]
        lo, hi = 0.0, 1.0
        for k in (0, 1):
            h = 0.5 * bx["size"][k]
            if dl[k] == 0:
                if abs(al[k]) > h:
                    return 0.0
                continue
            s1, s2 = sorted(((-h - al[k]) / dl[k], (h - al[k]) / dl[k]))
            lo, hi = max(lo, s1), min(hi, s2)
    else:
        cy = o["cylinder"]
        rel = [a[0] - cy["center"][0], a[1] - cy["center"][1]]
        dv = [b[0] - a[0], b[1] - a[1]]
        qa = dv[0] ** 2 + dv[1] ** 2
        qb = rel[0] * dv[0] + rel[1] * dv[1]
        qc = rel[0] ** 2 + rel[1] ** 2 - cy["radius"] ** 2
        disc = qb * qb - qa * qc
        if qa == 0 or disc < 0:
            return 0.0
        lo, hi = max(0.0, (-qb - math.sqrt(disc)) / qa), min(1.0, (-qb + math.sqrt(disc)) / qa)
    return max(hi - lo, 0.0) * math.dist(a[:2], b[:2])


def drop_hiding_obstacle(d):
    """Delete from summary.json's world the obstacles that hid the reward of one
    inside-ball detect just before it (2D): it was then in sight earlier."""
    i, r, x, u, dl = middle(_inside_ball_detects(d))
    q = _pt(rd(d, "rewards.csv")[r + 1], 2)
    X = [x[m] - dl * u[m] for m in range(3)]

    def f(s):
        obs = s["world"]["obstacles"]
        keep = [o for o in obs if _run2d(o, X, q) <= 1e-6]
        if len(keep) == len(obs):
            raise SystemExit("no hiding obstacle found")
        s["world"]["obstacles"] = keep
    _summary(d, f)


def vertex_into_obstacle(d):
    """Push the end vertex of one flight cut by an obstacle (truncate) 0.5 m further
    along its flight, into the obstacle."""
    v = _world(d)["search"]["speed"]
    fl, tr = rd(d, "flights.csv"), rd(d, "trajectory.csv")
    ends = [float(r[1]) + float(r[6]) / v for r in fl[1:] if r[7] == "obstacle" and float(r[6]) > 1.0]
    te = middle(ends)
    j = min(range(2, len(tr) - 1), key=lambda j: abs(float(tr[j][0]) - te))
    p0, p1 = _pt(tr[j - 1], 1), _pt(tr[j], 1)
    L = math.dist(p0, p1)
    tr[j][1:4] = [repr(p1[m] + 0.5 * (p1[m] - p0[m]) / L) for m in range(3)]
    wr(d, "trajectory.csv", tr)


def turn_after_reflection(d):
    """Turn the segment leaving one reflection on an obstacle (a forage vertex inside a
    flight, off the walls) by 2 degrees about z."""
    w = _world(d)
    lo, hi = w["arena"]["min"], w["arena"]["max"]
    starts = {r[1] for r in rd(d, "flights.csv")[1:]}
    tr = rd(d, "trajectory.csv")
    cands = []
    for j in range(2, len(tr) - 1):
        if not all(tr[k][4] == "forage" for k in (j - 1, j, j + 1)):
            continue
        if not float(tr[j - 1][0]) < float(tr[j][0]) < float(tr[j + 1][0]) or tr[j][0] in starts:
            continue
        p = _pt(tr[j], 1)
        if any(abs(p[k] - lo[k]) < 1e-6 or abs(p[k] - hi[k]) < 1e-6 for k in range(2)):
            continue
        cands.append(j)
    j = middle(cands)
    p, q = _pt(tr[j], 1), _pt(tr[j + 1], 1)
    a = math.radians(2.0)
    dx, dy = q[0] - p[0], q[1] - p[1]
    tr[j + 1][1] = repr(p[0] + math.cos(a) * dx - math.sin(a) * dy)
    tr[j + 1][2] = repr(p[1] + math.sin(a) * dx + math.cos(a) * dy)
    wr(d, "trajectory.csv", tr)


def relabel_end(d, old, new):
    """Change one flights.csv end from `old` to `new`."""
    fl = rd(d, "flights.csv")
    i = middle([i for i in range(1, len(fl)) if fl[i][7] == old])
    fl[i][7] = new
    wr(d, "flights.csv", fl)


def _add_cylinder(d, c, radius):
    _summary(d, lambda s: s["world"]["obstacles"].append(
        {"cylinder": {"center": [c[0], c[1]], "radius": radius, "height": 1.0}}))


def _block_one_approach(d, take, ends):
    """Put a small cylinder (2D) across the middle one of the approaches longer than 2 m
    that take(ev, i) accepts, from the approach to its reward's first later event of a
    kind in `ends`."""
    ev = rd(d, "events.csv")
    cands = []
    for i in range(1, len(ev)):
        if ev[i][1] != "approach" or not take(ev, i):
            continue
        for j in range(i + 1, len(ev)):
            if ev[j][1] in ends and ev[j][2] == ev[i][2]:
                s, e = _pt(ev[i], 4), _pt(ev[j], 4)
                if math.dist(s, e) > 2.0:
                    cands.append((s, e))
                break
    s, e = middle(cands)
    _add_cylinder(d, [(s[k] + e[k]) / 2 for k in range(2)], 0.1 * math.dist(s, e))


def block_approach(d):
    """Put a small cylinder (2D) on the line of sight of one approach longer than 2 m."""
    _block_one_approach(d, lambda ev, i: True, ("collect",))


def hide_arrival_collect(d):
    """Put a small cylinder (2D) between one arrival point and a reward collected there
    that is not the approach's target (collect: arrival)."""
    ev, rw = rd(d, "events.csv"), rd(d, "rewards.csv")
    cands, target, t_arr = [], None, None
    for i in range(1, len(ev)):
        if ev[i][1] == "approach":
            target, t_arr = ev[i][2], None
            for j in range(i + 1, len(ev)):
                if ev[j][1] == "collect" and ev[j][2] == target:
                    t_arr = ev[j][0]
                    break
        elif ev[i][1] == "collect" and ev[i][2] != target and ev[i][0] == t_arr:
            e, q = _pt(ev[i], 4), _pt(rw[int(ev[i][2]) + 1], 2)
            if math.dist(e, q) > 0.4:
                cands.append((e, q))
    e, q = middle(cands)
    _add_cylinder(d, [(e[k] + q[k]) / 2 for k in range(2)], 0.2 * math.dist(e, q))


# --- terrain (model 2a, Terrain) --------------------------------------------------------

def _terrain(d):
    """(x0, y0, cell, heights) of the world's terrain (the last obstacle)."""
    t = _world(d)["obstacles"][-1]["terrain"]
    return t["origin"][0], t["origin"][1], t["cell"], t["heights"]


def _ground(d, x, y):
    """Ground height at (x, y) (None off the footprint) and the cell's local (u, v): the
    triangles (i, j), (i+1, j), (i+1, j+1) (v <= u) and (i, j), (i+1, j+1), (i, j+1)."""
    x0, y0, c, H = _terrain(d)
    X, Y = (x - x0) / c, (y - y0) / c
    nx, ny = len(H[0]), len(H)
    if not (0 <= X <= nx - 1 and 0 <= Y <= ny - 1):
        return None, None
    i, j = min(int(X), nx - 2), min(int(Y), ny - 2)
    u, v = X - i, Y - j
    h00, h10, h01, h11 = H[j][i], H[j][i + 1], H[j + 1][i], H[j + 1][i + 1]
    if v <= u:
        h = h00 + (h10 - h00) * u + (h11 - h10) * v
    else:
        h = h00 + (h11 - h01) * u + (h01 - h00) * v
    return h, (u, v)


def _under_ground(d, a, b, n=4000):
    """Sampled points of segment a -> b below the ground: [(x, y) ...]."""
    out = []
    for s in range(1, n):
        p = [a[m] + s / n * (b[m] - a[m]) for m in range(3)]
        h, _ = _ground(d, p[0], p[1])
        if h is not None and p[2] < h - 1e-6:
            out.append(p)
    return out


def vertex_under_ground(d, depth=0.5):
    """Move one interior forage vertex (not an event point) `depth` m straight below the
    ground, where that stays above the arena's floor."""
    zmin = _world(d)["arena"]["min"][2]
    tr = rd(d, "trajectory.csv")
    evp = {tuple(r[4:7]) for r in rd(d, "events.csv")[1:]}
    cands = []
    for j in range(2, len(tr) - 1):
        if tr[j][4] != "forage" or tuple(tr[j][1:4]) in evp:
            continue
        h, _ = _ground(d, float(tr[j][1]), float(tr[j][2]))
        if h is not None and h - depth > zmin + 0.01:
            cands.append((j, h))
    j, h = middle(cands)
    tr[j][3] = repr(h - depth)
    wr(d, "trajectory.csv", tr)


def reward_under_ground(d, depth=0.5):
    """Move one never-touched reward `depth` m straight below the ground."""
    zmin = _world(d)["arena"]["min"][2]
    rw, al = alive(d)
    cands = []
    for r in al:
        h, _ = _ground(d, float(rw[r][2]), float(rw[r][3]))
        if h is not None and h - depth > zmin + 0.01:
            cands.append((r, h))
    r, h = middle(cands)
    rw[r][4] = repr(h - depth)
    wr(d, "rewards.csv", rw)


def _terrain_shadow_detects(d):
    """_inside_ball_detects whose reward the terrain hid just before: (event row, reward,
    position, direction, dl, the hidden point X, the sampled points under the ground)."""
    out = []
    rw = rd(d, "rewards.csv")
    for (i, r, x, u, dl) in _inside_ball_detects(d):
        X = [x[m] - dl * u[m] for m in range(3)]
        q = _pt(rw[r + 1], 2)
        under = _under_ground(d, X, q)
        if under:
            out.append((i, r, x, u, dl, X, under))
    return out


def detect_behind_hill(d):
    """Move one detect that came into sight over the terrain (inside the reward's ball),
    with its Mode B events and its path vertex, back along the flight to where the
    terrain still hid the reward."""
    i, r, x, u, dl, X, under = middle(_terrain_shadow_detects(d))
    ev, tr = rd(d, "events.csv"), rd(d, "trajectory.csv")
    t, key = ev[i][0], list(ev[i][4:7])
    new = [repr(v) for v in X]
    for row in ev[1:]:
        if row[0] == t and row[4:7] == key:
            row[4:7] = new
    for row in tr[1:]:
        if row[0] == t and row[1:4] == key:
            row[1:4] = new
    wr(d, "events.csv", ev)
    wr(d, "trajectory.csv", tr)


def flatten_hiding_cells(d):
    """Lower to the grid's lowest height every grid point of the cells whose ground hid
    the reward of one in-ball detect just before it: it was then in sight earlier."""
    i, r, x, u, dl, X, under = middle(_terrain_shadow_detects(d))
    x0, y0, c, H = _terrain(d)
    low = min(min(row) for row in H)

    def f(s):
        Hs = s["world"]["obstacles"][-1]["terrain"]["heights"]
        for p in under:
            ci = min(int((p[0] - x0) / c), len(H[0]) - 2)
            cj = min(int((p[1] - y0) / c), len(H) - 2)
            for a, b in ((0, 0), (1, 0), (0, 1), (1, 1)):
                Hs[cj + b][ci + a] = low
    _summary(d, f)


def end_off_ground(d, back=0.05):
    """Pull the end vertex of one flight that ended on the ground (end obstacle) `back` m
    back along its flight, off the surface."""
    v = _world(d)["search"]["speed"]
    fl, tr = rd(d, "flights.csv"), rd(d, "trajectory.csv")
    ends = [float(r[1]) + float(r[6]) / v for r in fl[1:] if r[7] == "obstacle" and float(r[6]) > 1.0]
    te = middle(ends)
    j = min(range(2, len(tr)), key=lambda j: abs(float(tr[j][0]) - te))
    p0, p1 = _pt(tr[j - 1], 1), _pt(tr[j], 1)
    L = math.dist(p0, p1)
    tr[j][1:4] = [repr(p1[m] - back * (p1[m] - p0[m]) / L) for m in range(3)]
    wr(d, "trajectory.csv", tr)


def turn_after_ground_reflection(d):
    """Turn the segment leaving one reflection on the ground (a forage vertex inside a
    flight on a top face, 0.01 cell away from the cell's edges and diagonal) by 2
    degrees about z."""
    starts = {r[1] for r in rd(d, "flights.csv")[1:]}
    tr = rd(d, "trajectory.csv")
    cands = []
    for j in range(2, len(tr) - 1):
        if not all(tr[k][4] == "forage" for k in (j - 1, j, j + 1)):
            continue
        if not float(tr[j - 1][0]) < float(tr[j][0]) < float(tr[j + 1][0]) or tr[j][0] in starts:
            continue
        p = _pt(tr[j], 1)
        h, uv = _ground(d, p[0], p[1])
        if h is None or abs(p[2] - h) > 1e-6:
            continue
        uu, vv = uv
        if min(uu, vv, 1 - uu, 1 - vv, abs(uu - vv)) < 0.01:
            continue
        cands.append(j)
    j = middle(cands)
    p, q = _pt(tr[j], 1), _pt(tr[j + 1], 1)
    a = math.radians(2.0)
    dx, dy = q[0] - p[0], q[1] - p[1]
    tr[j + 1][1] = repr(p[0] + math.cos(a) * dx - math.sin(a) * dy)
    tr[j + 1][2] = repr(p[1] + math.sin(a) * dx + math.cos(a) * dy)
    wr(d, "trajectory.csv", tr)


def raise_under_approach(d):
    """Raise the four grid points of the cell under the midpoint of one approach longer
    than 2 m to 1 m above the approach there: its line of sight runs through the ground."""
    x0, y0, c, H = _terrain(d)
    ev = rd(d, "events.csv")
    cands = []
    for i in range(1, len(ev)):
        if ev[i][1] != "approach":
            continue
        for j in range(i + 1, len(ev)):
            if ev[j][1] in ("collect", "visit") and ev[j][2] == ev[i][2]:
                s, e = _pt(ev[i], 4), _pt(ev[j], 4)
                m = [(s[k] + e[k]) / 2 for k in range(3)]
                if math.dist(s, e) > 2.0 and _ground(d, m[0], m[1])[0] is not None:
                    cands.append(m)
                break
    m = middle(cands)
    ci = min(int((m[0] - x0) / c), len(H[0]) - 2)
    cj = min(int((m[1] - y0) / c), len(H) - 2)

    def f(s):
        Hs = s["world"]["obstacles"][-1]["terrain"]["heights"]
        for a, b in ((0, 0), (1, 0), (0, 1), (1, 1)):
            Hs[cj + b][ci + a] = m[2] + 1.0
    _summary(d, f)


# --- line of sight off (model 2a, "Without line of sight"): passed-by rewards ----------

def _inside2d(w, q):
    """Is 2D point q inside (or on) an obstacle of world w?"""
    for o in w["obstacles"]:
        if "box" in o:
            bx = o["box"]
            t = math.radians(bx.get("yaw_deg", 0.0))
            rx, ry = q[0] - bx["center"][0], q[1] - bx["center"][1]
            lx, ly = math.cos(t) * rx + math.sin(t) * ry, -math.sin(t) * rx + math.cos(t) * ry
            if abs(lx) <= 0.5 * bx["size"][0] and abs(ly) <= 0.5 * bx["size"][1]:
                return True
        elif "cylinder" in o:
            cy = o["cylinder"]
            if math.dist(q[:2], cy["center"][:2]) <= cy["radius"]:
                return True
    return False


def _blocked2d(w, a, b):
    """Longest run of 2D segment a -> b through one obstacle of world w (obstacles whose
    bounding circle misses the segment are skipped)."""
    if "_circles" not in w:
        w["_circles"] = []
        for o in w["obstacles"]:
            if "box" in o:
                c, R = o["box"]["center"], 0.5 * math.hypot(*o["box"]["size"][:2])
            else:
                c, R = o["cylinder"]["center"], o["cylinder"]["radius"]
            w["_circles"].append((o, c[0], c[1], R))
    ux, uy = b[0] - a[0], b[1] - a[1]
    uu = ux * ux + uy * uy
    best = 0.0
    for (o, cx, cy, R) in w["_circles"]:
        s = 0.0 if uu == 0 else min(1.0, max(0.0, ((cx - a[0]) * ux + (cy - a[1]) * uy) / uu))
        if math.hypot(a[0] + s * ux - cx, a[1] + s * uy - cy) <= R:
            best = max(best, _run2d(o, a, b))
    return best


def _pass_detects(d, min_run=0.0):
    """Detects whose reward's straight line from the detection point is blocked (longer
    than min_run m through an obstacle), followed by mode_collect and mode_forage at the
    detection point: (row of the detect, row of its mode_forage, reward, position)."""
    w = _world(d)
    ev, rw = rd(d, "events.csv"), rd(d, "rewards.csv")
    out = []
    for i in range(1, len(ev)):
        if ev[i][1] != "detect":
            continue
        j = i + 1
        while j < len(ev) and ev[j][1] in ("cluster_found", "mode_collect"):
            j += 1
        if j >= len(ev) or ev[j][1] != "mode_forage" or ev[j][0] != ev[i][0]:
            continue
        r = int(ev[i][2])
        x, q = _pt(ev[i], 4), _pt(rw[r + 1], 2)
        if _blocked2d(w, x, q) > min_run:
            out.append((i, j, r, x))
    return out


def redetect_passed(d):
    """Right after one pass-by detection (detect, mode_collect, mode_forage at the
    detection point), detect the same reward again at once, on a zero-length flight of
    its own: what a searcher without the pass-by rule would do."""
    i, j, r, x = middle(_pass_detects(d, 1e-3))
    ev, fl = rd(d, "events.csv"), rd(d, "flights.csv")
    t = ev[i][0]
    again = [list(ev[k]) for k in range(i, j + 1) if ev[k][1] != "cluster_found"]
    wr(d, "events.csv", ev[:j + 1] + again + ev[j + 1:])
    # the zero-length flight, before the flight that starts at the detection
    f = min(k for k in range(1, len(fl)) if float(fl[k][1]) >= float(t))
    row = list(fl[f])
    row[5], row[6], row[7] = row[5], "0", "detection"
    for k in range(f, len(fl)):
        fl[k][0] = str(int(fl[k][0]) + 1)
    wr(d, "flights.csv", fl[:f] + [row] + fl[f:])
    _summary(d, lambda s: s.__setitem__("flights", s["flights"] + 1))


def detect_passed_inside_ball(d, dl=0.05):
    """Move the reward of one pass-by detection (its line blocked by more than 0.3 m)
    dl m straight towards the detection point: the detection is no longer on its r_d
    ball and the flight entered the ball before it (obstacles ignored: open space)."""
    w = _world(d)
    rw = rd(d, "rewards.csv")
    cands = []
    for (i, j, r, x) in _pass_detects(d, 0.3):
        q = _pt(rw[r + 1], 2)
        L = math.dist(q, x)
        n = [q[m] + dl * (x[m] - q[m]) / L for m in range(3)]
        if not _inside2d(w, n) and _blocked2d(w, x, n) > 0.3:
            cands.append((r, n))
    r, n = middle(cands)
    rw[r + 1][2:5] = [repr(v) for v in n]
    wr(d, "rewards.csv", rw)


def approach_passed(d, delta=0.2):
    """Move one never-touched reward delta m from a Mode B look-again point x2 (an
    approach's start), where an earlier look-again point s1 of the same Mode B chain
    has it within r_d - 0.5 m behind an obstacle (its line blocked by 0.01 m or more)
    and the path between them stays within r_d - 0.2 m of it: it is passed by at s1
    and not released at x2. Then insert at x2, before the approach there, an approach
    and a collect of it (within c: the searcher does not move): a passed-by reward
    approached again from inside its ball."""
    import bisect
    w = _world(d)
    r_d, c = w["search"]["detection_radius"], w["search"]["collect_radius"]
    ev, tr = rd(d, "events.csv"), rd(d, "trajectory.csv")
    T = [float(r[0]) for r in tr[1:]]
    P = [_pt(r, 1) for r in tr[1:]]
    dirs = [(math.cos(2 * math.pi * k / 16), math.sin(2 * math.pi * k / 16), 0.0) for k in range(16)]
    cands = []
    chain = []                       # look-again approaches of the current Mode B chain
    for i in range(1, len(ev)):
        k = ev[i][1]
        if k in ("mode_forage", "end"):
            chain = []
        elif k == "approach":
            x2 = _pt(ev[i], 4)
            found = None
            for (i1, s1) in chain[-10:]:
                L = math.dist(s1, x2)
                if L < 0.5 or L > r_d - 1.0 or _blocked2d(w, s1, x2) < 0.05:
                    continue
                t1, t2 = float(ev[i1][0]), float(ev[i][0])
                path = P[bisect.bisect_left(T, t1):bisect.bisect_right(T, t2)]
                for u in dirs:
                    q = [x2[m] + delta * u[m] for m in range(3)]
                    if (delta >= c or math.dist(s1, q) > r_d - 0.5 or _blocked2d(w, s1, q) < 0.01
                            or _inside2d(w, q) or _blocked2d(w, x2, q) > 0):
                        continue
                    if all(math.dist(p, q) < r_d - 0.2 for p in path):
                        found = q
                        break
                if found:
                    break
            if found:
                cands.append((i, found))
            if ev[i - 1][1] != "mode_collect" or ev[i - 1][0] == "0":
                chain.append((i, x2))
    i, q = middle(cands)
    rw, al = alive(d)
    r = middle(al)
    rw[r][2:5] = [repr(v) for v in q]
    rw[r][5] = ev[i][0]
    wr(d, "rewards.csv", rw)
    cl = rw[r][1]
    ins = [[ev[i][0], "approach", str(r - 1), cl] + ev[i][4:],
           [ev[i][0], "collect", str(r - 1), cl] + ev[i][4:]]
    wr(d, "events.csv", ev[:i] + ins + ev[i:])

    def f(s):
        s["rewards_collected"] += 1
        s["visits"] += 1
        s["efficiency"] = s["visits"] / s["distance"]
        if cl != "":
            s["clusters"][int(cl)]["collected"] += 1
    _summary(d, f)


def block_approach_nolos(d):
    """Put a small cylinder (2D) on the straight line of one approach longer than 2 m
    that starts at a look-again point (not right after a detect)."""
    _block_one_approach(d, lambda ev, i: i >= 2 and ev[i - 1][1] == "collect", ("collect", "visit"))


def unblock_passed(d):
    """Delete from summary.json's world the obstacles that block the straight line of
    one pass-by detection (2D): its reward is then free there and must be approached."""
    i, j, r, x = middle(_pass_detects(d, 1e-3))
    q = _pt(rd(d, "rewards.csv")[r + 1], 2)

    def f(s):
        obs = s["world"]["obstacles"]
        keep = [o for o in obs if _run2d(o, x, q) <= 1e-6]
        if len(keep) == len(obs):
            raise SystemExit("no blocking obstacle found")
        s["world"]["obstacles"] = keep
    _summary(d, f)

def unregister_at_start(d):
    """Move a cluster_found written at t = 0 (its rewards within r_d of the start all
    behind a wall: no Mode B, the start is a look) to the cluster's first detect, and
    summary.json's first detection with it: the start then does not register it."""
    ev = rd(d, "events.csv")
    i = middle([i for i in range(1, len(ev)) if ev[i][1] == "cluster_found" and float(ev[i][0]) == 0.0])
    cl = ev[i][3]
    row = ev.pop(i)
    j = min(j for j in range(1, len(ev)) if ev[j][1] == "detect" and ev[j][3] == cl)
    row = [ev[j][0], "cluster_found", ev[j][2], cl] + ev[j][4:]
    ev.insert(j + 1, row)
    wr(d, "events.csv", ev)
    v = _world(d)["search"]["speed"]

    def f(s):
        c = s["clusters"][int(cl)]
        c["first_detection_time"] = float(row[0])
        c["first_detection_distance"] = float(row[0]) * v
        fd = [(x["first_detection_time"], k) for k, x in enumerate(s["clusters"])
              if x["first_detection_time"] is not None]
        s["arrival_order"] = [k for _, k in sorted(fd)]
    _summary(d, f)


# --- collect: path among obstacles (model 2a, "Pick-ups on the way") -------------------

def _seg_at(tr, t, x):
    """The trajectory segment (rows j - 1 -> j, positive duration) holding time t and
    point x: (j, its start, its end, unit direction), or None."""
    for j in range(2, len(tr)):
        t0, t1 = float(tr[j - 1][0]), float(tr[j][0])
        if t0 <= float(t) <= t1 and t1 > t0:
            p0, p1 = _pt(tr[j - 1], 1), _pt(tr[j], 1)
            L = math.dist(p0, p1)
            if L > 0 and math.dist(p0, x) + math.dist(x, p1) <= L + 1e-9:
                return j, p0, p1, [(p1[m] - p0[m]) / L for m in range(3)]
    return None


def _pickups(d, where):
    """Collects on the way (not the target of their approach), alone at their time:
    where = "inside" (inside the c ball by 0.05 m or more: the line cleared there) or
    "entry" (on the ball: picked up where the path entered it). (event row, reward,
    position, reward position, segment (j, p0, p1, u))."""
    c = _world(d)["search"]["collect_radius"]
    ev, rw, tr = rd(d, "events.csv"), rd(d, "rewards.csv"), rd(d, "trajectory.csv")
    out, target = [], None
    for i in range(1, len(ev) - 1):
        if ev[i][1] == "approach":
            target = ev[i][2]
        elif ev[i][1] == "mode_forage":
            target = None
        if ev[i][1] != "collect" or ev[i][2] == target or ev[i][0] in (ev[i - 1][0], ev[i + 1][0]):
            continue
        x, q = _pt(ev[i], 4), _pt(rw[int(ev[i][2]) + 1], 2)
        dq = math.dist(x, q)
        if (where == "inside" and dq < c - 0.05) or (where == "entry" and abs(dq - c) < 1e-6 and dq > 1.0):
            s = _seg_at(tr, ev[i][0], x)
            if s:
                out.append((i, int(ev[i][2]), x, q, s))
    return out


def _move_collect(d, i, t, y):
    ev, rw = rd(d, "events.csv"), rd(d, "rewards.csv")
    ev[i][0], ev[i][4:7] = repr(t), [repr(v) for v in y]
    rw[int(ev[i][2]) + 1][5] = repr(t)
    wr(d, "events.csv", ev)
    wr(d, "rewards.csv", rw)


def pk_collect_early(d):
    """Move one pick-up made inside the c ball (its line cleared there) back along its
    segment by 0.02 to 0.1 m, to where the line to the reward still runs 1 mm or more
    through an obstacle (2D), with its time and the reward's collected_time."""
    w = _world(d)
    c, v = w["search"]["collect_radius"], w["search"]["speed"]
    ev = rd(d, "events.csv")
    cands = []
    for (i, r, x, q, (j, p0, p1, u)) in _pickups(d, "inside"):
        for dl in (0.02, 0.05, 0.1):
            y = [x[m] - dl * u[m] for m in range(3)]
            t = float(ev[i][0]) - dl / v
            if (dl < math.dist(p0, x) and t > float(ev[i - 1][0]) and math.dist(y, q) < c
                    and _blocked2d(w, y, q) > 1e-3):
                cands.append((i, t, y))
                break
    _move_collect(d, *middle(cands))


def pk_collect_late(d, dl=0.05):
    """Move one pick-up made where the path entered the c ball dl m further along its
    segment, where the reward is inside the ball and its line still free (2D)."""
    w = _world(d)
    c, v = w["search"]["collect_radius"], w["search"]["speed"]
    ev = rd(d, "events.csv")
    cands = []
    for (i, r, x, q, (j, p0, p1, u)) in _pickups(d, "entry"):
        y = [x[m] + dl * u[m] for m in range(3)]
        t = float(ev[i][0]) + dl / v
        if (dl < math.dist(x, p1) and t < float(ev[i + 1][0]) and math.dist(y, q) < c - 1e-3
                and _blocked2d(w, y, q) == 0.0):
            cands.append((i, t, y))
    _move_collect(d, *middle(cands))


def pk_drop_free(d):
    """Delete one pick-up made inside the c ball (the moment its line cleared), and
    the reward's collected_time: it stays alive with a free line within c."""
    i, r, x, q, s = middle(_pickups(d, "inside"))
    ev, rw = rd(d, "events.csv"), rd(d, "rewards.csv")
    rw[r + 1][5] = ""
    wr(d, "events.csv", ev[:i] + ev[i + 1:])
    wr(d, "rewards.csv", rw)


def pk_wall_at_collect(d):
    """Stand a thin wall (2 cm x 30 cm, 2D) across the line from one pick-up made on
    the c ball's surface to its reward, halfway, touching no trajectory segment: the
    pick-up is then through a wall."""
    w = _world(d)
    tr = rd(d, "trajectory.csv")
    P = [_pt(r, 1) for r in tr[1:]]
    cands = _pickups(d, "entry")
    order = sorted(range(len(cands)), key=lambda k: abs(k - len(cands) // 2))
    for k in order:
        i, r, x, q, s = cands[k]
        m = [(x[n] + q[n]) / 2 for n in range(2)] + [0.0]
        box = {"box": {"center": m[:2], "size": [0.02, 0.3],
                       "yaw_deg": math.degrees(math.atan2(q[1] - x[1], q[0] - x[0]))}}
        if _run2d(box, x, q) < 0.01:
            continue
        if any(_run2d(box, P[n], P[n + 1]) > 0 for n in range(len(P) - 1)
               if min(math.dist(P[n], m), math.dist(P[n + 1], m)) < 0.5 + math.dist(P[n], P[n + 1])):
            continue
        _summary(d, lambda s: s["world"]["obstacles"].append(box))
        return
    raise SystemExit("no pick-up with room for a wall")


def _first_detection(d, cl, t):
    v = _world(d)["search"]["speed"]

    def f(s):
        c = s["clusters"][int(cl)]
        c["first_detection_time"] = float(t)
        c["first_detection_distance"] = float(t) * v
        fd = [(x["first_detection_time"], k) for k, x in enumerate(s["clusters"])
              if x["first_detection_time"] is not None]
        s["arrival_order"] = [k for _, k in sorted(fd)]
    _summary(d, f)


def pk_unregister_at_look(d):
    """Move one cluster_found written at a Mode B look-again point (right after an
    arrival's collect, before the next approach or mode_forage, the cluster's rewards
    not yet touched) to the cluster's first detect, approach or collect, later: the
    look then does not register a cluster it has in sight. summary.json follows."""
    ev = rd(d, "events.csv")
    cands = []
    for i in range(2, len(ev) - 1):
        if not (ev[i][1] == "cluster_found" and ev[i - 1][1] == "collect" and ev[i + 1][1] in ("approach", "mode_forage")
                and ev[i - 1][0] == ev[i][0] == ev[i + 1][0] and ev[i + 1][3] != ev[i][3]):
            continue
        f = [j for j in range(i + 1, len(ev)) if ev[j][1] in ("detect", "approach", "collect") and ev[j][3] == ev[i][3]]
        if f and float(ev[f[0]][0]) > float(ev[i][0]) + 1e-3:
            cands.append((i, f[0]))
    i, j = middle(cands)
    row = [ev[j][0], "cluster_found", ev[i][2], ev[i][3]] + ev[j][4:]
    ev = ev[:i] + ev[i + 1:j] + [row] + ev[j:]
    wr(d, "events.csv", ev)
    _first_detection(d, row[3], row[0])


def pk_register_at_other(d):
    """Move one cluster_found written at a collection of the cluster's own reward (a
    reward hidden from every look, picked up on the way) to the previous pick-up, of a
    reward of another cluster, that is no look point. summary.json follows."""
    ev = rd(d, "events.csv")
    look = {r[0] for r in ev[1:] if r[1] in ("detect", "approach", "mode_forage", "mode_collect")}
    cands = []
    for i in range(1, len(ev) - 1):
        if ev[i][1] != "cluster_found" or ev[i][0] in look or ev[i + 1][1] != "collect" or ev[i + 1][3] != ev[i][3]:
            continue
        for j in range(i - 1, 0, -1):
            if ev[j][1] == "collect" and ev[j][3] != ev[i][3] and ev[j][0] not in look:
                cands.append((i, j))
                break
            if ev[j][1] in ("mode_collect", "mode_forage"):
                break
    i, j = middle(cands)
    row = [ev[j][0], "cluster_found", ev[i][2], ev[i][3]] + ev[j][4:]
    ev = ev[:j] + [row] + ev[j:i] + ev[i + 1:]
    wr(d, "events.csv", ev)
    _first_detection(d, row[3], row[0])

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
# obstacles (model 2a)
fault ob_reward_in_box    base_ob_urban   'reward_into_obstacle(d, "box")'      'lies inside obstacle'
fault ob_reward_in_cyl_3d base_ob_3d      'reward_into_obstacle(d, "cylinder")' 'lies inside obstacle'
fault ob_detect_in_shadow base_ob_urbanp  'detect_back_into_shadow(d)'          'hidden, the line of sight'
fault ob_drop_hider       base_ob_urbanp  'drop_hiding_obstacle(d)'             'in sight .* without a detection'
fault ob_on_segment       base_ob_urbanp  'reward_on_forage_segment(d, 0.5)'    'in sight .* without a detection'
fault ob_vertex_cut       base_ob_urban   'vertex_into_obstacle(d)'             'runs .* through obstacle'
fault ob_vertex_cut_3d    base_ob_3d      'vertex_into_obstacle(d)'             'runs .* through obstacle'
fault ob_mirror           base_ob_reflect 'turn_after_reflection(d)'            'after the reflection on obstacle'
fault ob_end_relabel      base_ob_urban   'relabel_end(d, "completed", "obstacle")' 'end=obstacle but'
fault ob_block_approach   base_ob_urban   'block_approach(d)'                   'approach target .* is hidden'
fault ob_hide_arrival     base_ob_arrival 'hide_arrival_collect(d)'             'not within c or hidden'
# terrain (model 2a, "Terrain"): the prisms named `terrain cell (i, j) a|b`
fault te_vertex_under     base_te_hills   'vertex_under_ground(d)'              'below the ground|through terrain cell'
fault te_reward_under     base_te_ndf     'reward_under_ground(d)'              'below the ground'
fault te_end_off_ground   base_te_hills   'end_off_ground(d)'                   'end=obstacle but it ends'
fault te_mirror           base_te_reflect 'turn_after_ground_reflection(d)'     'after the reflection on terrain cell'
fault te_behind_hill      base_te_ridges  'detect_behind_hill(d)'               'hidden, the line of sight runs .* terrain cell'
fault te_flatten_hider    base_te_ridges  'flatten_hiding_cells(d)'             'in sight .* without a detection'
fault te_raise_approach   base_te_hills   'raise_under_approach(d)'             'approach target .* is hidden'
# line of sight off (model 2a, "Without line of sight"): passed-by rewards
fault nl_redetect         base_nl_wall    'redetect_passed(d)'                  'detect of reward .* it was passed by'
fault nl_detect_in_ball   base_nl_wall    'detect_passed_inside_ball(d)'        '!= r_d = .* \(line of sight off'
fault nl_approach_passed  base_nl_urbanp  'approach_passed(d)'                  'approach of reward .* it was passed by'
fault nl_block_approach   base_nl_wall    'block_approach_nolos(d)'             'is blocked \(line of sight off\)'
fault nl_unblock_passed   base_nl_wall    'unblock_passed(d)'                   'is free, but Mode B does not approach it'
fault nl_unregistered     base_nl_court   'unregister_at_start(d)'              'not registered at the start'
# pick-ups on the way among obstacles (model 2a, collect: path): a free line, the first moment
fault pk_collect_early    base_pk_fence   'pk_collect_early(d)'                 'path: collect of reward .* runs .* through obstacle'
fault pk_collect_late     base_pk_fence   'pk_collect_late(d)'                  'free line: picked up there first'
fault pk_drop_free        base_pk_fence   'pk_drop_free(d)'                     'with a free line at .* never collected'
fault pk_wall_at_collect  base_pk_urban   'pk_wall_at_collect(d)'               'path: collect of reward .* runs .* through obstacle'
fault pk_unregister_look  base_pk_pockets 'pk_unregister_at_look(d)'            'not registered at the approach .* in sight'
fault pk_register_other   base_pk_pockets 'pk_register_at_other(d)'             'nor at a collection of one of its rewards'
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
