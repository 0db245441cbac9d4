#!/usr/bin/python3
"""Independent audit of levysim runs flown by *teams of quadrotors* (docs/model.md 9b).

    audit_fleet.py [--stats] [--max-per-rule N] RUN_DIR [RUN_DIR...]

Prints one line per violation, `DIR/FILE:LINE: RULE: what`, then one line
`audit_fleet: N folders, E events, C checks, V violations`. Exit status: 0 clean,
1 violations, 2 a malformed folder or a world outside this audit's scope.
Importable: `Audit(run_dir).run() -> (violations, checks, stats)` (raises `Malformed`).

Written from docs/model.md (sections 5, 7, 9, 9a, 9b, 10) and README.md ("Outputs",
"The quadrotor", "Teams") only: no simulator source and no C++ test was read. Every
claim is re-derived by brute force from the run folder's files alone (summary.json,
trajectory.csv, events.csv, flights.csv, rewards.csv): numpy, no shared code with the
other audits.

Scope: agent.type quadrotor, destructive foraging, no obstacles, any team.size (1 is
audited by the same rules), 2D or 3D, collect picked / arrival / path, any wind and
navigation. Anything else exits 2 ("scope").

Geometry. "Sensing" distances (detection, collection, looks) are in the (x, y)
projection for 2D worlds ("searched in the (x, y) projection", model 7) and full 3D in
3D; events.csv and rewards.csv write z = 0 in 2D. Contact between vehicles is between
their collision spheres, always in 3D, from trajectory.csv's x, y, z (the flown
altitude). dt = 1 / agent.physics_rate; r = agent.vehicle.collision_radius.

Rules (the RULE names printed)
------------------------------
Team and files
  team-start       team.members[k].start is team.starts[k] (or within team.spread of
                   `start`); starts at least 4 r apart (model 9b, "Starts must be
                   apart"); each member's first trajectory row is at t = 0 on its start
                   (2D: at arena.altitude).
  member-missing   every member 0..size-1 has trajectory rows and one `end` event.
Trajectory (each member's own rows)
  traj-order       rows strictly in time order (README: "each member's rows are in time
                   order").
  traj-step        every row time is a physics step k dt (lockstep, model 9b).
  traj-grid        every member has a row at every log grid time k / log_rate up to
                   `time` ("rows come at log_rate plus leg ends"; all members fly every
                   step).
  traj-end         the member's last row is at the trial's `time` and at its `end`
                   event's position ("every member stops where it is at that moment
                   (its move in progress is cut there)", 9a/9b; rows are the flown
                   polyline's vertices, model 10).
  traj-arena       no row farther outside the arena than agent.lost_distance, except
                   the last row of a lost_control member. (Model 7 makes "outside the
                   arena" lost_control, but model 8 lets a vehicle drift past a truncate
                   wall and fly back; vehicles braking at a wall overshoot it by
                   centimetres and fly on. Where lost_control begins outside is not
                   stated, so rows outside are counted and printed as a note, and only
                   the lost_distance bound is a rule.)
  traj-mode        a row at t > 0 is `collect` iff the member was in Mode B during the
                   step that reached it (mode_collect < t <= mode_forage/end), else
                   `forage` ("the mode in which the searcher travelled to the vertex").
  traj-quat        every row's attitude quaternion is a unit quaternion (1e-6).
Events
  event-order      events.csv in time order (model 10: "events are in time order"),
                   and each member's events in time order.
  event-step       every event is at a physics step k dt, except `collect:
                   path` pick-ups (and their cluster_depleted), which are timed inside
                   their step (model 9b).
  step-order       events of one step (non-`end`) are ordered by member index
                   (model 9b: "events on one step are ordered by member index"); the
                   steps themselves never go back in file order.
  event-position   an event's x, y(, z) is its member's position at t: the trajectory
                   row at t (1e-9 m), or for a pick-up inside a step on the chord of
                   the rows around it (INTERP m); 2D events write z = 0.
  event-reward     reward and cluster columns valid and as in rewards.csv.
  sequence         per member: Mode A -> detect -> mode_collect -> approach (the
                   detected reward) -> collect(s) -> a look (approach or mode_forage)
                   ...; Mode B at t = 0 only by mode_collect + approach of a reward
                   within r_d of the start; a look only after mode_collect, after the
                   member's own target was collected, or after a cut, and such a look
                   comes on that step (nothing else of the member on a later step
                   before it); nothing after a member's `end`; one `end` per member,
                   at `time`.
  detect-dead      a detection only of a reward alive (not collected before it, file
                   order: "a flight detects only rewards alive when it reaches them").
  detect-distance  the reward is within r_d of the detection point and at most one
                   step's travel (the member's fastest row speed x dt x 1.5) inside it
                   (each step's segment is sensed, the event is at the step's end).
  missed-detection no `forage` row (t > 0) of a member lies strictly inside the r_d
                   ball (1e-7 m) of a reward not collected by then, except the row of a
                   detection and a last row the member did not process.
  forage-in-range  at every mode_forage, and at t = 0 for a member starting in Mode A,
                   no alive reward lies within r_d (model 5, step 3).
  approach-dead    an approach (a pick) never targets a reward already collected.
  approach-range   the pick lies within r_d of the member (uniform among those
                   within r_d); the first approach after a detect is to the detected
                   reward, after mode_collect to its reward.
  approach-cut     (the brief) an approach whose target another member collects is
                   followed by the cut member's next look (approach / mode_forage, or
                   its `end`) within 2 dt of the collection, with no collection of that
                   target by the cut member.
  approach-cut-step (model 9b, exact) that look is at the end of the collection's step
                   when the cut member comes later in the index order than the
                   collector, and at the end of the next step when it comes earlier.
  collect-twice    every reward collected at most once (DF; "never collected twice").
  collect-distance every collection within the collector's collect_radius of the
                   reward (1e-9 m) at that time (the event's position, itself checked
                   against the trajectory).
  collect-target   picked: only the member's approach target, in Mode B; arrival: the
                   target and rewards collected with it at the same moment; path: any
                   reward, in either mode; a collection of the member's target is
                   followed by a look (same step).
  collect-late     picked/arrival: no trajectory row strictly inside an approach comes
                   within c (- EDGE) of its target before the collection ("collects it
                   the step it comes within collect_radius"); path: no row (t > 0)
                   comes within c of a reward not collected by then (except a last row
                   the member did not process), and no row earlier than one step before
                   a pick-up is already within c of that reward ("at the moment it first
                   does").
  collect-missed   arrival: every reward alive within c of the arrival point is
                   collected there, by that member, at that moment.
Flights (each member's rows of flights.csv)
  flight-index     indices 0..n-1 in file order; t_start in time order; `end` one of
                   completed, detection, boundary, stopped, failed (no obstacles here).
  flight-start     x0 (x, y[, z]) is the member's trajectory row at t_start (2D:
                   z0 = 0); a flight starts at t = 0 (Mode A start), at each
                   mode_forage and right where a completed / boundary flight ended, and
                   nowhere else.
  flight-end       `detection` flights are, in order, the member's detections, each
                   ending at its detect (x0 + ground_d = the detect position, 1e-9 m);
                   completed / boundary: the next flight starts at x0 + ground_d;
                   `stopped` / `failed` only as the member's last flight, ending at its
                   `end` position; `failed` iff the member failed; a member in Mode A
                   at the end has such a last flight, one in Mode B has none.
  flight-length    executed_length >= |ground_d| and >= the rows' chord length within
                   the flight (a path is no shorter than a chord), and at most
                   (1 + FLEN_REL) x that chord + FLEN_ABS; navigation ground_truth:
                   commanded_d = ground_d (the believed displacement is the true one).
Contact (model 9b)
  contact          two members' collision spheres never touch (centre distance >= 2 r,
                   1e-6 m) at any common log-grid row or at `time`, nor between two
                   consecutive grid rows (their linear interpolation, less
                   INTERP_CONTACT for the curvature), except the crashed pair at the
                   crash step ("whose collision spheres touch both end crashed, at that
                   step").
  crash-pair       a `crashed: hit member K at S m/s` failure: K is another member,
                   whose status is `crashed` and whose failure names this one at the
                   same S; exactly two such members, in a `crashed` trial; their last
                   rows (at `time`) within [2 r - 2 S dt - PEN, 2 r + CONTACT_TOL] of each
                   other; S >= 0 and within CLOSE_TOL of the closing speed along the
                   contact normal estimated from the two members' last common row
                   before the crash (their vx, vy, vz).
  status           status valid; `time` a physics step, <= max_time; max_time =>
                   time = max_time; completed (all_collected) => every reward collected,
                   the last at the final step, by stopped_by; completed
                   (all_clusters_found) => every cluster found, the last registration
                   at `time` by stopped_by (model 9); max_flights => stopped_by has
                   exactly max_flights flights, its last ending at its `end`; failure
                   (crashed, lost_control) => the failed members' status is the
                   trial's, with `failure`; every other member `stopped` without one;
                   stopped_by the lowest failed member (the first to run its checks),
                   the summary's `failure` that member's; no failure => every member
                   has the trial's status and no `failure`; no member above
                   max_flights.
  last-step        at the final step, members after stopped_by in the order run no
                   events, and stopped_by runs none when it failed (its checks come
                   first: model 9b, "a member later in the order does not run its
                   events of that step"); for failures, completed and max_flights.
Summary and rewards
  summary-total    distance, visits, flights, rewards_collected are the members' sums;
                   efficiency = visits / distance (team and members); flight_lengths
                   (count, mode_a_distance = sum of executed lengths, mean);
                   physics_steps = size x time / dt (lockstep, "physics steps
                   summed"); max_tracking_error and max_tilt no below any row's.
  summary-member   each member's visits and rewards_collected = its collect events,
                   flights = its flights.csv rows, distance >= its polyline (rows, plus
                   the `end` point) and within DIST_REL of it.
  rewards-csv      indices 0..n-1; rewards_total; cluster column as the clusters'
                   counts; 2D z = 0; collected_time = the time of its collect event
                   (and empty iff never collected); rewards_collected = their number.
Clusters
  cluster-found    at most one cluster_found per cluster, of one of its rewards, by a
                   member at a detect or look of the same step with that reward alive
                   within r_d (+ a step); first_detection_time and first_member are its
                   t and agent; first_member -1 iff never found; arrival_order lists the
                   found clusters in the order of their cluster_found events.
  cluster-registration  at each detect the reward's cluster, and at each look
                   (approach, mode_collect) every cluster with an alive reward within
                   r_d, is registered by then (so first_member is the member of the
                   first detection).
  cluster-summary  count, collected, first_collection_time (its first collect),
                   depleted_time (its last collect, when all collected), one
                   cluster_depleted event then; first_detection_distance and
                   first_collection_distance the member's own path length then (rows,
                   within DIST_REL).

Tolerances (one place)
----------------------
* POS = 1e-9 m: positions the files state twice (event vs row, flight ends, starts),
  printed with 17 digits: identical in the measured runs (0 m).
* EDGE = 1e-7 m: a reward within EDGE of a threshold (r_d, c) may be on either side:
  never reported either way.
* Detection slack: one step of travel, 1.5 x the member's fastest row speed x dt
  (measured: |d - r_d| <= 1.5 mm at 1.5 m/s, 1 kHz).
* INTERP = 5 mm: a pick-up inside a step against the chord of the 50 Hz rows around
  it (curvature over 20 ms at <= 20 m/s^2 is < 1 mm).
* INTERP_CONTACT = 5 mm; CONTACT_TOL = 0.02 m (Bullet may report a contact before the
  spheres meet); PEN = 5 mm, and two steps of closing (2 S dt: the contact is seen up to
  a step late, see Findings); CLOSE_TOL = 0.05 m/s + 30 m/s^2 x (crash time - that
  row's time) (the two vehicles' accelerations over the gap; rows are 50 Hz).
  Measured: crashed pairs end 0.1 .. 1.5 mm inside 2 r; closing speeds within 0.071 m/s
  of the estimate.

Not exercised: batteries (battery_depleted is treated as the README has it, not a
failure: every member then carries the trial's status) and lost_control; imu attitude,
odometry and a 500 Hz physics rate were tried outside the harness and audit clean (apart
from the findings).

Findings (levysim 0.6.0, git 734d9d16f7; reproduced by audit_fleet_test.sh), all six
fixed in levysim since: the members stopped earlier in the order now log their final
row; a flown team's pick-up is taken at the end of its step (model 9b); a crashed pair's
flights both end `failed`; contacts are judged on the spheres after the step; a stopped
member's final step counts in the metrics; a vehicle that has not moved picks up what is
within reach, and a cut member's last step makes its pick-ups. The audit keeps every rule.
-------------------------------------------------------------------------------
1 traj-end: when member S's event (a crash, the last collection, the last cluster, its
  max_flights) ends the trial at a time off the 50 Hz grid, every member earlier in the
  order than S has no trajectory row at `time`: its polyline stops at the last grid
  row, up to 20 ms (4 cm) before its `end` event, its stopped flight's end and the
  distance the summary counts. Members S and later do get the row.
2 event-order: under collect: path, a pick-up is timed inside its step, and the step's
  events are written in member order (model 9b), so a later member's pick-up can come
  after an earlier member's later event in events.csv: the file is not in time order
  (model 10: "events are in time order").
3 flight-end: of a crashed pair, the member later in the order has its flight in
  progress ended `stopped`, not `failed` (README flights.csv: failed = "the vehicle
  lost control, crashed or ran out of battery"); the first one's is `failed`.
4 contact: two vehicles' spheres can overlap at a step without a crash; the crash comes
  a step later ("both end crashed, at that step", model 9b).
5 summary-total: max_tilt can be below the tilt of a member's last row (a member later
  in the order than the failed one: its final step's state is written but not counted).
6 collect-late: under collect: path, a reward already within c of a member at its start
  is picked up a step or two late (t = dt, 2 dt; once t = 0): "at the moment it first
  does" is t = 0 (quadrotor_two_clusters, start [-50,-10], 6 members, spread 2, r_d 1,
  c 0.3, path, seed 3: member 4 within c of reward 221 from t = 0, picks it up at 0.002).
Note (no rule): vehicles braking at a truncate wall fly up to ~0.1 m outside the arena
and go on (traj-arena).
"""

import csv
import json
import math
import os
import re
import sys
from collections import defaultdict, Counter

import numpy as np

POS = 1e-9
EDGE = 1e-7
INTERP = 5e-3
INTERP_CONTACT = 5e-3
CONTACT_TOL = 0.02
PEN = 5e-3
FLEN_REL = 0.02
FLEN_ABS = 0.05
DIST_REL = 5e-3
DIST_ABS = 0.05
REL = 1e-9
UNIT = 1e-6

TRAJ_BASE = ["t", "x", "y", "z", "mode"]
TRAJ_VEH = ["qw", "qx", "qy", "qz", "vx", "vy", "vz", "tracking_error"]
FLIGHT_HEADER = ["index", "t_start", "x0", "y0", "z0", "commanded_length",
                 "executed_length", "end", "commanded_dx", "commanded_dy", "commanded_dz",
                 "ground_dx", "ground_dy", "ground_dz", "agent"]
EVENT_HEADER = ["t", "kind", "reward", "cluster", "x", "y", "z", "agent"]
REWARD_HEADER = ["index", "cluster", "x", "y", "z", "collected_time"]
KINDS = {"detect", "mode_collect", "approach", "collect", "visit", "cluster_found",
         "cluster_depleted", "mode_forage", "end"}
ENDS = {"completed", "detection", "boundary", "stopped", "failed"}
STATUSES = {"completed", "max_time", "max_flights", "interrupted", "log_limit",
            "lost_control", "crashed", "battery_depleted"}
FAILURES = {"crashed", "lost_control"}
HIT = re.compile(r"^crashed: hit member (\d+) at ([0-9.]+) m/s$")


class Malformed(Exception):
    pass


def read_csv(path, header=None, prefix=None):
    if not os.path.isfile(path):
        raise Malformed(f"{path}: missing file")
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise Malformed(f"{path}: unreadable: {e}")
    if not rows:
        raise Malformed(f"{path}: empty")
    h = rows[0]
    if header is not None and h != header:
        raise Malformed(f"{path}: header {h!r}, expected {header!r}")
    if prefix is not None and h[:len(prefix)] != prefix:
        raise Malformed(f"{path}: header {h!r} does not start with {prefix!r}")
    for i, r in enumerate(rows[1:]):
        if len(r) != len(h):
            raise Malformed(f"{path}:{i + 2}: {len(r)} fields, header has {len(h)}")
    return h, rows[1:]


def fnum(s, where):
    try:
        return float(s)
    except ValueError:
        raise Malformed(f"{where}: not a number: {s!r}")


def inum(s, where):
    try:
        return int(s)
    except ValueError:
        raise Malformed(f"{where}: not an integer: {s!r}")


def g(d, path, default=KeyError):
    cur = d
    for k in path.split("."):
        if not isinstance(cur, dict) or k not in cur:
            if default is KeyError:
                raise Malformed(f"summary.json: missing key {path}")
            return default
        cur = cur[k]
    return cur


def f6(x):
    return f"{x:.6g}"


class Member:
    def __init__(self, k, search):
        self.k = k
        self.rd = float(search["detection_radius"])
        self.c = float(search["collect_radius"])
        self.collect = search.get("collect", "picked")
        self.speed = float(search["speed"])
        # trajectory
        self.lines = []; self.t = None; self.P3 = None; self.mode = []
        self.V = None; self.Q = None; self.te = None; self.tkey = {}
        self.flights = []
        self.events = []        # indices into Audit.E
        self.end = None         # event index
        self.vmax = 0.0
        self.status = None
        self.failure = None


class Audit:
    def __init__(self, run_dir, max_per_rule=25):
        self.dir = run_dir.rstrip("/")
        self.viol = []
        self.per_rule = Counter()
        self.max_per_rule = max_per_rule
        self.checks = 0
        self.stats = defaultdict(float)
        self.load()

    # ------------------------------------------------------------ reporting
    def v(self, file, line, rule, msg):
        self.per_rule[rule] += 1
        if self.per_rule[rule] <= self.max_per_rule:
            where = f"{self.dir}/{file}" + (f":{line}" if line is not None else "")
            self.viol.append(f"{where}: {rule}: {msg}")
        elif self.per_rule[rule] == self.max_per_rule + 1:
            self.viol.append(f"{self.dir}/{file}: {rule}: (further {rule} violations "
                             "counted, not printed)")

    def ck(self, ok, file, line, rule, msg):
        self.checks += 1
        if not ok:
            self.v(file, line, rule, msg() if callable(msg) else msg)
        return ok

    def smax(self, key, val):
        if val > self.stats[key]:
            self.stats[key] = val

    # ------------------------------------------------------------ loading
    def load(self):
        p = os.path.join(self.dir, "summary.json")
        if not os.path.isfile(p):
            raise Malformed(f"{self.dir}: missing summary.json")
        try:
            with open(p) as f:
                S = json.load(f)
        except (OSError, ValueError) as e:
            raise Malformed(f"{p}: unreadable: {e}")
        self.S = S
        W = g(S, "world")
        self.W = W
        if g(W, "agent.type") != "quadrotor":
            raise Malformed(f"{self.dir}: scope: agent.type is not quadrotor")
        if g(W, "search.foraging") != "destructive":
            raise Malformed(f"{self.dir}: scope: not destructive foraging")
        if W.get("obstacles"):
            raise Malformed(f"{self.dir}: scope: obstacles")
        if g(W, "arena.boundary") == "periodic":
            raise Malformed(f"{self.dir}: scope: periodic")
        self.D = D = int(g(W, "dimensions"))
        self.amin = np.array(g(W, "arena.min"), float)
        self.amax = np.array(g(W, "arena.max"), float)
        self.alt = float(g(W, "arena.altitude", 0.0)) if D == 2 else None
        self.rate = float(g(W, "agent.physics_rate"))
        self.dt = 1.0 / self.rate
        self.log_rate = float(g(W, "agent.log_rate"))
        self.rc = float(g(W, "agent.vehicle.collision_radius"))
        self.T = float(g(S, "time"))
        self.lost_distance = float(g(W, "agent.lost_distance", 10.0))
        self.status = g(S, "status")
        team = g(S, "team")
        self.n = int(team["size"])
        self.sb = int(team["stopped_by"])
        wteam = W.get("team", {}) or {}
        wm = wteam.get("members", []) or []
        self.M = []
        for k in range(self.n):
            s = dict(g(W, "search"))
            if k < len(wm) and isinstance(wm[k], dict):
                s.update(wm[k].get("search", {}) or {})
            if s.get("foraging", "destructive") != "destructive":
                raise Malformed(f"{self.dir}: scope: member {k} not destructive")
            self.M.append(Member(k, s))
        mem = team.get("members", [])
        if len(mem) != self.n:
            raise Malformed(f"{self.dir}: summary team.members has {len(mem)} entries, size {self.n}")
        for k, m in enumerate(mem):
            self.M[k].status = m.get("status")
            self.M[k].failure = m.get("failure")

        # rewards
        _, R = read_csv(os.path.join(self.dir, "rewards.csv"), REWARD_HEADER)
        self.R = R
        n = len(R)
        self.RP = np.zeros((n, 3))
        self.Rcl = np.zeros(n, int)
        self.Rct = np.full(n, np.inf)
        self.Rct_s = []
        for i, r in enumerate(R):
            w = f"rewards.csv:{i + 2}"
            self.RP[i] = [fnum(r[2], w), fnum(r[3], w), fnum(r[4], w)]
            self.Rcl[i] = inum(r[1], w) if r[1] != "" else -1
            self.Rct_s.append(r[5])
            if r[5] != "":
                self.Rct[i] = fnum(r[5], w)
        self.RPd = self.RP[:, :D].copy()

        # trajectory
        h, Tr = read_csv(os.path.join(self.dir, "trajectory.csv"), prefix=TRAJ_BASE)
        if h[-1] != "agent":
            raise Malformed("trajectory.csv: last column is not agent")
        for c in TRAJ_VEH:
            if c not in h:
                raise Malformed(f"trajectory.csv: no column {c}")
        ix = {c: h.index(c) for c in h}
        per = defaultdict(list)
        for i, r in enumerate(Tr):
            k = inum(r[-1], f"trajectory.csv:{i + 2}")
            if not 0 <= k < self.n:
                raise Malformed(f"trajectory.csv:{i + 2}: agent {k} outside the team")
            per[k].append((i + 2, r))
        for k, m in enumerate(self.M):
            rows = per.get(k, [])
            m.lines = [ln for ln, _ in rows]
            w = "trajectory.csv"
            m.t = np.array([fnum(r[0], w) for _, r in rows])
            m.P3 = np.array([[fnum(r[ix[c]], w) for c in "xyz"] for _, r in rows]).reshape(-1, 3)
            m.V = np.array([[fnum(r[ix[c]], w) for c in ("vx", "vy", "vz")] for _, r in rows]).reshape(-1, 3)
            m.Q = np.array([[fnum(r[ix[c]], w) for c in ("qw", "qx", "qy", "qz")] for _, r in rows]).reshape(-1, 4)
            m.te = np.array([fnum(r[ix["tracking_error"]], w) for _, r in rows])
            m.mode = [r[4] for _, r in rows]
            m.tkey = {}
            for j, (_, r) in enumerate(rows):
                m.tkey.setdefault(round(float(r[0]) * self.rate), j)
            m.vmax = float(np.max(np.linalg.norm(m.V, axis=1))) if len(rows) else 0.0

        # flights
        _, F = read_csv(os.path.join(self.dir, "flights.csv"), FLIGHT_HEADER)
        self.F = []
        for i, r in enumerate(F):
            w = f"flights.csv:{i + 2}"
            k = inum(r[14], w)
            if not 0 <= k < self.n:
                raise Malformed(f"{w}: agent {k} outside the team")
            f = dict(line=i + 2, index=inum(r[0], w), t0=fnum(r[1], w),
                     x0=np.array([fnum(r[2], w), fnum(r[3], w), fnum(r[4], w)]),
                     cl=fnum(r[5], w), el=fnum(r[6], w), end=r[7],
                     cd=np.array([fnum(r[8], w), fnum(r[9], w), fnum(r[10], w)]),
                     gd=np.array([fnum(r[11], w), fnum(r[12], w), fnum(r[13], w)]), agent=k)
            self.F.append(f)
            self.M[k].flights.append(f)

        # events
        _, E = read_csv(os.path.join(self.dir, "events.csv"), EVENT_HEADER)
        self.E = []
        for i, r in enumerate(E):
            w = f"events.csv:{i + 2}"
            k = inum(r[7], w)
            if not 0 <= k < self.n:
                raise Malformed(f"{w}: agent {k} outside the team")
            if r[1] not in KINDS:
                raise Malformed(f"{w}: unknown kind {r[1]!r}")
            e = dict(line=i + 2, t=fnum(r[0], w), ts=r[0], kind=r[1],
                     reward=inum(r[2], w) if r[2] != "" else None,
                     cluster=inum(r[3], w) if r[3] != "" else None,
                     p3=np.array([fnum(r[4], w), fnum(r[5], w), fnum(r[6], w)]), agent=k)
            e["p"] = e["p3"][:D]
            self.E.append(e)
            self.M[k].events.append(len(self.E) - 1)

    # ------------------------------------------------------------ helpers
    def step_of(self, t):
        """The physics step whose end is at or after t (a pick-up inside a step)."""
        return int(math.ceil(t * self.rate - 1e-6))

    def on_step(self, t):
        return abs(t * self.rate - round(t * self.rate)) <= 1e-6

    def row_at(self, m, t):
        """Index of the member's row at time t (exact step), or None."""
        if not self.on_step(t):
            return None
        return m.tkey.get(round(t * self.rate))

    def pos_at(self, m, t):
        """Member position (3D) at t by linear interpolation of its rows."""
        if len(m.t) == 0:
            return None
        j = int(np.searchsorted(m.t, t, side="left"))
        if j < len(m.t) and abs(m.t[j] - t) < 1e-12:
            return m.P3[j]
        if j == 0 or j >= len(m.t):
            return None
        a, b = m.t[j - 1], m.t[j]
        u = (t - a) / (b - a)
        return m.P3[j - 1] + u * (m.P3[j] - m.P3[j - 1])

    def dist(self, p, j):
        return float(np.linalg.norm(np.asarray(p)[:self.D] - self.RPd[j]))

    def path_len_until(self, m, t, D, p=None):
        """Length of the member's row polyline (D dims) from 0 to t. The last piece ends
        at p (an event's position, D dims) when given, else at the interpolated position
        (or at the member's `end` point past its last row)."""
        if len(m.t) == 0:
            return 0.0
        P = m.P3[:, :D]
        j = int(np.searchsorted(m.t, t + 1e-12, side="right"))
        L = float(np.sum(np.linalg.norm(np.diff(P[:j], axis=0), axis=1))) if j > 1 else 0.0
        if j == 0:
            return L
        last = P[j - 1]
        if p is not None:
            q = np.asarray(p, float)[:D]
            if len(q) < D:
                q = np.append(q, last[len(q):])
        elif j < len(m.t) and t > m.t[j - 1]:
            q = self.pos_at(m, t)[:D]
        elif j == len(m.t) and t > m.t[-1] + 1e-12 and m.end is not None:
            q = self.E[m.end]["p3"][:D].copy()
            if self.D == 2 and D == 3:
                q[2] = last[2]
        else:
            return L
        return L + float(np.linalg.norm(q - last))

    def path_bounds(self, m, e):
        """(lower, upper) bounds of the member's path length at event e from its rows:
        the D-dim chord up to the event's position, and the 3D chord (2D: the flown
        altitude)."""
        lo = self.path_len_until(m, e["t"], self.D, e["p"])
        p3 = e["p3"].copy()
        if self.D == 2:
            j = int(np.searchsorted(m.t, e["t"] + 1e-12, side="right"))
            p3[2] = m.P3[max(j - 1, 0)][2]
        hi = self.path_len_until(m, e["t"], 3, p3)
        return lo, hi

    # ------------------------------------------------------------ run
    def run(self):
        self.check_team()
        self.check_trajectories()
        self.check_rewards_file()
        self.replay()
        self.check_missed()
        self.check_flights()
        self.check_contact()
        self.check_status()
        self.check_summary()
        self.check_clusters()
        self.stats["events"] = len(self.E)
        return self.viol, self.checks, self.stats

    # ------------------------------------------------------------ team and starts
    def check_team(self):
        S, W = self.S, self.W
        wteam = W.get("team", {}) or {}
        starts = wteam.get("starts") or []
        spread = float(wteam.get("spread", 0) or 0)
        start = np.array(g(W, "start"), float)
        P0 = []
        for k, m in enumerate(self.M):
            sm = np.array(S["team"]["members"][k].get("start", []), float)
            if starts:
                self.ck(sm.shape == (self.D,) and np.allclose(sm, starts[k], atol=POS, rtol=0),
                        "summary.json", None, "team-start",
                        f"member {k} start {sm.tolist()} is not team.starts[{k}] {starts[k]}")
            elif spread > 0:
                self.ck(sm.shape == (self.D,) and np.linalg.norm(sm - start) <= spread + POS
                        and np.all(sm >= self.amin - POS) and np.all(sm <= self.amax + POS),
                        "summary.json", None, "team-start",
                        f"member {k} start {sm.tolist()} not within team.spread {spread} of start")
            else:
                self.ck(sm.shape == (self.D,) and np.allclose(sm, start, atol=POS, rtol=0),
                        "summary.json", None, "team-start",
                        f"member {k} start {sm.tolist()} is not `start` (no starts, no spread)")
            P0.append(sm)
            if not self.ck(len(m.t) > 0, "trajectory.csv", None, "member-missing",
                           f"member {k} has no trajectory rows"):
                continue
            ok = m.t[0] == 0.0 and sm.shape == (self.D,) and \
                np.allclose(m.P3[0][:self.D], sm, atol=POS, rtol=0)
            if self.D == 2:
                ok = ok and abs(m.P3[0][2] - self.alt) <= POS
            self.ck(ok, "trajectory.csv", m.lines[0], "team-start",
                    f"member {k} first row t={m.t[0]} at {m.P3[0].tolist()}, start {sm.tolist()}"
                    + (f" at altitude {self.alt}" if self.D == 2 else ""))
        if self.n > 1 and all(p.shape == (self.D,) for p in P0):
            for a in range(self.n):
                for b in range(a + 1, self.n):
                    d = float(np.linalg.norm(P0[a] - P0[b]))
                    self.ck(d >= 4 * self.rc - POS, "summary.json", None, "team-start",
                            f"members {a} and {b} start {f6(d)} m apart, < 4 collision_radius"
                            f" = {4 * self.rc}")
        # one end per member
        for k, m in enumerate(self.M):
            ends = [i for i in m.events if self.E[i]["kind"] == "end"]
            self.ck(len(ends) == 1, "events.csv", None, "member-missing",
                    f"member {k} has {len(ends)} `end` events (expected 1)")
            if ends:
                m.end = ends[0]

    # ------------------------------------------------------------ trajectory
    def check_trajectories(self):
        D = self.D
        for k, m in enumerate(self.M):
            if len(m.t) == 0:
                continue
            d = np.diff(m.t)
            bad = np.nonzero(d <= 0)[0]
            self.checks += 1
            for i in bad[:5]:
                self.v("trajectory.csv", m.lines[i + 1], "traj-order",
                       f"member {k}: t={m.t[i + 1]!r} after t={m.t[i]!r}")
            st = m.t * self.rate
            off = np.nonzero(np.abs(st - np.round(st)) > 1e-6)[0]
            self.checks += 1
            for i in off[:5]:
                self.v("trajectory.csv", m.lines[i], "traj-step",
                       f"member {k}: row t={m.t[i]!r} is not a physics step ({self.rate} Hz)")
            # grid
            lt = m.t * self.log_rate
            on = np.abs(lt - np.round(lt)) <= 1e-6
            have = set(np.round(lt[on]).astype(int).tolist())
            need = set(range(0, int(math.floor(self.T * self.log_rate + 1e-6)) + 1))
            miss = sorted(need - have)
            self.ck(not miss, "trajectory.csv", None, "traj-grid",
                    lambda: f"member {k}: no row at {len(miss)} log grid times, first "
                            f"t={miss[0] / self.log_rate:g}")
            # end
            if m.end is not None:
                e = self.E[m.end]
                ok_t = abs(m.t[-1] - self.T) <= POS
                ok_p = np.linalg.norm(m.P3[-1][:D] - e["p"]) <= POS
                self.ck(ok_t and ok_p, "trajectory.csv", m.lines[-1], "traj-end",
                        f"member {k}: last row t={m.t[-1]!r} at {m.P3[-1][:D].round(6).tolist()},"
                        f" trial time {self.T!r}, its `end` (events.csv:{e['line']}) at "
                        f"{e['p'].round(6).tolist()} ({f6(np.linalg.norm(m.P3[-1][:D] - e['p']))} m"
                        f" away; status {m.status}, stopped_by {self.sb})")
            # arena: how far outside each row is
            over = np.max(np.maximum(self.amin - m.P3[:, :D], m.P3[:, :D] - self.amax), axis=1)
            self.smax("max_outside_arena", float(over.max()))
            self.stats["rows_outside_arena"] += int(np.sum(over > POS))
            out = np.nonzero(over > self.lost_distance)[0]
            if m.status == "lost_control":
                out = out[out != len(m.t) - 1]
            self.checks += 1
            for i in out[:5]:
                self.v("trajectory.csv", m.lines[i], "traj-arena",
                       f"member {k}: row at {m.P3[i].round(6).tolist()} {f6(over[i])} m outside "
                       f"the arena (beyond lost_distance) and the trial goes on")
            # quaternions
            qn = np.abs(np.linalg.norm(m.Q, axis=1) - 1.0)
            badq = np.nonzero(qn > UNIT)[0]
            self.checks += 1
            for i in badq[:3]:
                self.v("trajectory.csv", m.lines[i], "traj-quat",
                       f"member {k}: |q| - 1 = {qn[i]:.3g}")

    # ------------------------------------------------------------ rewards.csv
    def check_rewards_file(self):
        n = len(self.R)
        for i, r in enumerate(self.R):
            if r[0] != str(i):
                self.ck(False, "rewards.csv", i + 2, "rewards-csv", f"index {r[0]}, expected {i}")
                break
        self.checks += 1
        self.ck(g(self.S, "rewards_total") == n, "summary.json", None, "rewards-csv",
                f"rewards_total {self.S.get('rewards_total')} but rewards.csv has {n} rows")
        if self.D == 2:
            bad = np.nonzero(self.RP[:, 2] != 0)[0]
            self.ck(len(bad) == 0, "rewards.csv", (bad[0] + 2) if len(bad) else None,
                    "rewards-csv", "2D reward with z != 0")
        cl = self.S.get("clusters", [])
        for ci, c in enumerate(cl):
            cnt = int(np.sum(self.Rcl == ci))
            self.ck(c.get("count") == cnt, "summary.json", None, "rewards-csv",
                    f"cluster {ci} count {c.get('count')}, rewards.csv has {cnt}")

    # ------------------------------------------------------------ replay
    def replay(self):
        D, dt = self.D, self.dt
        E = self.E
        n = self.n
        self.collected = {}            # reward -> event index
        found = {}                     # cluster -> event index
        for i, e in enumerate(E):
            if e["kind"] == "cluster_found":
                if e["cluster"] in found:
                    self.ck(False, "events.csv", e["line"], "cluster-found",
                            f"cluster {e['cluster']} found again (first at events.csv:"
                            f"{E[found[e['cluster']]]['line']})")
                else:
                    found[e["cluster"]] = i
        self.found = found
        # per member state
        st = [dict(mode="A", target=None, tstart=None, detected=None, need_look=None,
                   cut=None, last_mc=None, ended=False, t_last=-1.0, approaches=[],
                   b_iv=[], b_open=None, mf=[], detects=[], collects=[])
              for _ in range(n)]
        prev_step, prev_agent, prev_t = -1, -1, -math.inf
        for i, e in enumerate(E):
            k, t, kind, j = e["agent"], e["t"], e["kind"], e["reward"]
            m, s = self.M[k], st[k]
            ln = e["line"]
            # --- order
            self.ck(t >= prev_t, "events.csv", ln, "event-order",
                    f"t={e['ts']} ({kind}, member {k}) after t={E[i - 1]['ts']} "
                    f"({E[i - 1]['kind']}, member {E[i - 1]['agent']}, line {E[i - 1]['line']})"
                    if i else "")
            self.ck(t >= s["t_last"], "events.csv", ln, "event-order",
                    f"member {k}: t={e['ts']} after its own event at t={s['t_last']!r}")
            path_timed = kind in ("collect", "cluster_depleted") and m.collect == "path"
            if not path_timed:
                self.ck(self.on_step(t), "events.csv", ln, "event-step",
                        f"{kind} at t={e['ts']} is not a physics step")
            stp = self.step_of(t)
            if path_timed and self.on_step(t) and (stp, k) < (prev_step, prev_agent):
                stp += 1        # a pick-up at its step's start (already within c)
            e["step"] = stp
            if kind != "end":
                self.ck(stp >= prev_step, "events.csv", ln, "step-order",
                        f"{kind} of member {k} at step {stp} after step {prev_step}")
                if stp == prev_step:
                    self.ck(k >= prev_agent, "events.csv", ln, "step-order",
                            f"member {k}'s {kind} after member {prev_agent}'s event of the same "
                            f"step {stp} (t={e['ts']})")
                prev_step, prev_agent = stp, k
            prev_t = max(prev_t, t)
            s["t_last"] = max(s["t_last"], t)
            # --- after end
            self.ck(not s["ended"], "events.csv", ln, "sequence",
                    f"member {k}: {kind} after its `end`")
            # --- reward column
            if j is not None:
                if not self.ck(0 <= j < len(self.R), "events.csv", ln, "event-reward",
                               f"reward {j} outside rewards.csv"):
                    continue
                self.ck(e["cluster"] == (self.Rcl[j] if self.Rcl[j] >= 0 else None)
                        or (e["cluster"] is None and self.Rcl[j] < 0),
                        "events.csv", ln, "event-reward",
                        f"reward {j} cluster {e['cluster']}, rewards.csv says {self.Rcl[j]}")
            elif kind in ("detect", "mode_collect", "approach", "collect", "cluster_found"):
                self.ck(False, "events.csv", ln, "event-reward", f"{kind} without a reward")
                continue
            # --- position
            self.check_event_position(m, e)
            # a look owed after the member's own collection (or its mode_collect) comes
            # on that step; anything else of the member on a later step is out of order
            if s["need_look"] is not None and kind not in ("approach", "mode_forage"):
                k0, tl, sl = s["need_look"]
                if stp > max(sl):
                    self.ck(False, "events.csv", ln, "sequence",
                            f"member {k}: {kind} at t={e['ts']}, but no look (approach or "
                            f"mode_forage) followed its {k0} at t={tl!r}")
                    s["need_look"] = None
            handler = getattr(self, "ev_" + kind)
            handler(m, s, e, i, st)
        # end-of-replay: member states
        for k, s in enumerate(st):
            for q in s.get("extra", []):
                e = E[q]
                self.ck(any(abs(e["t"] - x) <= 1e-12 for x in s.get("target_t", [])),
                        "events.csv", e["line"], "collect-target",
                        f"member {k} collects reward {e['reward']}, neither its approach target "
                        f"nor with its target's collection (collect: arrival)")
            if s["b_open"] is not None:
                s["b_iv"].append((s["b_open"], math.inf))
                s["b_open"] = None
            self.M[k].state = s
        self.st = st
        self.check_traj_mode()

    def check_event_position(self, m, e):
        D = self.D
        if D == 2:
            self.ck(e["p3"][2] == 0.0, "events.csv", e["line"], "event-position",
                    f"2D event with z = {e['p3'][2]}")
        j = self.row_at(m, e["t"])
        if j is not None:
            d = float(np.linalg.norm(m.P3[j][:D] - e["p"]))
            self.smax("max_event_row_err", d)
            self.ck(d <= POS, "events.csv", e["line"], "event-position",
                    f"member {m.k}'s {e['kind']} at {e['p'].round(9).tolist()} but its row at "
                    f"t={e['ts']} (trajectory.csv:{m.lines[j]}) is at {m.P3[j][:D].round(9).tolist()}"
                    f" ({f6(d)} m)")
            return
        if e["kind"] == "end" and len(m.t) and e["t"] > m.t[-1]:
            return          # traj-end reports a missing last row
        q = self.pos_at(m, e["t"])
        if q is None:
            self.ck(False, "events.csv", e["line"], "event-position",
                    f"member {m.k}'s {e['kind']} at t={e['ts']} outside its rows' time span")
            return
        d = float(np.linalg.norm(q[:D] - e["p"]))
        self.smax("max_event_interp_err", d)
        self.ck(d <= INTERP, "events.csv", e["line"], "event-position",
                f"member {m.k}'s {e['kind']} at {e['p'].round(6).tolist()}, {f6(d)} m from its "
                f"path at t={e['ts']}")

    # --- looks ---------------------------------------------------------------
    def alive_within(self, p, r, tol):
        """Indices of alive rewards (not yet collected in file order) within r - tol."""
        d = np.linalg.norm(self.RPd - np.asarray(p)[:self.D], axis=1)
        cand = np.nonzero(d < r - tol)[0]
        return [int(j) for j in cand if j not in self.collected], d

    def look_trigger(self, m, s, e, kind):
        """Is a look (approach / mode_forage) of member m legitimate now?"""
        t = e["t"]
        ok = False
        why = []
        if s["need_look"] is not None:
            kind0, tc, sc = s["need_look"]
            if kind0 == "mode_collect":
                ok = abs(t - tc) <= 1e-12
            else:           # own target collected at tc: look at that step's end
                ok = self.on_step(t) and round(t * self.rate) in sc
            if not ok:
                why.append(f"look at t={e['ts']} for a {kind0} at t={tc!r}")
        if not ok and s["cut"] is not None:
            tc, ci, collector = s["cut"]
            self.check_cut(m, s, e, kind)
            ok = True
        elif ok and s["cut"] is not None:
            self.check_cut(m, s, e, kind)
        if not ok:
            self.ck(False, "events.csv", e["line"], "sequence",
                    f"member {m.k}: {kind} at t={e['ts']} with no reason to look "
                    f"(no mode_collect, own collection or cut before it){'; ' + why[0] if why else ''}")
        s["need_look"] = None
        s["cut"] = None

    def check_cut(self, m, s, e, kind):
        tc, ci, collector = s["cut"]
        t = e["t"]
        self.stats["cuts"] += 1
        self.smax("max_cut_delay_steps", (t - tc) * self.rate)
        self.ck(-1e-12 <= t - tc <= 2 * self.dt + 1e-9, "events.csv", e["line"], "approach-cut",
                f"member {m.k}'s {kind} at t={e['ts']}, {f6((t - tc) * self.rate)} steps after "
                f"member {collector} collected its target (events.csv:{self.E[ci]['line']}, "
                f"t={self.E[ci]['ts']}); expected within 2 steps")
        if kind == "end":
            return
        sc = self.step_of(tc)
        want = {sc if m.k > collector else sc + 1}
        if self.M[collector].collect == "path" and self.on_step(tc):
            # a pick-up timed on a step boundary: the end of step sc, or the start of
            # step sc + 1 (already within c as that step began)
            want |= {w + 1 for w in want}
        self.ck(self.on_step(t) and round(t * self.rate) in want, "events.csv", e["line"],
                "approach-cut-step",
                f"member {m.k} (cut by member {collector}'s collection at step {sc}, "
                f"events.csv:{self.E[ci]['line']}) looks again at step {self.step_of(t)}, "
                f"expected {sorted(want)} ({'later' if m.k > collector else 'earlier'} in the order)")

    def register_check(self, m, e, i, within):
        """Every cluster with an alive reward in `within` is registered by event i."""
        cls = sorted({int(self.Rcl[j]) for j in within if self.Rcl[j] >= 0})
        for c in cls:
            fi = self.found.get(c)
            ok = fi is not None and (fi < i or (self.E[fi]["agent"] == m.k and
                                                abs(self.E[fi]["t"] - e["t"]) <= 1e-12))
            self.ck(ok, "events.csv", e["line"], "cluster-registration",
                    f"member {m.k}'s {e['kind']} at t={e['ts']} sees a reward of cluster {c} "
                    f"within r_d, but the cluster is registered "
                    + (f"later (events.csv:{self.E[fi]['line']}, t={self.E[fi]['ts']}, member "
                       f"{self.E[fi]['agent']})" if fi is not None else "never"))

    # --- handlers ------------------------------------------------------------
    def ev_detect(self, m, s, e, i, st):
        j, t = e["reward"], e["t"]
        self.stats["detects"] += 1
        self.ck(s["mode"] == "A", "events.csv", e["line"], "sequence",
                f"member {m.k}: detect in Mode {s['mode']}")
        self.ck(j not in self.collected, "events.csv", e["line"], "detect-dead",
                lambda: f"member {m.k} detects reward {j}, collected before (events.csv:"
                        f"{self.E[self.collected[j]]['line']})")
        d = self.dist(e["p"], j)
        slack = 1.5 * max(m.vmax, m.speed) * self.dt + EDGE
        self.smax("max_detect_inside", m.rd - d)
        self.ck(m.rd - slack <= d <= m.rd + EDGE, "events.csv", e["line"], "detect-distance",
                f"member {m.k} detects reward {j} at {f6(d)} m, r_d {m.rd} (one step's slack "
                f"{f6(slack)} m)")
        s["detected"] = (j, t)
        s["detects"].append(i)
        if self.Rcl[j] >= 0:
            self.register_check(m, e, i, [j])

    def ev_cluster_found(self, m, s, e, i, st):
        j, c, t = e["reward"], e["cluster"], e["t"]
        self.ck(c is not None and c == self.Rcl[j], "events.csv", e["line"], "cluster-found",
                f"cluster_found of cluster {c} names reward {j} of cluster {self.Rcl[j]}")
        self.ck(j not in self.collected, "events.csv", e["line"], "cluster-found",
                f"cluster {c} found by reward {j}, already collected")
        d = self.dist(e["p"], j)
        slack = 1.5 * max(m.vmax, m.speed) * self.dt + EDGE
        self.ck(d <= m.rd + EDGE, "events.csv", e["line"], "cluster-found",
                f"cluster {c} found by member {m.k} at {f6(d)} m from reward {j} (r_d {m.rd})")
        same = [self.E[q]["kind"] for q in m.events if abs(self.E[q]["t"] - t) <= 1e-12]
        self.ck(any(x in ("detect", "approach", "mode_collect") for x in same), "events.csv",
                e["line"], "cluster-found",
                f"cluster {c} found by member {m.k} at t={e['ts']} with no detect or look of "
                f"that member then")

    def ev_mode_collect(self, m, s, e, i, st):
        j, t = e["reward"], e["t"]
        if s["detected"] is not None:
            self.ck(s["detected"][0] == j and abs(s["detected"][1] - t) <= 1e-12, "events.csv",
                    e["line"], "sequence",
                    f"member {m.k}: mode_collect of {j} after a detect of {s['detected'][0]}")
        else:
            ok = t == 0.0 and s["mode"] == "A" and len(s["b_iv"]) == 0 and s["b_open"] is None
            self.ck(ok, "events.csv", e["line"], "sequence",
                    f"member {m.k}: mode_collect at t={e['ts']} without a detect")
            if ok:
                self.ck(self.dist(e["p"], j) <= m.rd + EDGE and j not in self.collected,
                        "events.csv", e["line"], "approach-range",
                        f"member {m.k} starts in Mode B on reward {j} at "
                        f"{f6(self.dist(e['p'], j))} m (r_d {m.rd})")
                within, _ = self.alive_within(e["p"], m.rd, EDGE)
                self.register_check(m, e, i, within)
        self.ck(s["mode"] == "A", "events.csv", e["line"], "sequence",
                f"member {m.k}: mode_collect in Mode B")
        s["mode"] = "B"
        s["b_open"] = t
        s["need_look"] = ("mode_collect", t, (e["step"],))
        s["mc_reward"] = j
        s["detected"] = None

    def ev_approach(self, m, s, e, i, st):
        j, t = e["reward"], e["t"]
        self.stats["approaches"] += 1
        self.check_arrival_group(m, s, i)
        self.ck(s["mode"] == "B", "events.csv", e["line"], "sequence",
                f"member {m.k}: approach in Mode A")
        first = s["need_look"] is not None and s["need_look"][0] == "mode_collect"
        if first:
            self.ck(j == s.get("mc_reward"), "events.csv", e["line"], "approach-range",
                    f"member {m.k}'s first approach is to {j}, not to its detected reward "
                    f"{s.get('mc_reward')}")
        self.look_trigger(m, s, e, "approach")
        self.ck(j not in self.collected, "events.csv", e["line"], "approach-dead",
                lambda: f"member {m.k} picks reward {j}, collected before (events.csv:"
                        f"{self.E[self.collected[j]]['line']})")
        d = self.dist(e["p"], j)
        self.ck(d <= m.rd + EDGE, "events.csv", e["line"], "approach-range",
                f"member {m.k} picks reward {j} at {f6(d)} m, beyond r_d {m.rd}")
        within, _ = self.alive_within(e["p"], m.rd, EDGE)
        self.register_check(m, e, i, within)
        s["target"] = j
        s["tstart"] = t
        s["approaches"].append([i, j, t, None])   # end filled at collect / cut / end

    def close_approach(self, s, t, how):
        if s["approaches"] and s["approaches"][-1][3] is None:
            s["approaches"][-1][3] = (t, how)

    def ev_collect(self, m, s, e, i, st):
        j, t, k = e["reward"], e["t"], m.k
        self.stats["collects"] += 1
        if j in self.collected:
            self.ck(False, "events.csv", e["line"], "collect-twice",
                    f"reward {j} collected by member {k}, already collected by member "
                    f"{self.E[self.collected[j]]['agent']} (events.csv:"
                    f"{self.E[self.collected[j]]['line']})")
        else:
            self.checks += 1
        d = self.dist(e["p"], j)
        self.smax("max_collect_over_c", d - m.c)
        self.ck(d <= m.c + POS, "events.csv", e["line"], "collect-distance",
                f"member {k} collects reward {j} from {f6(d)} m, collect_radius {m.c}")
        # rewards.csv time
        if j not in self.collected:
            ok = self.Rct_s[j] != "" and abs(self.Rct[j] - t) <= 1e-12 * max(1, t)
            self.ck(ok, "rewards.csv", j + 2, "rewards-csv",
                    f"reward {j} collected_time {self.Rct_s[j]!r}, its collect is at t={e['ts']} "
                    f"(events.csv:{e['line']})")
        is_target = s["mode"] == "B" and s["target"] == j and s["cut"] is None
        mode = m.collect
        if mode == "picked":
            self.ck(is_target, "events.csv", e["line"], "collect-target",
                    f"member {k} collects reward {j}, not its approach target "
                    f"{s['target'] if s['mode'] == 'B' else '(Mode A)'} (collect: picked)")
        elif mode == "arrival" and not is_target:
            # checked at the end: a reward collected with the target, same moment
            s.setdefault("extra", []).append(i)
        if not (j in self.collected):
            self.collected[j] = i
        s["collects"].append(i)
        if is_target:
            s.setdefault("target_t", []).append(t)
            # the look is at the end of the collection's step (a path pick-up timed on a
            # step boundary may be that step's start: the next boundary then)
            amb = m.collect == "path" and self.on_step(t) and round(t * self.rate) == e["step"]
            s["need_look"] = ("collect", t, (e["step"], e["step"] + 1) if amb else (e["step"],))
            s["target"] = None
            self.close_approach(s, t, "collect")
            if mode == "arrival":
                within, dd = self.alive_within(e["p"], m.c, EDGE)
                s["arrival_check"] = (i, e["p"].copy(), within)
        # approaches of the others to this reward are cut
        for k2, s2 in enumerate(st):
            if k2 != k and s2["mode"] == "B" and s2["target"] == j and not s2["ended"]:
                s2["cut"] = (t, i, k)
                s2["target"] = None
                self.close_approach(s2, t, "cut")

    def check_arrival_group(self, m, s, upto_i):
        ac = s.pop("arrival_check", None)
        if ac is None:
            return
        i0, p, within = ac
        got = {self.E[q]["reward"] for q in s["collects"] if abs(self.E[q]["t"] - self.E[i0]["t"]) <= 1e-12}
        for j in within:
            self.ck(j in got, "events.csv", self.E[i0]["line"], "collect-missed",
                    f"member {m.k} arrives at t={self.E[i0]['ts']} within c of reward {j} "
                    f"({f6(self.dist(p, j))} m) and does not collect it (collect: arrival)")

    def ev_mode_forage(self, m, s, e, i, st):
        t = e["t"]
        self.check_arrival_group(m, s, i)
        self.ck(s["mode"] == "B", "events.csv", e["line"], "sequence",
                f"member {m.k}: mode_forage in Mode A")
        self.look_trigger(m, s, e, "mode_forage")
        within, d = self.alive_within(e["p"], m.rd, EDGE)
        self.ck(not within, "events.csv", e["line"], "forage-in-range",
                lambda: f"member {m.k} returns to Mode A with alive reward(s) {within[:5]} "
                        f"within r_d ({f6(min(d[j] for j in within))} m)")
        s["mode"] = "A"
        if s["b_open"] is not None:
            s["b_iv"].append((s["b_open"], t))
            s["b_open"] = None
        s["mf"].append(i)
        s["target"] = None

    def ev_end(self, m, s, e, i, st):
        self.check_arrival_group(m, s, i)
        self.ck(abs(e["t"] - self.T) <= POS, "events.csv", e["line"], "sequence",
                f"member {m.k}'s end at t={e['ts']}, trial time {self.T!r}")
        if s["cut"] is not None:
            self.check_cut(m, s, e, "end")
            s["cut"] = None
        self.close_approach(s, e["t"], "end")
        s["ended"] = True

    def ev_cluster_depleted(self, m, s, e, i, st):
        c = e["cluster"]
        idx = np.nonzero(self.Rcl == c)[0]
        done = all(int(j) in self.collected for j in idx)
        self.ck(done, "events.csv", e["line"], "cluster-summary",
                f"cluster_depleted of cluster {c} with rewards left")
        if done and len(idx):
            last = max(self.E[self.collected[int(j)]]["t"] for j in idx)
            self.ck(abs(last - e["t"]) <= 1e-12, "events.csv", e["line"], "cluster-summary",
                    f"cluster {c} depleted at t={e['ts']}, its last collect at t={last!r}")

    def ev_visit(self, m, s, e, i, st):
        self.ck(False, "events.csv", e["line"], "sequence", "a visit in destructive foraging")

    # ------------------------------------------------------------ traj modes
    def check_traj_mode(self):
        for k, m in enumerate(self.M):
            iv = m.state["b_iv"]
            if len(m.t) < 2:
                continue
            t = m.t[1:]
            if iv:
                A = np.array([a for a, b in iv])
                B = np.array([b for a, b in iv])
                inB = np.any((t[:, None] > A[None, :]) & (t[:, None] <= B[None, :] + 1e-12), axis=1)
            else:
                inB = np.zeros(len(t), bool)
            got = np.array([x == "collect" for x in m.mode[1:]])
            okm = np.array([x in ("collect", "forage") for x in m.mode[1:]])
            bad = np.nonzero((got != inB) | ~okm)[0]
            self.checks += len(t)
            for q in bad[:3]:
                r = q + 1
                self.v("trajectory.csv", m.lines[r], "traj-mode",
                       f"member {k}: row at t={m.t[r]!r} is `{m.mode[r]}`, expected "
                       f"`{'collect' if inB[q] else 'forage'}`")

    # ------------------------------------------------------------ missed / late
    def unprocessed_last(self, m):
        """Members that did not run their events of the final step (9b)."""
        failed = self.status in FAILURES
        return m.k > self.sb or (m.k == self.sb and failed)

    def check_missed(self):
        D = self.D
        for k, m in enumerate(self.M):
            a_start = not any(self.E[i]["kind"] == "mode_collect" and self.E[i]["t"] == 0.0
                              for i in m.events)
            if a_start and len(m.t):
                d = np.linalg.norm(self.RPd - m.P3[0][:D], axis=1)
                near = np.nonzero(d < m.rd - EDGE)[0]
                self.ck(len(near) == 0, "trajectory.csv", m.lines[0], "forage-in-range",
                        lambda: f"member {k} starts in Mode A with reward {int(near[0])} "
                                f"{f6(d[near[0]])} m away (r_d {m.rd})")
            if len(m.t) < 2:
                continue
            det_t = {round(self.E[i]["t"] * self.rate) for i in m.state["detects"]}
            skip_last = self.unprocessed_last(m)
            P = m.P3[:, :D]
            idx = [r for r in range(1, len(m.t)) if m.mode[r] == "forage"
                   and round(m.t[r] * self.rate) not in det_t
                   and not (skip_last and abs(m.t[r] - self.T) <= POS)]
            self.missed_rows(m, idx, m.rd, "missed-detection",
                             "forage row inside the r_d ball of reward {j} ({d} m), not "
                             "collected by then and not detected")
            # collect-late
            if m.collect == "path":
                idx = [r for r in range(1, len(m.t))
                       if not (skip_last and abs(m.t[r] - self.T) <= POS)]
                self.missed_rows(m, idx, m.c, "collect-late",
                                 "row within collect_radius of reward {j} ({d} m), not "
                                 "collected by then (collect: path)")
                # the pick-up is not later than one step after the first row within c
                for i in m.state["collects"]:
                    e = self.E[i]
                    j = e["reward"]
                    # A vehicle at rest does not move on its first step (docs/model.md 9b):
                    # a reward within c at the start is picked up by the second step's end.
                    at_start = (m.t == 0) & (e["t"] <= 2 * self.dt + 1e-9)
                    early = np.nonzero((m.t < e["t"] - self.dt - 1e-9) & ~at_start &
                                       (np.linalg.norm(P - self.RPd[j], axis=1) < m.c - EDGE))[0]
                    self.ck(len(early) == 0, "events.csv", e["line"], "collect-late",
                            lambda: f"member {k} picks up reward {j} at t={e['ts']}, but was "
                                    f"within c at t={m.t[early[0]]!r} (trajectory.csv:"
                                    f"{m.lines[early[0]]})")
            else:
                for (ia, j, t0, end) in m.state["approaches"]:
                    t1 = end[0] if end else self.T
                    sel = np.nonzero((m.t > t0 + 1e-12) & (m.t < t1 - 1e-12))[0]
                    if len(sel) == 0:
                        continue
                    d = np.linalg.norm(P[sel] - self.RPd[j], axis=1)
                    bad = np.nonzero(d < m.c - EDGE)[0]
                    self.checks += 1
                    if len(bad):
                        r = sel[bad[0]]
                        self.v("trajectory.csv", m.lines[r], "collect-late",
                               f"member {k} within c of its target {j} ({f6(d[bad[0]])} m) at "
                               f"t={m.t[r]!r}, collected only at t={t1!r} "
                               f"({end[1] if end else 'never'})")

    def missed_rows(self, m, idx, radius, rule, msg):
        if not idx:
            return
        idx = np.array(idx)
        P = m.P3[idx, :self.D]
        tt = m.t[idx]
        chunk = max(1, 2_000_000 // max(1, len(self.RPd)))
        reported = 0
        for a in range(0, len(idx), chunk):
            Pb, tb = P[a:a + chunk], tt[a:a + chunk]
            d = np.linalg.norm(Pb[:, None, :] - self.RPd[None, :, :], axis=2)
            alive = self.Rct[None, :] > tb[:, None] + 1e-12
            hit = (d < radius - EDGE) & alive
            self.checks += len(Pb)
            for r, j in zip(*np.nonzero(hit)):
                reported += 1
                if reported > 5:
                    break
                self.v("trajectory.csv", m.lines[idx[a + r]], rule,
                       f"member {m.k} at t={tb[r]!r}: " + msg.format(j=j, d=f6(d[r, j])))

    # ------------------------------------------------------------ flights
    def check_flights(self):
        D = self.D
        mx = int(g(self.W, "stop.max_flights", 10 ** 12))
        gt = g(self.W, "navigation.source", "ground_truth") == "ground_truth"
        mode_a = 0.0
        for k, m in enumerate(self.M):
            s = m.state
            fl = m.flights
            mf_t = [self.E[i]["t"] for i in s["mf"]]
            starts_ok = set()
            a_at_start = not any(self.E[i]["kind"] == "mode_collect" and self.E[i]["t"] == 0.0
                                 for i in m.events)
            det = [self.E[i] for i in s["detects"]]
            di = 0
            end_e = self.E[m.end] if m.end is not None else None
            failed = m.status in FAILURES
            prev = None
            for n_, f in enumerate(fl):
                ln = f["line"]
                mode_a += f["el"]
                self.ck(f["index"] == n_, "flights.csv", ln, "flight-index",
                        f"member {k}'s flight index {f['index']}, expected {n_}")
                if prev is not None:
                    self.ck(f["t0"] >= prev["t0"], "flights.csv", ln, "flight-index",
                            f"member {k}'s flight starts at {f['t0']!r} before the previous one")
                self.ck(f["end"] in ENDS, "flights.csv", ln, "flight-index",
                        f"flight end {f['end']!r}")
                # start on the path
                r = self.row_at(m, f["t0"])
                if self.ck(r is not None, "flights.csv", ln, "flight-start",
                           f"member {k}'s flight at t={f['t0']!r} has no trajectory row"):
                    dd = float(np.linalg.norm(m.P3[r][:D] - f["x0"][:D]))
                    self.ck(dd <= POS, "flights.csv", ln, "flight-start",
                            f"member {k}'s flight starts at {f['x0'][:D].round(9).tolist()}, its row "
                            f"(trajectory.csv:{m.lines[r]}) at {m.P3[r][:D].round(9).tolist()}")
                if D == 2:
                    self.ck(f["x0"][2] == 0 and f["gd"][2] == 0 and f["cd"][2] == 0,
                            "flights.csv", ln, "flight-start", "2D flight with a z component")
                # why it starts
                why = (f["t0"] == 0.0 and a_at_start and n_ == 0) or \
                      any(abs(f["t0"] - x) <= 1e-12 for x in mf_t) or \
                      (prev is not None and prev["end"] in ("completed", "boundary")
                       and np.linalg.norm(prev["x0"][:D] + prev["gd"][:D] - f["x0"][:D]) <= POS)
                self.ck(why, "flights.csv", ln, "flight-start",
                        f"member {k}'s flight {n_} at t={f['t0']!r} starts neither at t = 0, at a "
                        f"mode_forage nor where a completed/boundary flight ended")
                endp = f["x0"][:D] + f["gd"][:D]
                used = False
                if f["end"] == "detection":
                    if self.ck(di < len(det), "flights.csv", ln, "flight-end",
                               f"member {k}: more detection flights than detects"):
                        e = det[di]
                        di += 1
                        used = True
                        self.ck(e["t"] >= f["t0"] and np.linalg.norm(endp - e["p"]) <= POS,
                                "flights.csv", ln, "flight-end",
                                f"member {k}'s detection flight ends at {endp.round(9).tolist()}, "
                                f"its detect (events.csv:{e['line']}) at {e['p'].round(9).tolist()}")
                elif f["end"] in ("completed", "boundary"):
                    nxt = fl[n_ + 1] if n_ + 1 < len(fl) else None
                    if nxt is None and self.status == "max_flights" and k == self.sb:
                        # the flight that reached max_flights ends the trial at its end
                        self.ck(len(fl) == mx and end_e is not None and
                                np.linalg.norm(endp - end_e["p"]) <= POS, "flights.csv", ln,
                                "flight-end",
                                f"member {k} stopped the trial at max_flights {mx} with "
                                f"{len(fl)} flights, its last ending at {endp.round(9).tolist()}, "
                                f"its `end` at {end_e['p'].round(9).tolist() if end_e else None}")
                    else:
                        self.ck(nxt is not None and np.linalg.norm(nxt["x0"][:D] - endp) <= POS,
                                "flights.csv", ln, "flight-end",
                                f"member {k}'s {f['end']} flight ends at {endp.round(9).tolist()}, "
                                f"the next flight starts "
                                + (f"at {nxt['x0'][:D].round(9).tolist()}" if nxt else "nowhere"))
                elif f["end"] in ("stopped", "failed"):
                    self.ck(n_ == len(fl) - 1, "flights.csv", ln, "flight-end",
                            f"member {k}'s {f['end']} flight is not its last")
                    if end_e is not None:
                        self.ck(np.linalg.norm(endp - end_e["p"]) <= POS, "flights.csv", ln,
                                "flight-end",
                                f"member {k}'s {f['end']} flight ends at {endp.round(9).tolist()}, its "
                                f"`end` at {end_e['p'].round(9).tolist()}")
                    self.ck((f["end"] == "failed") == failed, "flights.csv", ln, "flight-end",
                            f"member {k} ({m.status}) has a last flight `{f['end']}`")
                # lengths
                gl = float(np.linalg.norm(f["gd"][:D]))
                self.ck(f["el"] >= gl - POS, "flights.csv", ln, "flight-length",
                        f"executed_length {f['el']!r} < |ground_d| {gl!r}")
                if gt:
                    self.ck(np.linalg.norm(f["cd"] - f["gd"]) <= POS, "flights.csv", ln,
                            "flight-length",
                            "commanded_d != ground_d on ground-truth navigation")
                t1 = None
                if f["end"] == "detection" and used:
                    t1 = det[di - 1]["t"]
                elif f["end"] in ("completed", "boundary") and n_ + 1 < len(fl):
                    t1 = fl[n_ + 1]["t0"]
                elif f["end"] in ("stopped", "failed"):
                    t1 = self.T
                if t1 is not None:
                    L = self.path_len_until(m, t1, D) - self.path_len_until(m, f["t0"], D)
                    self.smax("max_flight_len_excess", (f["el"] - L) / max(L, 1e-9) if L > 1 else 0)
                    self.ck(L - 1e-6 <= f["el"] <= L * (1 + FLEN_REL) + FLEN_ABS, "flights.csv", ln,
                            "flight-length",
                            f"member {k}'s executed_length {f6(f['el'])} m, its rows' chord over the "
                            f"flight {f6(L)} m")
                prev = f
            self.ck(di == len(det), "flights.csv", None, "flight-end",
                    f"member {k} has {len(det)} detects but {di} detection flights")
            # a Mode A start and every mode_forage start a flight
            if a_at_start:
                self.ck(any(f["t0"] == 0.0 for f in fl), "flights.csv", None, "flight-start",
                        f"member {k} starts in Mode A but has no flight at t = 0")
            for i in s["mf"]:
                e = self.E[i]
                self.ck(any(abs(f["t0"] - e["t"]) <= 1e-12 for f in fl) or abs(e["t"] - self.T) <= POS,
                        "events.csv", e["line"], "flight-start",
                        f"member {k}'s mode_forage at t={e['ts']} starts no flight")
            in_a = s["mode"] == "A" and s["detected"] is None
            lastend = fl[-1]["end"] if fl else None
            allowed = {"stopped", "failed"}
            if self.status == "max_flights" and k == self.sb:
                allowed |= {"completed", "boundary"}
            if in_a:
                self.ck(lastend in allowed, "flights.csv", fl[-1]["line"] if fl else None,
                        "flight-end",
                        f"member {k} ends in Mode A, its last flight ends {lastend!r}")
            elif s["mode"] == "A":
                # stopped at the detection itself (all_clusters_found registers there)
                self.ck(lastend == "detection", "flights.csv", fl[-1]["line"] if fl else None,
                        "flight-end",
                        f"member {k} ends on a detection, its last flight ends {lastend!r}")
            self.ck(len(fl) <= mx, "flights.csv", None, "status",
                    f"member {k} has {len(fl)} flights, above max_flights {mx}")
            if self.status == "max_flights" and k == self.sb:
                self.ck(len(fl) == mx, "flights.csv", None, "status",
                        f"stopped_by {k} ended the trial at max_flights {mx} with {len(fl)} flights")
        self.mode_a = mode_a

    # ------------------------------------------------------------ contact
    def check_contact(self):
        r2 = 2 * self.rc
        n = self.n
        # crash pair from the summary
        hits = {}
        for k, m in enumerate(self.M):
            if m.failure and HIT.match(m.failure):
                mm = HIT.match(m.failure)
                hits[k] = (int(mm.group(1)), float(mm.group(2)))
            elif m.failure and "member" in m.failure:
                self.ck(False, "summary.json", None, "crash-pair",
                        f"member {k}'s failure {m.failure!r} does not read "
                        "`crashed: hit member K at S m/s`")
        pair = None
        for k, (o, S) in hits.items():
            ok = 0 <= o < n and o != k and o in hits and hits[o][0] == k and \
                abs(hits[o][1] - S) <= 1e-9 and self.M[k].status == "crashed" and \
                self.M[o].status == "crashed"
            self.ck(ok, "summary.json", None, "crash-pair",
                    f"member {k} ({self.M[k].status}) failed `{self.M[k].failure}`, but member {o} "
                    + (f"is `{self.M[o].status}` with failure {self.M[o].failure!r}"
                       if 0 <= o < n else "does not exist"))
            self.ck(S >= 0, "summary.json", None, "crash-pair", f"negative closing speed {S}")
        if hits:
            self.ck(len(hits) == 2 and self.status == "crashed", "summary.json", None, "crash-pair",
                    f"{len(hits)} members failed on a member contact (expected 2), trial status "
                    f"{self.status}")
            if len(hits) == 2:
                pair = tuple(sorted(hits))
        self.crash_pair = pair
        # rows: common log grid times and the final time
        keyed = []
        for m in self.M:
            lt = m.t * self.log_rate
            on = (np.abs(lt - np.round(lt)) <= 1e-6) | (np.abs(m.t - self.T) <= POS)
            keyed.append({round(m.t[r] * self.rate): r for r in np.nonzero(on)[0]})
        minsep = math.inf
        for a in range(n):
            for b in range(a + 1, n):
                common = sorted(set(keyed[a]) & set(keyed[b]))
                if not common:
                    continue
                ra = np.array([keyed[a][s] for s in common])
                rb = np.array([keyed[b][s] for s in common])
                Pa, Pb = self.M[a].P3[ra], self.M[b].P3[rb]
                d = np.linalg.norm(Pa - Pb, axis=1)
                crashed = pair == (a, b)
                last_step = round(self.T * self.rate)
                mask = np.ones(len(common), bool)
                if crashed:
                    mask[np.array(common) == last_step] = False
                bad = np.nonzero((d < r2 - 1e-6) & mask)[0]
                self.checks += len(common)
                if mask.any():
                    minsep = min(minsep, float(d[mask].min()))
                for q in bad[:3]:
                    self.v("trajectory.csv", self.M[a].lines[ra[q]], "contact",
                           f"members {a} and {b} are {f6(d[q])} m apart at t={common[q] / self.rate:g}"
                           f" (< 2 collision_radius = {r2}) and the trial goes on / they are not "
                           f"the crashed pair")
                # between consecutive common rows
                if len(common) > 1:
                    U = Pa - Pb
                    A, B = U[:-1], U[1:]
                    W_ = B - A
                    ww = np.einsum("ij,ij->i", W_, W_)
                    u = np.where(ww > 0, np.clip(-np.einsum("ij,ij->i", A, W_) / np.where(ww > 0, ww, 1), 0, 1), 0)
                    dm = np.linalg.norm(A + u[:, None] * W_, axis=1)
                    mk = mask[1:] & mask[:-1]
                    if crashed:
                        mk[-1] = False
                    badi = np.nonzero((dm < r2 - INTERP_CONTACT) & mk)[0]
                    self.checks += len(dm)
                    for q in badi[:3]:
                        self.v("trajectory.csv", self.M[a].lines[ra[q + 1]], "contact",
                               f"members {a} and {b} pass {f6(dm[q])} m apart between t="
                               f"{common[q] / self.rate:g} and {common[q + 1] / self.rate:g} "
                               f"(< 2 collision_radius = {r2}) without a crash")
        self.stats["min_separation"] = minsep if math.isfinite(minsep) else 0.0
        if pair is not None:
            a, b = pair
            S = hits[a][1]
            ma, mb = self.M[a], self.M[b]
            if len(ma.t) and len(mb.t):
                d = float(np.linalg.norm(ma.P3[-1] - mb.P3[-1]))
                lo = r2 - 2 * S * self.dt - PEN
                self.ck(lo <= d <= r2 + CONTACT_TOL and abs(ma.t[-1] - self.T) <= POS and
                        abs(mb.t[-1] - self.T) <= POS, "trajectory.csv", ma.lines[-1], "crash-pair",
                        f"crashed members {a} and {b} end {f6(d)} m apart (touching: "
                        f"[{f6(lo)}, {f6(r2 + CONTACT_TOL)}])")
                self.stats["crash_gap"] = max(self.stats["crash_gap"], abs(d - r2))
                # closing speed from the last common row before the crash step
                ka = {round(t * self.rate): r for r, t in enumerate(ma.t)}
                kb = {round(t * self.rate): r for r, t in enumerate(mb.t)}
                last = round(self.T * self.rate)
                cs = sorted(s for s in set(ka) & set(kb) if s < last)
                if cs:
                    s0 = cs[-1]
                    va, vb = ma.V[ka[s0]], mb.V[kb[s0]]
                    nrm = ma.P3[-1] - mb.P3[-1]
                    nrm = nrm / max(np.linalg.norm(nrm), 1e-12)
                    est = float(-np.dot(va - vb, nrm))
                    gap = self.T - s0 / self.rate
                    tol = 0.05 + 30.0 * gap
                    self.smax("max_close_err", abs(est - S))
                    self.ck(abs(est - S) <= tol, "summary.json", None, "crash-pair",
                            f"closing speed {S} m/s, but members {a} and {b} closed at {f6(est)} "
                            f"m/s {f6(gap)} s before (tolerance {f6(tol)})")

    # ------------------------------------------------------------ status
    def check_status(self):
        S, W = self.S, self.W
        st = self.status
        self.ck(st in STATUSES, "summary.json", None, "status", f"status {st!r}")
        self.ck(self.on_step(self.T), "summary.json", None, "status",
                f"time {self.T!r} is not a physics step")
        mt = float(g(W, "stop.max_time"))
        self.ck(self.T <= mt + self.dt / 2, "summary.json", None, "status",
                f"time {self.T} beyond max_time {mt}")
        if st == "max_time":
            self.ck(abs(self.T - mt) <= self.dt / 2, "summary.json", None, "status",
                    f"max_time at t={self.T}, max_time {mt}")
        self.ck(0 <= self.sb < self.n, "summary.json", None, "status",
                f"stopped_by {self.sb} outside the team")
        when = g(W, "stop.when", "all_collected")
        ncol = len(self.collected)
        if st == "completed" and when == "all_collected":
            self.ck(ncol == len(self.R), "summary.json", None, "status",
                    f"completed with {ncol}/{len(self.R)} rewards collected")
            if ncol and ncol == len(self.R):
                li = max(self.collected.values(), key=lambda i: (self.E[i]["t"], i))
                le = self.E[li]
                self.ck(self.step_of(le["t"]) == round(self.T * self.rate), "summary.json", None,
                        "status", f"completed at t={self.T}, last collect at t={le['ts']}")
                self.ck(le["agent"] == self.sb, "summary.json", None, "status",
                        f"stopped_by {self.sb}, but member {le['agent']} collected the last reward "
                        f"(events.csv:{le['line']})")
        if st == "completed" and when == "all_clusters_found":
            nc = len(S.get("clusters", []))
            self.ck(len(self.found) == nc, "summary.json", None, "status",
                    f"completed with {len(self.found)}/{nc} clusters found")
            if self.found:
                li = max(self.found.values())
                le = self.E[li]
                # model 9: stops at the registration of the last cluster
                self.ck(abs(le["t"] - self.T) <= POS and le["agent"] == self.sb, "summary.json",
                        None, "status",
                        f"all_clusters_found: the last cluster is registered at t={le['ts']} by "
                        f"member {le['agent']}, the trial stops at {self.T!r} by {self.sb}")
        if st != "completed" and when == "all_collected" and len(self.R):
            self.ck(ncol < len(self.R), "summary.json", None, "status",
                    f"status {st} with every reward collected")
        failed = [m.k for m in self.M if m.status in FAILURES or m.failure]
        if st in FAILURES:
            self.ck(len(failed) >= 1 and all(self.M[k].status == st and self.M[k].failure
                                              for k in failed), "summary.json", None, "status",
                    f"trial {st}, failed members {failed} with statuses "
                    f"{[self.M[k].status for k in failed]}")
            for m in self.M:
                if m.k not in failed:
                    self.ck(m.status == "stopped" and not m.failure, "summary.json", None, "status",
                            f"member {m.k} status {m.status!r} (failure {m.failure!r}), expected "
                            f"`stopped` after another's failure")
            if failed:
                self.ck(self.sb == min(failed), "summary.json", None, "status",
                        f"stopped_by {self.sb}, but the first failed member in the order is "
                        f"{min(failed)}")
                top = S.get("failure") or ""
                fm = self.M[self.sb].failure or ""
                self.ck(bool(fm) and top.endswith(fm) and f"member {self.sb}" in top,
                        "summary.json", None, "status",
                        f"summary failure {top!r} is not member {self.sb}'s {fm!r}")
        else:
            for m in self.M:
                self.ck(m.status == st and not m.failure, "summary.json", None, "status",
                        f"member {m.k} status {m.status!r} (failure {m.failure!r}), trial {st}")
            self.ck(not S.get("failure"), "summary.json", None, "status",
                    f"failure {S.get('failure')!r} on a {st} trial")
        # last step
        last = round(self.T * self.rate)
        for i, e in enumerate(self.E):
            if e["kind"] == "end" or self.step_of(e["t"]) != last:
                continue
            m = self.M[e["agent"]]
            if st in FAILURES or st in ("completed", "max_flights"):
                self.ck(not self.unprocessed_last(m) or (st != "crashed" and st not in FAILURES
                                                         and m.k == self.sb),
                        "events.csv", e["line"], "last-step",
                        f"member {m.k}'s {e['kind']} at the final step (t={e['ts']}), but member "
                        f"{self.sb}'s {'failure' if st in FAILURES else 'completion'} ended the "
                        f"trial on it" + (" and it comes later in the order" if m.k > self.sb else ""))

    # ------------------------------------------------------------ summary
    def check_summary(self):
        S = self.S
        mem = S["team"]["members"]

        def eq(a, b, rel=REL, abs_=1e-9):
            return a is not None and b is not None and abs(a - b) <= abs_ + rel * max(abs(a), abs(b))

        tot = {key: sum(m.get(key, 0) for m in mem) for key in
               ("distance", "visits", "flights", "rewards_collected")}
        for key, val in tot.items():
            self.ck(eq(S.get(key), val), "summary.json", None, "summary-total",
                    f"{key} {S.get(key)!r}, members' sum {val!r}")
        dist = S.get("distance") or 0
        self.ck(eq(S.get("efficiency"), S.get("visits", 0) / dist if dist else 0.0), "summary.json",
                None, "summary-total",
                f"efficiency {S.get('efficiency')!r} != visits / distance")
        self.ck(S.get("visits") == sum(1 for e in self.E if e["kind"] == "collect"),
                "summary.json", None, "summary-total",
                f"visits {S.get('visits')} but events.csv has "
                f"{sum(1 for e in self.E if e['kind'] == 'collect')} collects")
        self.ck(S.get("rewards_collected") == len(self.collected) ==
                int(np.sum(np.isfinite(self.Rct))), "summary.json", None, "rewards-csv",
                f"rewards_collected {S.get('rewards_collected')}, distinct collected rewards in "
                f"events {len(self.collected)}, in rewards.csv {int(np.sum(np.isfinite(self.Rct)))}")
        # never-collected rewards have no time
        stray = [j for j in range(len(self.R)) if self.Rct_s[j] != "" and j not in self.collected]
        self.ck(not stray, "rewards.csv", (stray[0] + 2) if stray else None, "rewards-csv",
                f"{len(stray)} rewards with a collected_time and no collect event")
        fl = S.get("flight_lengths", {})
        self.ck(fl.get("count") == len(self.F) == S.get("flights"), "summary.json", None,
                "summary-total",
                f"flights {S.get('flights')}, flight_lengths.count {fl.get('count')}, flights.csv "
                f"{len(self.F)} rows")
        self.ck(eq(fl.get("mode_a_distance"), self.mode_a), "summary.json", None, "summary-total",
                f"mode_a_distance {fl.get('mode_a_distance')!r}, sum of executed lengths "
                f"{self.mode_a!r}")
        if len(self.F):
            self.ck(eq(fl.get("mean_executed_length"), self.mode_a / len(self.F)), "summary.json",
                    None, "summary-total",
                    f"mean_executed_length {fl.get('mean_executed_length')!r}")
        steps = round(self.T * self.rate)
        ps = S.get("physics_steps")
        self.ck(ps is not None and abs(ps - self.n * steps) <= self.n, "summary.json", None,
                "summary-total",
                f"physics_steps {ps}, expected size x time x rate = {self.n * steps}")
        # maxima over rows
        te = max((float(m.te.max()) for m in self.M if len(m.te)), default=0.0)
        self.ck(S.get("max_tracking_error", 0) >= te * (1 - 1e-5) - 1e-9, "summary.json", None,
                "summary-total",
                f"max_tracking_error {S.get('max_tracking_error')} below a row's {te}")
        tilt = 0.0
        for m in self.M:
            if len(m.Q):
                q = m.Q / np.linalg.norm(m.Q, axis=1)[:, None]
                cz = np.clip(1 - 2 * (q[:, 1] ** 2 + q[:, 2] ** 2), -1, 1)
                tilt = max(tilt, float(np.degrees(np.arccos(cz)).max()))
        self.ck(S.get("max_tilt", 0) >= tilt - 1e-3, "summary.json", None, "summary-total",
                f"max_tilt {S.get('max_tilt')} below a row's tilt {tilt:.6g} deg")
        # per member
        D = self.D
        for k, m in enumerate(self.M):
            mm = mem[k]
            nc = len(m.state["collects"])
            self.ck(mm.get("visits") == nc and mm.get("rewards_collected") == nc, "summary.json",
                    None, "summary-member",
                    f"member {k} visits {mm.get('visits')}, rewards_collected "
                    f"{mm.get('rewards_collected')}, its collect events {nc}")
            self.ck(mm.get("flights") == len(m.flights), "summary.json", None, "summary-member",
                    f"member {k} flights {mm.get('flights')}, flights.csv has {len(m.flights)}")
            md = mm.get("distance", 0.0)
            self.ck(eq(mm.get("efficiency"), (mm.get("visits", 0) / md) if md else 0.0),
                    "summary.json", None, "summary-member", f"member {k} efficiency")
            if len(m.t):
                L = self.path_len_until(m, self.T + 1.0, D)
                L3 = self.path_len_until(m, self.T + 1.0, 3)
                self.smax("max_dist_rel", (md - L) / md if md > 0 else 0)
                self.ck(L - 1e-6 <= md <= L3 * (1 + DIST_REL) + DIST_ABS, "summary.json", None,
                        "summary-member",
                        f"member {k} distance {f6(md)} m, its rows' polyline {f6(L)} m")

    # ------------------------------------------------------------ clusters
    def check_clusters(self):
        S = self.S
        cl = S.get("clusters", [])
        order = []
        for ci, c in enumerate(cl):
            idx = [int(j) for j in np.nonzero(self.Rcl == ci)[0]]
            col = [self.collected[j] for j in idx if j in self.collected]
            self.ck(c.get("collected") == len(col), "summary.json", None, "cluster-summary",
                    f"cluster {ci} collected {c.get('collected')}, events {len(col)}")
            if col:
                fi = min(col, key=lambda i: (self.E[i]["t"], i))
                fe = self.E[fi]
                self.ck(c.get("first_collection_time") is not None and
                        abs(c["first_collection_time"] - fe["t"]) <= 1e-12 * max(1, fe["t"]),
                        "summary.json", None, "cluster-summary",
                        f"cluster {ci} first_collection_time {c.get('first_collection_time')}, first "
                        f"collect at t={fe['ts']}")
                L, L3 = self.path_bounds(self.M[fe["agent"]], fe)
                fcd = c.get("first_collection_distance")
                self.ck(fcd is not None and L - 1e-6 <= fcd <= L3 * (1 + DIST_REL) + DIST_ABS,
                        "summary.json", None, "cluster-summary",
                        f"cluster {ci} first_collection_distance {fcd}, member {fe['agent']}'s "
                        f"path then {f6(L)} m")
            else:
                self.ck(c.get("first_collection_time") is None, "summary.json", None,
                        "cluster-summary", f"cluster {ci} has a first_collection_time and no collect")
            if idx and len(col) == len(idx):
                last = max(self.E[i]["t"] for i in col)
                self.ck(c.get("depleted_time") is not None and abs(c["depleted_time"] - last) <= 1e-12 * max(1, last),
                        "summary.json", None, "cluster-summary",
                        f"cluster {ci} depleted_time {c.get('depleted_time')}, last collect {last!r}")
            else:
                self.ck(c.get("depleted_time") is None, "summary.json", None, "cluster-summary",
                        f"cluster {ci} depleted_time {c.get('depleted_time')} with rewards left")
            nd = sum(1 for e in self.E if e["kind"] == "cluster_depleted" and e["cluster"] == ci)
            self.ck(nd == (1 if idx and len(col) == len(idx) else 0), "events.csv", None,
                    "cluster-summary", f"cluster {ci} has {nd} cluster_depleted events")
            fi = self.found.get(ci)
            if fi is None:
                self.ck(c.get("first_member") == -1 and c.get("first_detection_time") is None,
                        "summary.json", None, "cluster-found",
                        f"cluster {ci} never found, but first_member {c.get('first_member')}, "
                        f"first_detection_time {c.get('first_detection_time')}")
            else:
                fe = self.E[fi]
                self.ck(c.get("first_member") == fe["agent"], "summary.json", None, "cluster-found",
                        f"cluster {ci} first_member {c.get('first_member')}, its cluster_found "
                        f"(events.csv:{fe['line']}) is member {fe['agent']}'s")
                self.ck(c.get("first_detection_time") is not None and
                        abs(c["first_detection_time"] - fe["t"]) <= 1e-12 * max(1, fe["t"]),
                        "summary.json", None, "cluster-found",
                        f"cluster {ci} first_detection_time {c.get('first_detection_time')}, "
                        f"cluster_found at t={fe['ts']}")
                L, L3 = self.path_bounds(self.M[fe["agent"]], fe)
                fdd = c.get("first_detection_distance")
                self.ck(fdd is not None and L - 1e-6 <= fdd <= L3 * (1 + DIST_REL) + DIST_ABS,
                        "summary.json", None, "cluster-summary",
                        f"cluster {ci} first_detection_distance {fdd}, member {fe['agent']}'s "
                        f"path then {f6(L)} m")
                order.append((fi, ci))
        want = [ci for _, ci in sorted(order)]
        self.ck(S.get("arrival_order") == want, "summary.json", None, "cluster-found",
                f"arrival_order {S.get('arrival_order')}, cluster_found order {want}")


def main(argv):
    stats = False
    mpr = 25
    dirs = []
    i = 0
    while i < len(argv):
        a = argv[i]
        if a == "--stats":
            stats = True
        elif a == "--max-per-rule":
            i += 1
            mpr = int(argv[i])
        elif a.startswith("-"):
            print(__doc__.split("\n\n")[1], file=sys.stderr)
            return 2
        else:
            dirs.append(a)
        i += 1
    if not dirs:
        print("usage: audit_fleet.py [--stats] [--max-per-rule N] RUN_DIR [RUN_DIR...]",
              file=sys.stderr)
        return 2
    tot_v = tot_c = tot_e = 0
    malformed = False
    agg = defaultdict(float)
    for d in dirs:
        try:
            a = Audit(d, mpr)
            viol, checks, st = a.run()
        except Malformed as e:
            print(f"{d}: malformed: {e}")
            malformed = True
            continue
        for line in viol:
            print(line)
        nv = sum(a.per_rule.values())
        tot_v += nv
        tot_c += checks
        tot_e += int(st["events"])
        for key, val in st.items():
            if key in ("events", "cuts", "collects", "detects", "approaches", "rows_outside_arena"):
                agg[key] += val
            elif key == "min_separation":
                agg[key] = min(agg.get(key, math.inf), val) if val else agg.get(key, math.inf)
            else:
                agg[key] = max(agg[key], val)
        if stats:
            rules = ", ".join(f"{r} {c}" for r, c in sorted(a.per_rule.items()))
            print(f"  {d}: {a.status} t={a.T:g} n={a.n} events {int(st['events'])} checks {checks}"
                  f" violations {nv}" + (f" ({rules})" if rules else ""))
    if stats:
        print("  stats " + ", ".join(f"{k} {v:.4g}" for k, v in sorted(agg.items())))
    if agg.get("rows_outside_arena"):
        print(f"audit_fleet note (not a violation) {int(agg['rows_outside_arena'])} rows outside "
              f"the arena, up to {agg['max_outside_arena']:.3g} m past a wall (docs/model.md 7 "
              f"calls outside the arena lost_control; see traj-arena)")
    print(f"audit_fleet: {len(dirs)} folders, {tot_e} events, {tot_c} checks, {tot_v} violations")
    if malformed:
        return 2
    return 1 if tot_v else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
