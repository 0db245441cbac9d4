#!/usr/bin/python3
"""Independent brute-force auditor of levysim *team* run folders (docs/model.md 9a).

    audit_team.py RUN_DIR [RUN_DIR...]
    audit_team.py --solo SOLO_DIR TEAM_DIR     (NDF: member 0 flies the solo path)

Prints one line per violation, `DIR/FILE:LINE: RULE: what`, then a summary line
`audit_team: N folders, M checks, K violations`. Exit status: 0 clean, 1 violations,
2 a malformed folder or a world outside this audit's scope. Importable:
`audit(run_dir) -> (violations, checks, stats)` (raises `Malformed`).

Written from docs/model.md and the README only (no simulator source, no C++ test).
Each member's path is rebuilt from its own trajectory.csv rows, the events are
replayed in file order (the order in which the team's moves happened: "each move's
rows when it ends"), and every geometric claim is re-derived by brute force (every
path piece against every reward, numpy).

Scope
-----
The idealized searcher (agent.type kinematic) without obstacles and without drift,
destructive or non-destructive foraging, search.collect picked, arrival or path (per
member; path in DF only, as levysim refuses it in NDF), any policy
levy/brownian/ballistic, boundary truncate/reflect/periodic, 2D and 3D, team of any
size (size 1 is audited by the same rules). Anything else exits 2 ("scope").

Rules (the RULE names printed)
------------------------------
Files and team
  malformed-team   team.size, team.members, agents 0..size-1; every agent column
                   in range (exit 2: the folder is malformed).
  member-missing   each member has trajectory rows (and events).
  team-start       starts: team.starts[k] if given; else within team.spread of start
                   and inside the arena if spread > 0; else start. Trajectory's
                   first row of each member at t = 0 at its start.
Trajectory (per member, its own rows)
  traj-order       rows in time order.
  traj-speed       every segment flown at the member's own search.speed
                   (team.members[k].search overrides the world's).
  traj-jump        a zero-duration step is a periodic wrap (opposite faces) or none.
  traj-arena       every vertex inside the arena.
  traj-end         the member's last row is at the trial's `time`.
  traj-mode        collect-mode segments lie inside the member's approaches and
                   forage-mode segments inside its flights.
Events
  event-order      events.csv in time order (whole file), and per member.
  event-position   every event's x,y,z is its member's position at t (own polyline).
  event-reward     reward/cluster columns valid and consistent with rewards.csv.
  sequence         per member: Mode A -> detect -> [cluster_found] -> mode_collect
                   -> approach -> collect(s)/visit -> look again (approach or
                   mode_forage at the same moment) ...; Mode B at t = 0 without a
                   detect only when a reward is within r_d of the start; one `end`
                   per member at `time`, nothing after it.
  detect-dead      a detection only of a reward alive (DF: not collected by anyone
                   before, in queue order) ...
  detect-hidden    ... and, NDF, not hidden for that member (visited by it and not
                   yet left farther than r_o; other members' visits hide nothing).
  detect-distance  the member is exactly r_d from the detected reward.
  missed-detection no forage segment of a member enters (strictly) the r_d ball of
                   a reward available to it at that moment (alive / not hidden).
  forage-in-range  at a mode_forage, at the start in Mode A and at every flight's
                   start no available reward lies within r_d of the member.
  approach-dead    an approach never targets a reward already collected ...
  approach-hidden  ... nor, NDF, one hidden for that member;
  approach-range   the target lies within r_d where the approach starts; the first
                   approach after a detect is to the detected reward.
  approach-path    the approach flies straight at the target (nearest image) at the
                   member's speed, every vertex on that line, in collect mode, and
                   ends where it should: c short of the target (DF; not moving when
                   already within c), on the target (NDF), at the moment
                   t0 + (d0 - c) / v (or t0 + d0 / v); or earlier only when cut.
  approach-cut     an approach whose target another member collects (on arrival or
                   picked up on the way) stops at that moment, where it is
                   (d0 - v (tc - t0) from the target), collects nothing there, and the
                   member's next event is at that moment (a look again: approach or
                   mode_forage).
  collect-twice    every reward collected at most once (DF); under path, a pick-up of
                   a reward another member took first is this rule's.
  collect-distance every collection by a member within its collect_radius of the
                   reward at that moment (its own polyline).
  collect-target   `picked`: only the approach target; `arrival`: the target and
                   alive rewards within c of the arrival point; no collect without
                   an approach. `path`: the target on arrival; every other collect of
                   the member is a pick-up on the way (either mode), held to:
  pickup-entry     a pick-up is where and when the member's path (its trajectory
                   rows, straight at its speed, from t = 0, both modes) first comes
                   within c of the reward: its time between the first moments within
                   c + POS and c - POS, and the member c from the reward (unless it
                   stood within c at its start: then at t = 0, within c).
  pickup-missed    `path`: no member's path enters (to c - POS) the c ball of a reward
                   alive at that moment without collecting it then: every such reward
                   is collected by then (by that member, or by another first: then it
                   is not taken), unless the trial ends within TT.
  collect-missed   `arrival`: every alive reward within c of the arrival point is
                   collected there by that member.
  ndf-remove       NDF: no `collect` event (members remove nothing); a visit is
                   on the reward (distance 0).
Flights (per member)
  flight-index     indices 0..n-1 in order; t_start in time order.
  flight-path      x0 is the member's position at t_start; the forage path from
                   t_start for executed_length (at its speed) is in forage mode;
                   executed <= commanded; `completed` => executed == commanded;
                   `detection` <=> a detect of that member at the flight's end;
                   `boundary` ends on a wall (truncate); `stopped` ends at `time`;
                   no `obstacle`/`failed`; truncate: ground_d = end - start =
                   commanded_d (no drift).
  flight-sequence  flights start at 0 (Mode A start), at every mode_forage and at
                   the end of every completed/boundary flight, and nowhere else.
Summary
  summary-total    distance, flights, visits, rewards_collected equal the sums over
                   team.members; efficiency = visits / distance (team and member);
                   flight_lengths.count, mode_a_distance, mean_executed_length.
  summary-member   each member's distance (its polyline length), flights (its
                   flights.csv rows), visits (its collect/visit events),
                   rewards_collected (DF its collects; NDF the rewards it visited
                   before any other member), status (the trial's).
  rewards-csv      rewards_total; indices; collected_time = first collect/visit;
                   rewards_collected = number collected/visited.
  status           status consistent with the stop rule: max_time => time =
                   max_time; completed => the rule met at `time` (every reward
                   collected / visited, or every cluster found) and not before;
                   max_flights => stopped_by has max_flights flights, its last one
                   ending at `time`; no member above max_flights; stopped_by the
                   member whose event completed the trial. `path`: a rule met by a
                   pick-up on the way is noticed at the next decision of any member
                   (the end of a move: a flight's end, an arrival, a cut), so
                   `time` is that moment (and the status is not completed when no
                   decision came before the stop); stopped_by the picker or a member
                   deciding then. A rule met by a target's collection on arrival is
                   met at that member's decision: `time` is that moment and
                   stopped_by that member, as under picked.
Clusters
  cluster-found    at most one cluster_found per cluster, at (first_detection_time,
                   first_member), of one of its rewards, alive/not hidden, within
                   r_d of that member, at a detect or look (approach / mode_forage /
                   t = 0) of that member; every found cluster has one.
  cluster-registration  at each detect the detected reward's cluster, and at every
                   look (t = 0, each approach that is not the first after a detect,
                   each look after a cut) every cluster with an available reward
                   within r_d of the looking member, is registered by then (so
                   first_detection_time is the earliest detection/sighting by any
                   member and first_member that member).
  cluster-summary  first_detection_distance = first_member's own path length then;
                   first_member -1 iff not found; collected, first_collection_time,
                   first_collection_distance (the collecting member's own path
                   length), depleted_time (last of its rewards, when all collected);
                   cluster_depleted events; arrival_order by first detection.
Cross-run (--solo)
  solo-path        NDF: member 0 of a team writes exactly the single searcher's
                   trajectory, flights and events (same seed; model 9a, Streams).

Tolerances (derived; one place)
-------------------------------
* POS = 1e-9 m, absolute, for every position the model makes exact: an event on the
  path, a detection at r_d, an arrival c short, a visit on the reward, approach
  vertices on their line, x0 of a flight. A double of magnitude <= 1e3 m carries
  ulp <= 1.1e-13 m; each of these quantities is a handful of operations away from the
  stored numbers, so our and levysim's rounding stay below ~1e-12 m (measured on the
  runs of audit_team_test.sh, printed with --stats: |d - r_d| at detects <= 4.4e-13 m,
  |d - c| at arrivals <= 9.3e-15 m, | |segment| - v dt | <= 4.6e-13 m, event
  positions identical to the path's (0 m); every injected fault is >= 1e-3 m, 6
  orders above POS; |d - c| at pick-ups <= 4.0e-13 m).
* TT(v) = POS / v + 4 ulp(time): the time to move POS at the member's speed, plus
  the rounding of a clock that has reached `time` (durations are differences of
  such clocks).
* Lengths against speed x duration: POS + v TT, per segment.
* Sums (distance, mode_a_distance over up to 1e6 segments): relative REL_SUM = 1e-9
  (a sum of n doubles is off by <= n eps |sum| ~ 1e-10 for n = 1e6), plus POS.
* Ambiguity bands: a reward within POS of a threshold (r_d, c, r_o) could be on
  either side for the model; such cases are never reported, either way. A reward
  collected within TT of the moment a member would detect it may or may not be seen.
* Periodic arenas: distances are minimum-image; path pieces are cut shorter than
  (L_min - 2 R_max) / 2 so that the image nearest a piece's midpoint is the only one
  that can come within R_max of it: "enters the r_d ball" is then exact.

Choices where docs/model.md is silent
-------------------------------------
* A `mode_forage` at `time` while an approach is unfinished closes the stopped Mode B
  (it is not a look, and not held to forage-in-range).
* `first_collection_distance` of a team: the collecting member's own path length, by
  analogy with first_detection_distance ("its own distance").
* Equal times: when another member collects a target at the very moment (within TT)
  the approaching member would arrive, either one may be first (ties go by index).
* collect: path. A collect of the member's approach target is the target on arrival
  (section 5: "and the target on arrival"), at its arrival c short, even when levysim
  times it an ulp before; any other collect is a pick-up. A member standing within c
  of rewards at t = 0 may pick them up at t = 0 or approach them without moving (both
  collect them at t = 0); pickup-missed holds either way. Pick-ups in Mode A (a flight
  entering a c ball) are audited by the same rules; in open worlds with c < r_d they
  cannot happen (the r_d ball is entered first), nor can the last reward be picked up
  mid-move (the picker's own target is still alive), so the notice rule of `status`
  is derived but not exercised by the harness's runs.
"""

import csv
import json
import math
import os
import sys

import numpy as np

POS = 1e-9
REL_SUM = 1e-9

TRAJ_HEADER = ["t", "x", "y", "z", "mode", "agent"]
FLIGHT_HEADER = ["index", "t_start", "x0", "y0", "z0", "commanded_length",
                 "executed_length", "end", "commanded_dx", "commanded_dy", "commanded_dz",
                 "ground_dx", "ground_dy", "ground_dz", "agent"]
EVENT_HEADER = ["t", "kind", "reward", "cluster", "x", "y", "z", "agent"]
REWARD_HEADER = ["index", "cluster", "x", "y", "z", "collected_time"]
EVENT_KINDS = {"detect", "mode_collect", "approach", "collect", "visit",
               "cluster_found", "cluster_depleted", "mode_forage", "end"}
FLIGHT_ENDS = {"completed", "detection", "boundary", "obstacle", "stopped", "failed"}
CHUNK = 400_000      # elements of a piece x reward block


class Malformed(Exception):
    """Unreadable or malformed run folder, or a world outside the audit's scope."""


# ------------------------------------------------------------------------ reading

def read_csv(path, header):
    if not os.path.isfile(path):
        raise Malformed(f"{path}: missing file")
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise Malformed(f"{path}: unreadable: {e}")
    if not rows or rows[0] != header:
        raise Malformed(f"{path}: bad header {rows[0] if rows else None!r}, expected {header!r}")
    for i, r in enumerate(rows[1:]):
        if len(r) != len(header):
            raise Malformed(f"{path}:{i + 2}: {len(r)} fields, header has {len(header)}")
    return rows[1:]


def num(s, where, optional=False):
    if s == "":
        if optional:
            return None
        raise Malformed(f"{where}: empty number")
    try:
        return float(s)
    except ValueError:
        raise Malformed(f"{where}: not a number: {s!r}")


def integer(s, where, optional=False):
    if s == "":
        if optional:
            return None
        raise Malformed(f"{where}: empty integer")
    try:
        return int(s)
    except ValueError:
        raise Malformed(f"{where}: not an integer: {s!r}")


def get(d, path):
    cur = d
    for k in path.split("."):
        if not isinstance(cur, dict) or k not in cur:
            raise Malformed(f"summary.json: missing key {path}")
        cur = cur[k]
    return cur


def fmt(x):
    return f"{x:.17g}" if isinstance(x, float) else str(x)


# ------------------------------------------------------------------------ members

class Member:
    """One team member: its settings, its polyline, its flights, its events."""

    def __init__(self, k, search):
        self.k = k
        self.rd = float(search["detection_radius"])
        self.c = float(search["collect_radius"])
        self.ro = float(search["restart_distance"])
        self.v = float(search["speed"])
        self.collect = search.get("collect", "picked")
        self.path = self.collect == "path"
        self.rows = []        # (line, t, x, y, z, mode)
        self.flights = []     # dicts
        self.events = []      # indices into Auditor.events


class Auditor:
    def __init__(self, run_dir):
        self.dir = run_dir.rstrip("/")
        self.out = []
        self.checks = 0
        self.stats = {"events": 0, "collects": 0, "visits": 0, "detects": 0, "cuts": 0,
                      "approaches": 0, "members": 0, "max_pos_err": 0.0,
                      "max_rd_err": 0.0, "max_c_err": 0.0, "max_speed_err": 0.0,
                      "pickups": 0, "max_pick_err": 0.0, "dead_entries": 0}
        self.load()

    # -------------------------------------------------------------- reporting
    def v_(self, file, line, rule, msg):
        where = f"{self.dir}/{file}" + (f":{line}" if line is not None else "")
        self.out.append(f"{where}: {rule}: {msg}")

    def check(self, ok, file, line, rule, msg):
        self.checks += 1
        if not ok:
            self.v_(file, line, rule, msg() if callable(msg) else msg)
        return ok

    def stat_max(self, key, val):
        if val > self.stats[key]:
            self.stats[key] = val

    # -------------------------------------------------------------- loading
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
        W = get(S, "world")
        self.W = W
        D = int(get(W, "dimensions"))
        if D not in (2, 3):
            raise Malformed(f"{p}: dimensions {D}")
        self.D = D
        if get(W, "agent.type") != "kinematic":
            raise Malformed(f"{p}: scope: agent.type {W['agent']['type']} (kinematic only)")
        if W.get("obstacles"):
            raise Malformed(f"{p}: scope: obstacles (this audit is for open arenas)")
        lo = np.zeros(3)
        hi = np.zeros(3)
        lo[:D] = get(W, "arena.min")[:D]
        hi[:D] = get(W, "arena.max")[:D]
        self.lo, self.hi = lo, hi
        self.boundary = get(W, "arena.boundary")
        self.periodic = self.boundary == "periodic"
        self.L = np.where(np.arange(3) < D, hi - lo, np.inf)
        self.foraging = get(W, "search.foraging")
        self.df = self.foraging == "destructive"
        self.T = float(get(S, "time"))
        self.tclock = 4 * float(np.spacing(max(1.0, abs(self.T))))
        self.stop = get(W, "stop")

        # Members' resolved settings: the world's search with team.members[k].search.
        team_w = W.get("team", {"size": 1}) or {"size": 1}
        size = int(team_w.get("size", 1))
        team_s = get(S, "team")
        if int(team_s.get("size", -1)) != size or len(team_s.get("members", [])) != size:
            raise Malformed(f"{p}: malformed-team: world team.size {size}, summary team "
                            f"size {team_s.get('size')} with {len(team_s.get('members', []))} members")
        self.size = size
        over = team_w.get("members") or []
        self.members = []
        for k in range(size):
            s = dict(W["search"])
            if k < len(over) and isinstance(over[k], dict):
                s.update(over[k].get("search") or {})
            if s.get("foraging") != self.foraging:
                raise Malformed(f"{p}: member {k} foraging {s.get('foraging')}")
            if s.get("collect", "picked") not in ("picked", "arrival", "path"):
                raise Malformed(f"{p}: scope: member {k} search.collect {s.get('collect')}")
            if s.get("collect") == "path" and self.foraging != "destructive":
                raise Malformed(f"{p}: member {k} search.collect path in non-destructive foraging "
                                f"(docs/model.md 6: collect applies to DF only)")
            if s.get("policy", "levy") == "lawnmower":
                raise Malformed(f"{p}: scope: lawnmower")
            dr = s.get("drift") or {}
            if any(float(x) != 0 for x in dr.get("velocity", [])) or float(dr.get("noise", 0) or 0) != 0:
                raise Malformed(f"{p}: scope: member {k} search.drift (drift-free runs only)")
            self.members.append(Member(k, s))
        self.stats["members"] = size
        Rmax = max(max(m.rd, m.ro, m.c) for m in self.members) + 2 * POS
        if self.periodic:
            self.piece_max = 0.5 * (float(np.min(self.L[:D])) - 2 * Rmax)
            if self.piece_max <= 0:
                raise Malformed(f"{p}: scope: radii too large for the periodic arena")
        else:
            self.piece_max = np.inf

        # rewards.csv
        rr = read_csv(os.path.join(self.dir, "rewards.csv"), REWARD_HEADER)
        n = len(rr)
        self.R = np.zeros((n, 3))
        self.rcl = np.full(n, -1, dtype=int)
        self.rct = [None] * n
        for i, r in enumerate(rr):
            w = f"rewards.csv:{i + 2}"
            if integer(r[0], w) != i:
                raise Malformed(f"{self.dir}/{w}: index {r[0]}, expected {i}")
            c = integer(r[1], w, optional=True)
            self.rcl[i] = -1 if c is None else c
            self.R[i] = [num(r[2], w), num(r[3], w), num(r[4], w)]
            self.rct[i] = num(r[5], w, optional=True)
        self.n = n

        # trajectory.csv
        for i, r in enumerate(read_csv(os.path.join(self.dir, "trajectory.csv"), TRAJ_HEADER)):
            w = f"trajectory.csv:{i + 2}"
            k = self.agent(r[5], w)
            if r[4] not in ("forage", "collect"):
                raise Malformed(f"{self.dir}/{w}: mode {r[4]!r}")
            self.members[k].rows.append((i + 2, num(r[0], w), num(r[1], w), num(r[2], w),
                                         num(r[3], w), r[4] == "forage"))
        # flights.csv
        for i, r in enumerate(read_csv(os.path.join(self.dir, "flights.csv"), FLIGHT_HEADER)):
            w = f"flights.csv:{i + 2}"
            k = self.agent(r[14], w)
            if r[7] not in FLIGHT_ENDS:
                raise Malformed(f"{self.dir}/{w}: end {r[7]!r}")
            self.members[k].flights.append(dict(
                line=i + 2, index=integer(r[0], w), t0=num(r[1], w),
                x0=np.array([num(r[2], w), num(r[3], w), num(r[4], w)]),
                cmd=num(r[5], w), exe=num(r[6], w), end=r[7],
                cd=np.array([num(x, w) for x in r[8:11]]),
                gd=np.array([num(x, w) for x in r[11:14]])))
        # events.csv
        self.events = []
        for i, r in enumerate(read_csv(os.path.join(self.dir, "events.csv"), EVENT_HEADER)):
            w = f"events.csv:{i + 2}"
            k = self.agent(r[7], w)
            if r[1] not in EVENT_KINDS:
                raise Malformed(f"{self.dir}/{w}: kind {r[1]!r}")
            e = dict(line=i + 2, t=num(r[0], w), kind=r[1], j=integer(r[2], w, optional=True),
                     cl=integer(r[3], w, optional=True),
                     p=np.array([num(r[4], w), num(r[5], w), num(r[6], w)]), k=k)
            self.members[k].events.append(len(self.events))
            self.events.append(e)
        self.stats["events"] = len(self.events)

    def agent(self, s, where):
        k = integer(s, where)
        if not 0 <= k < self.size:
            raise Malformed(f"{self.dir}/{where}: malformed-team: agent {k} outside 0..{self.size - 1}")
        return k

    # -------------------------------------------------------------- geometry
    def mi(self, d):
        """Minimum image of displacement(s) d (..., 3)."""
        if not self.periodic:
            return d
        d = np.array(d, dtype=float, copy=True)
        for a in range(self.D):
            d[..., a] -= self.L[a] * np.round(d[..., a] / self.L[a])
        return d

    def dist(self, p, q):
        return float(np.linalg.norm(self.mi(np.asarray(q) - np.asarray(p))))

    def dists(self, p, idx=None):
        R = self.R if idx is None else self.R[idx]
        return np.linalg.norm(self.mi(R - p), axis=-1)

    def TT(self, m):
        return POS / m.v + self.tclock

    # -------------------------------------------------------------- path model
    def build_paths(self):
        for m in self.members:
            if not m.rows:
                continue
            a = np.array([[r[1], r[2], r[3], r[4]] for r in m.rows])
            m.t = a[:, 0]
            m.P = a[:, 1:4]
            m.forage = np.array([r[5] for r in m.rows])
            m.line = np.array([r[0] for r in m.rows])
            disp = np.diff(m.P, axis=0)
            dt = np.diff(m.t)
            m.dt = dt
            m.wrap = np.zeros(len(dt), dtype=bool)
            step = disp.copy()
            if self.periodic and len(dt):
                w = self.mi(disp)
                m.wrap = (dt == 0) & (np.linalg.norm(disp, axis=1) > POS) & \
                         (np.linalg.norm(w, axis=1) <= POS)
                step[m.wrap] = w[m.wrap]
            m.seglen = np.linalg.norm(step, axis=1)
            m.s = np.concatenate([[0.0], np.cumsum(m.seglen)])
            # Geometry pieces: segments with dt > 0, cut to piece_max in periodic arenas.
            ta, tb, pa, pb, fg, ln = [], [], [], [], [], []
            for i in np.nonzero(dt > 0)[0]:
                L = m.seglen[i]
                nsub = 1 if not np.isfinite(self.piece_max) else max(1, int(math.ceil(L / self.piece_max)))
                for q in range(nsub):
                    f0, f1 = q / nsub, (q + 1) / nsub
                    ta.append(m.t[i] + f0 * dt[i])
                    tb.append(m.t[i] + f1 * dt[i] if q + 1 < nsub else m.t[i + 1])
                    pa.append(m.P[i] + f0 * disp[i])
                    pb.append(m.P[i] + f1 * disp[i] if q + 1 < nsub else m.P[i + 1])
                    fg.append(m.forage[i + 1])
                    ln.append(m.line[i + 1])
            m.pta = np.array(ta)
            m.ptb = np.array(tb)
            m.ppa = np.array(pa).reshape(-1, 3)
            m.ppb = np.array(pb).reshape(-1, 3)
            m.pfg = np.array(fg, dtype=bool)
            m.pline = np.array(ln, dtype=int)

    def pos(self, m, t):
        """The member's position at t (the last vertex when t is a vertex time)."""
        i = int(np.searchsorted(m.t, t, "right")) - 1
        if i < 0:
            return m.P[0].copy()
        if i >= len(m.t) - 1 or m.t[i] == t:
            return m.P[i].copy()
        f = (t - m.t[i]) / (m.t[i + 1] - m.t[i])
        return m.P[i] + f * (m.P[i + 1] - m.P[i])

    def candidates(self, m, t):
        """Every position the member may be said to hold at t (vertex times are
        ambiguous at wraps and at zero-duration steps)."""
        tt = self.TT(m)
        lo = int(np.searchsorted(m.t, t - tt, "left"))
        hi = int(np.searchsorted(m.t, t + tt, "right"))
        c = [m.P[i] for i in range(lo, hi)]
        c.append(self.pos(m, t))
        return c

    def on_path(self, m, t, p):
        """Distance from p to the member's position at t (the best candidate)."""
        return min(self.dist(p, c) for c in self.candidates(m, t))

    def s_at(self, m, t):
        """The member's path length at time t."""
        i = int(np.searchsorted(m.t, t, "right")) - 1
        if i < 0:
            return 0.0
        if i >= len(m.t) - 1:
            return float(m.s[-1])
        f = (t - m.t[i]) / m.dt[i] if m.dt[i] > 0 else 0.0
        return float(m.s[i] + f * m.seglen[i])

    def first_within(self, m, radii):
        """Per reward, the first time member m's path (both modes, from its start) comes
        within each radius, inf if never; and the piece where it does (-1: the start)."""
        n = self.n
        out = [np.full(n, np.inf) for _ in radii]
        piece = [np.full(n, -1, dtype=int) for _ in radii]
        if n == 0 or not m.rows:
            return out, piece
        d0 = self.dists(m.P[0])
        for o, R in zip(out, radii):
            o[d0 <= R] = float(m.t[0])
        npc = len(m.pta)
        B = max(1, CHUNK // n)
        for b0 in range(0, npc, B):
            todo = np.zeros(n, dtype=bool)
            for o in out:
                todo |= ~np.isfinite(o)
            cols = np.nonzero(todo)[0]
            if len(cols) == 0:
                break
            ii = slice(b0, min(npc, b0 + B))
            a, b = m.ppa[ii], m.ppb[ii]
            L = np.linalg.norm(b - a, axis=1)
            d = (b - a) / np.where(L > 0, L, 1.0)[:, None]
            mid = 0.5 * (a + b)
            w = self.mi(self.R[cols][None, :, :] - mid[:, None, :]) + (mid - a)[:, None, :]
            al = np.einsum("bnk,bk->bn", w, d)
            ww = np.einsum("bnk,bnk->bn", w, w)
            u = np.clip(al, 0, L[:, None])
            close = w - u[..., None] * d[:, None, :]
            mind2 = np.einsum("bnk,bnk->bn", close, close)
            self.checks += mind2.size
            for o, pc, R in zip(out, piece, radii):
                hit = mind2 <= R * R
                ci = np.nonzero(hit.any(0) & ~np.isfinite(o[cols]))[0]
                if len(ci) == 0:
                    continue
                q = np.argmax(hit[:, ci], 0)           # the first piece that comes within R
                g = b0 + q
                a_, w_, Lq = al[q, ci], ww[q, ci], L[q]
                uin = np.clip(a_ - np.sqrt(np.maximum(0.0, R * R - (w_ - a_ * a_))), 0.0, Lq)
                uin[(w_ <= R * R) | (Lq == 0)] = 0.0    # inside the ball at the piece's start
                f = uin / np.where(Lq > 0, Lq, 1.0)
                o[cols[ci]] = m.pta[g] + f * (m.ptb[g] - m.pta[g])
                pc[cols[ci]] = g
        return out, piece

    # -------------------------------------------------------------- NDF hiding
    def release(self, m, j, tv):
        """(t_lo, t_hi): first moments after tv at which member m is farther than
        r_o - POS, r_o + POS from reward j (inf when never)."""
        out = []
        i0 = int(np.searchsorted(m.pta, tv - self.TT(m), "left"))
        for R in (m.ro - POS, m.ro + POS):
            res = np.inf
            i = i0
            while i < len(m.pta):
                blk = slice(i, min(len(m.pta), i + 256))
                mid = 0.5 * (m.ppa[blk] + m.ppb[blk])
                img = mid + self.mi(self.R[j] - mid)          # image nearest each piece
                db = np.linalg.norm(m.ppb[blk] - img, axis=1)
                da = np.linalg.norm(m.ppa[blk] - img, axis=1)
                ok = (db > R) | (da > R)
                ok &= m.ptb[blk] > tv
                if ok.any():
                    q = int(np.nonzero(ok)[0][0]) + blk.start
                    a, b = m.ppa[q], m.ppb[q]
                    im = img[q - blk.start]
                    L = np.linalg.norm(b - a)
                    if np.linalg.norm(a - im) > R or L == 0:
                        res = m.pta[q]
                    else:
                        d = (b - a) / L
                        w = im - a
                        al = w @ d
                        h = math.sqrt(max(0.0, R * R - (w @ w - al * al)))
                        u = min(L, al + h)
                        res = m.pta[q] + u / m.v
                    res = max(res, tv)
                    break
                i = blk.stop
            out.append(res)
        return tuple(out)

    def hidden_state(self, m, j, t, line):
        """'sure' hidden, 'maybe', or 'no' for member m and reward j at time t, counting
        the member's visits written before `line`."""
        st = "no"
        for (tv, vl, rlo, rhi) in self.hide.get((m.k, j), []):
            if vl >= line:
                continue
            tt = self.TT(m)
            if t < rlo - tt:
                return "sure"
            if t <= rhi + tt:
                st = "maybe"
        return st

    def available_sure(self, m, idx, t, line):
        """Which rewards idx are surely available to m at (t, file line)."""
        out = []
        for j in idx:
            j = int(j)
            if self.df:
                cl = self.coll_line.get(j)
                if cl is not None and cl < line:
                    continue
            elif self.hidden_state(m, j, t, line) != "no":
                continue
            out.append(j)
        return out

    # -------------------------------------------------------------- checks
    def run(self):
        self.build_paths()
        self.check_team()
        present = [m for m in self.members if m.rows]
        if len(present) < self.size:
            return
        self.check_trajectories()
        self.precollect()
        for m in self.members:           # collect: path, the first entries into the c balls
            if m.path and self.df:
                (m.fin_out, m.fin_in), (_, m.fin_piece) = self.first_within(m, (m.c + POS, m.c - POS))
        self.replay()
        self.check_missed_detections()
        self.check_pickups_missed()
        self.check_flights()
        self.check_traj_modes()
        self.check_summary()
        self.check_clusters()

    def check_team(self):
        W, S = self.W, self.S
        tw = W.get("team") or {}
        start = np.zeros(3)
        start[:self.D] = W["start"][:self.D]
        starts = tw.get("starts")
        spread = float(tw.get("spread", 0) or 0)
        for k, m in enumerate(self.members):
            ms = S["team"]["members"][k]
            self.check(ms.get("agent", k) == k, "summary.json", None, "malformed-team",
                       f"team.members[{k}].agent is {ms.get('agent')}")
            st = np.zeros(3)
            st[:self.D] = ms["start"][:self.D]
            m.start = st
            if starts:
                exp = np.zeros(3)
                exp[:self.D] = starts[k][:self.D]
                self.check(np.linalg.norm(st - exp) <= POS, "summary.json", None, "team-start",
                           f"member {k} starts at {st[:self.D].tolist()}, team.starts[{k}] is {exp[:self.D].tolist()}")
            elif spread > 0:
                self.check(np.linalg.norm(st - start) <= spread + POS and
                           np.all(st >= self.lo - POS) and np.all(st <= self.hi + POS),
                           "summary.json", None, "team-start",
                           f"member {k} starts at {st[:self.D].tolist()}, not within spread {spread} of "
                           f"{start[:self.D].tolist()} inside the arena")
            else:
                self.check(np.linalg.norm(st - start) <= POS, "summary.json", None, "team-start",
                           f"member {k} starts at {st[:self.D].tolist()}, not at start {start[:self.D].tolist()}")
            if not self.check(bool(m.rows), "trajectory.csv", None, "member-missing",
                              f"member {k} has no trajectory rows"):
                continue
            self.check(m.t[0] == 0 and np.linalg.norm(m.P[0] - st) <= POS, "trajectory.csv",
                       int(m.line[0]), "team-start",
                       f"member {k}'s first row is t={fmt(m.t[0])} at {m.P[0][:self.D].tolist()}, "
                       f"expected t=0 at its start {st[:self.D].tolist()}")
        for k, m in enumerate(self.members):      # a member with no path: its other rows
            if not m.rows:
                self.check(bool(m.events), "events.csv", None, "member-missing", f"member {k} has no events")

    def check_trajectories(self):
        for m in self.members:
            tt = self.TT(m)
            for i in range(len(m.dt)):
                ln = int(m.line[i + 1])
                if not self.check(m.dt[i] >= 0, "trajectory.csv", ln, "traj-order",
                                  lambda: f"member {m.k}: t={fmt(m.t[i + 1])} before its previous row "
                                          f"t={fmt(m.t[i])} (line {m.line[i]})"):
                    continue
                if m.dt[i] > 0:
                    err = abs(m.seglen[i] - m.v * m.dt[i])
                    self.stat_max("max_speed_err", err)
                    self.check(err <= POS + m.v * tt, "trajectory.csv", ln, "traj-speed",
                               lambda: f"member {m.k}: segment of {fmt(m.seglen[i])} m in {fmt(m.dt[i])} s, "
                                       f"speed {fmt(m.seglen[i] / m.dt[i])}, its search.speed is {fmt(m.v)}")
                else:
                    jump = np.linalg.norm(m.P[i + 1] - m.P[i])
                    ok = jump <= POS
                    if m.wrap[i]:
                        d = m.P[i + 1] - m.P[i]
                        ok = True
                        for a in range(self.D):
                            if abs(d[a]) > POS:
                                on = lambda x: min(abs(x - self.lo[a]), abs(x - self.hi[a])) <= POS
                                ok &= on(m.P[i][a]) and on(m.P[i + 1][a])
                    self.check(ok, "trajectory.csv", ln, "traj-jump",
                               lambda: f"member {m.k}: jumps {fmt(float(jump))} m in no time at t={fmt(m.t[i])} "
                                       f"(not a periodic wrap)")
            out = np.any((m.P < self.lo - POS) | (m.P > self.hi + POS), axis=1)
            for i in np.nonzero(out)[0][:20]:
                self.check(False, "trajectory.csv", int(m.line[i]), "traj-arena",
                           f"member {m.k}: vertex {m.P[i][:self.D].tolist()} outside the arena")
            self.checks += len(out)
            self.check(abs(m.t[-1] - self.T) <= tt, "trajectory.csv", int(m.line[-1]), "traj-end",
                       f"member {m.k}'s last row is at t={fmt(m.t[-1])}, the trial ends at time={fmt(self.T)}")

    def precollect(self):
        """First collect line and time of each reward (DF), first visit (NDF)."""
        self.coll_line = {}
        self.coll_time = {}
        self.coll_by = {}
        self.first_visit = {}
        for e in self.events:
            if e["kind"] in ("collect", "visit") and e["j"] is not None:
                j = e["j"]
                if j not in self.coll_line:
                    self.coll_line[j] = e["line"]
                    self.coll_time[j] = e["t"]
                    self.coll_by[j] = e["k"]

    # ------------------------------------------------------------ the replay
    def replay(self):
        T = self.T
        self.hide = {}                     # (k, j) -> [(tv, line, rlo, rhi)]
        self.collected = {}                # DF: j -> line of its (first) collect
        self.looks = []                    # (k, t, line, pos)  registration points
        self.detect_pts = []               # (k, t, line, j)
        self.found = {}                    # cluster -> event
        self.depleted_ev = {}
        self.approach_iv = {m.k: [] for m in self.members}   # (t0, t1)
        self.forage_starts = {m.k: [] for m in self.members}  # mode_forage times < T
        self.detects = {m.k: [] for m in self.members}
        st = {}
        for m in self.members:
            st[m.k] = dict(mode=None, appr=None, look=None, det=None, arr=None,
                           ended=False, last_t=0.0, nev=0)
        self.st = st
        prev_t = -np.inf
        for e in self.events:
            k, t, kind, j, ln = e["k"], e["t"], e["kind"], e["j"], e["line"]
            m = self.members[k]
            s = st[k]
            tt = self.TT(m)
            self.check(t >= prev_t, "events.csv", ln, "event-order",
                       lambda: f"t={fmt(t)} before the previous event's t={fmt(prev_t)}")
            prev_t = max(prev_t, t)
            err = self.on_path(m, t, e["p"])
            self.stat_max("max_pos_err", err)
            self.check(err <= POS, "events.csv", ln, "event-position",
                       lambda: f"member {k}'s {kind} at {e['p'][:self.D].tolist()} is {fmt(err)} m from "
                               f"where its path puts it at t={fmt(t)}")
            self.check(not s["ended"], "events.csv", ln, "sequence",
                       f"member {k}: {kind} after its end event")
            self.check(t <= T + tt, "events.csv", ln, "sequence", f"member {k}: {kind} after time={fmt(T)}")
            # reward / cluster columns
            if kind in ("mode_forage", "end"):
                self.check(j is None, "events.csv", ln, "event-reward", f"{kind} names reward {j}")
            elif kind in ("cluster_found", "cluster_depleted") and j is None:
                pass
            else:
                if not self.check(j is not None and 0 <= j < self.n, "events.csv", ln, "event-reward",
                                  f"{kind} of reward {j}, outside 0..{self.n - 1}"):
                    continue
            if j is not None and 0 <= j < self.n:
                rc = int(self.rcl[j])
                self.check((e["cl"] if e["cl"] is not None else -1) == rc, "events.csv", ln,
                           "event-reward", f"{kind} of reward {j} says cluster {e['cl']}, rewards.csv {rc}")
            self.check(t >= s["last_t"] - tt, "events.csv", ln, "event-order",
                       f"member {k}: t={fmt(t)} before its previous event t={fmt(s['last_t'])}")
            p = self.pos(m, t)

            # Mode at the first event: Mode B at t = 0 starts with mode_collect.
            if s["mode"] is None and kind not in ("cluster_found", "cluster_depleted"):
                if kind == "mode_collect" and t == 0:
                    s["mode"] = "B"
                    d = self.dists(m.start)
                    near = np.nonzero(d <= m.rd + POS)[0]
                    self.check(len(near) > 0, "events.csv", ln, "sequence",
                               f"member {k} starts in Mode B but no reward is within r_d={fmt(m.rd)} of its start")
                    self.looks.append((k, 0.0, ln, m.start.copy()))
                    s["look"] = 0.0
                    s["nev"] += 1
                    s["last_t"] = t
                    continue
                s["mode"] = "A"
                self.start_mode_a(m, ln)

            # collect: path, a pick-up on the way: a collect that is not the approach's
            # target. It is an event of its own: it ends no move and owes no look.
            a = s["appr"]
            pick = kind == "collect" and m.path and self.df and not (a is not None and a["j"] == j)
            e["pickup"] = pick
            # A cut approach: the member's next event must be at the collection's moment
            # (a pick-up of its own at that very moment may come first).
            if a is not None and a["cut"] is not None and kind not in ("cluster_found", "cluster_depleted") \
                    and not (pick and t <= a["cut"][0] + tt):
                tc, by = a["cut"]
                if abs(t - tc) <= tt and kind in ("approach", "mode_forage", "end"):
                    self.finish_approach(m, a, tc, ln, cut=True)
                    s["appr"] = None
                    s["look"] = tc
                    self.stats["cuts"] += 1
                    if kind != "end":
                        self.looks.append((k, tc, ln, self.pos(m, tc)))
                else:
                    self.check(False, "events.csv", ln, "approach-cut",
                               f"member {k}'s approach to reward {a['j']} (events.csv:{a['line']}) went on after "
                               f"member {by} collected it at t={fmt(tc)}: its next event is {kind} at t={fmt(t)}")
                    s["appr"] = None
                    s["look"] = t
                    a = None
            # An owed look-again (after an arrival or a cut) happens at that moment.
            if s["look"] is not None and kind not in ("cluster_found", "cluster_depleted"):
                ok_kinds = ("approach", "mode_forage", "end") + \
                           (("collect",) if s["arr"] is not None or pick else ())
                if not (abs(t - s["look"]) <= tt and kind in ok_kinds):
                    self.check(False, "events.csv", ln, "sequence",
                               f"member {k} did not look again at t={fmt(s['look'])}: next is {kind} at t={fmt(t)}")
                    s["look"] = None
                    s["arr"] = None
                    s["mode"] = "A" if kind == "detect" else s["mode"]

            h = getattr(self, "ev_" + kind)
            h(m, s, e, p)
            s["nev"] += 1
            s["last_t"] = t

        for m in self.members:
            s = st[m.k]
            self.check(s["ended"], "events.csv", None, "sequence", f"member {m.k} has no end event")

    def start_mode_a(self, m, ln):
        d = self.dists(m.start)
        near = np.nonzero(d < m.rd - POS)[0]
        near = self.available_sure(m, near, 0.0, 0)
        self.check(not near, "events.csv", ln, "forage-in-range",
                   lambda: f"member {m.k} starts in Mode A with reward {near[0]} "
                           f"{fmt(float(d[near[0]]))} m from its start (r_d={fmt(m.rd)})")
        self.looks.append((m.k, 0.0, 0, m.start.copy()))

    def ev_detect(self, m, s, e, p):
        k, t, j, ln = m.k, e["t"], e["j"], e["line"]
        self.stats["detects"] += 1
        self.detects[k].append((t, ln, j))
        if not self.check(s["mode"] == "A" and s["appr"] is None, "events.csv", ln, "sequence",
                          f"member {k}: detect while in Mode B"):
            pass
        if self.df:
            cl = self.collected.get(j)
            self.check(cl is None, "events.csv", ln, "detect-dead",
                       f"member {k} detects reward {j}, already collected at events.csv:{cl}")
        else:
            hs = self.hidden_state(m, j, t, ln)
            self.check(hs != "sure", "events.csv", ln, "detect-hidden",
                       f"member {k} detects reward {j}, hidden for it (visited, not yet left beyond r_o)")
        d = self.dist(p, self.R[j])
        self.stat_max("max_rd_err", abs(d - m.rd))
        self.check(abs(d - m.rd) <= POS, "events.csv", ln, "detect-distance",
                   f"member {k} detects reward {j} at {fmt(d)} m, r_d={fmt(m.rd)}")
        self.detect_pts.append((k, t, ln, j))
        s["det"] = (t, j, "detect")
        s["mode"] = "B"

    def ev_mode_collect(self, m, s, e, p):
        d = s["det"]
        ok = d is not None and d[2] == "detect" and abs(e["t"] - d[0]) <= self.TT(m) and e["j"] == d[1]
        self.check(ok, "events.csv", e["line"], "sequence",
                   f"member {m.k}: mode_collect without a detect of reward {e['j']} at that moment")
        if d is not None:
            s["det"] = (d[0], d[1], "mode_collect")

    def ev_approach(self, m, s, e, p):
        k, t, j, ln = m.k, e["t"], e["j"], e["line"]
        tt = self.TT(m)
        self.stats["approaches"] += 1
        first = s["det"] is not None
        if first:
            dt_, dj, stage = s["det"]
            self.check(stage == "mode_collect" and abs(t - dt_) <= tt, "events.csv", ln, "sequence",
                       f"member {k}: approach right after a detect without mode_collect at that moment")
            self.check(j == dj, "events.csv", ln, "approach-range",
                       f"member {k}'s first approach after detecting reward {dj} targets reward {j}")
        else:
            ok = s["mode"] == "B" and s["appr"] is None and s["look"] is not None
            self.check(ok, "events.csv", ln, "sequence", f"member {k}: approach outside a Mode B look")
            self.looks.append((k, t, ln, p.copy()))
            self.check_arrival_complete(m, s, ln)
        s["det"] = None
        s["look"] = None
        s["arr"] = None
        if self.df:
            cl = self.collected.get(j)
            self.check(cl is None, "events.csv", ln, "approach-dead",
                       f"member {k}'s approach targets reward {j}, already collected at events.csv:{cl}")
        else:
            self.check(self.hidden_state(m, j, t, ln) != "sure", "events.csv", ln, "approach-hidden",
                       f"member {k}'s approach targets reward {j}, hidden for it")
        d0 = self.dist(p, self.R[j])
        self.check(d0 <= m.rd + POS, "events.csv", ln, "approach-range",
                   f"member {k}'s approach target reward {j} is {fmt(d0)} m away, r_d={fmt(m.rd)}")
        run = max(0.0, d0 - m.c) if self.df else d0
        s["appr"] = dict(j=j, t0=t, p0=p.copy(), d0=d0, ta=t + run / m.v, line=ln, cut=None)
        s["mode"] = "B"

    def finish_approach(self, m, a, t1, ln, cut=False, stopped=False):
        """The approach a of member m flew from a.t0 to t1: straight at its target."""
        self.approach_iv[m.k].append((a["t0"], t1))
        v, tt = m.v, self.TT(m)
        u = self.mi(self.R[a["j"]] - a["p0"])
        d0 = a["d0"]
        dirn = u / d0 if d0 > 0 else np.zeros(3)
        run = min(v * (t1 - a["t0"]), max(0.0, d0 - (m.c if self.df else 0.0)))
        if t1 > a["ta"] + tt:
            self.check(False, "events.csv", ln, "approach-path",
                       f"member {m.k}'s approach to reward {a['j']} (events.csv:{a['line']}) should have "
                       f"arrived at t={fmt(a['ta'])}, ends at t={fmt(t1)}")
        if not cut and not stopped and t1 < a["ta"] - tt:
            self.check(False, "events.csv", ln, "approach-path",
                       f"member {m.k}'s approach to reward {a['j']} (events.csv:{a['line']}) ends at "
                       f"t={fmt(t1)} before arriving (t={fmt(a['ta'])}) though nobody collected its target")
        # every vertex in [t0, t1] and the point at t1 lie on the line, at speed v
        lo = int(np.searchsorted(m.t, a["t0"], "right"))
        hi = int(np.searchsorted(m.t, t1, "right"))
        pts = [(m.t[i], m.P[i], int(m.line[i])) for i in range(lo, hi)]
        pts.append((t1, self.pos(m, t1), ln))
        for (tau, q, l2) in pts:
            r = min(max(0.0, v * (tau - a["t0"])), run)
            exp = a["p0"] + dirn * r
            err = min(self.dist(q, exp), self.on_path(m, tau, exp))
            if not self.check(err <= POS, "trajectory.csv" if l2 != ln else "events.csv", l2,
                              "approach-cut" if cut else "approach-path",
                              lambda: f"member {m.k}'s approach to reward {a['j']} (events.csv:{a['line']}) "
                                      f"is {fmt(err)} m off its straight line at t={fmt(float(tau))}"
                                      + (" (it must stop where it is when the target is collected)" if cut else "")):
                break
        if cut:
            dleft = self.dist(self.pos(m, t1), self.R[a["j"]])
            exp = d0 - v * (t1 - a["t0"])
            self.check(abs(dleft - exp) <= 2 * POS, "events.csv", ln, "approach-cut",
                       f"member {m.k} stopped {fmt(dleft)} m from reward {a['j']} at the cut t={fmt(t1)}, "
                       f"expected {fmt(exp)}")

    def collect_common(self, m, s, e, p, kind):
        k, t, j, ln = m.k, e["t"], e["j"], e["line"]
        tt = self.TT(m)
        a = s["appr"]
        if a is not None and a["j"] == j:
            if a["cut"] is None or abs(a["cut"][0] - t) <= tt:
                self.finish_approach(m, a, t, ln)
            s["appr"] = None
            s["arr"] = dict(t=t, pos=p.copy(), got={j}, line=ln)
            s["look"] = t
            return "target"
        if s["arr"] is not None and abs(s["arr"]["t"] - t) <= tt:
            s["arr"]["got"].add(j)
            return "extra"
        self.check(False, "events.csv", ln, "collect-target",
                   f"member {k} {kind}s reward {j} without an approach to it")
        return "none"

    def ev_collect(self, m, s, e, p):
        k, t, j, ln = m.k, e["t"], e["j"], e["line"]
        self.stats["collects"] += 1
        if not self.check(self.df, "events.csv", ln, "ndf-remove",
                          f"member {k} collects (removes) reward {j} in non-destructive foraging"):
            return
        prev = self.collected.get(j)
        self.check(prev is None, "events.csv", ln, "collect-twice",
                   lambda: f"member {k} {'picks up' if e['pickup'] else 'collects'} reward {j} again "
                           f"(collected at events.csv:{prev}, by member {self.events[prev - 2]['k']})")
        d = self.dist(p, self.R[j])
        self.check(d <= m.c + POS, "events.csv", ln, "collect-distance",
                   f"member {k} collects reward {j} from {fmt(d)} m, its collect_radius is {fmt(m.c)}")
        a = s["appr"]
        if e["pickup"]:
            self.check_pickup(m, e, d)
            if prev is None:
                self.collected[j] = ln
            for o in self._approachers(j, k):
                o["cut"] = (t, k)
            return
        d0 = a["d0"] if a is not None and a["j"] == j else None
        how = self.collect_common(m, s, e, p, "collect")
        if how == "target" and d0 is not None and d0 > m.c:
            self.stat_max("max_c_err", abs(d - m.c))
            self.check(abs(d - m.c) <= POS, "events.csv", ln, "approach-path",
                       f"member {k} arrives {fmt(d)} m from its target {j}, not c={fmt(m.c)} short")
        if how == "extra":
            self.check(m.collect == "arrival", "events.csv", ln, "collect-target",
                       f"member {k} collects reward {j} besides its target under collect: picked")
        if prev is None:
            self.collected[j] = ln
        # every other member approaching j is cut now (model 9a, Shared field)
        for o in self._approachers(j, k):
            o["cut"] = (t, k)

    def check_pickup(self, m, e, d):
        """collect: path: a pick-up on the way is the moment the member's path first
        enters the reward's c ball (docs/model.md 5, 9a), on its surface (at distance c),
        unless the member stood inside it at its start (a pick-up at t = 0)."""
        k, t, j, ln = m.k, e["t"], e["j"], e["line"]
        tt = self.TT(m)
        self.stats["pickups"] += 1
        te, ti = float(m.fin_out[j]), float(m.fin_in[j])
        ok = np.isfinite(te) and t >= te - tt and (not np.isfinite(ti) or t <= ti + tt)
        self.check(ok, "events.csv", ln, "pickup-entry",
                   lambda: f"member {k} picks up reward {j} at t={fmt(t)}, its path first comes within "
                           f"c={fmt(m.c)} of it at t={fmt(te)}" +
                           (f" (inside from t={fmt(ti)})" if np.isfinite(ti) else " (never inside)"))
        if np.isfinite(te) and te > tt:
            err = abs(d - m.c)
            self.stat_max("max_pick_err", err)
            self.check(err <= POS, "events.csv", ln, "pickup-entry",
                       f"member {k} picks up reward {j} {fmt(d)} m from it: a pick-up is where its path "
                       f"enters the c={fmt(m.c)} ball")

    def check_pickups_missed(self):
        """collect: path: no member's path enters (strictly) the c ball of a reward alive
        at that moment without that member collecting it then (or another just before)."""
        for m in self.members:
            if not (m.path and self.df):
                continue
            tt = self.TT(m)
            for j in np.nonzero(np.isfinite(m.fin_in))[0]:
                j = int(j)
                ti = float(m.fin_in[j])
                self.checks += 1
                if ti >= self.T - tt:
                    continue
                tc = self.coll_time.get(j)
                if tc is not None and tc <= ti + tt:
                    if self.coll_by[j] != m.k:
                        self.stats["dead_entries"] += 1     # taken first by another: not taken
                    continue
                g = int(m.fin_piece[j])
                ln = int(m.pline[g]) if g >= 0 else int(m.line[0])
                self.check(False, "trajectory.csv", ln, "pickup-missed",
                           f"member {m.k}'s path enters the c={fmt(m.c)} ball of reward {j} at t={fmt(ti)} while "
                           f"it is alive ({'collected at t=' + fmt(tc) + ' by member ' + str(self.coll_by[j]) if tc is not None else 'never collected'})"
                           f" and does not pick it up (collect: path)")

    def _approachers(self, j, k):
        return [s["appr"] for kk, s in self.st.items()
                if kk != k and s["appr"] is not None and s["appr"]["j"] == j and s["appr"]["cut"] is None]

    def ev_visit(self, m, s, e, p):
        k, t, j, ln = m.k, e["t"], e["j"], e["line"]
        self.stats["visits"] += 1
        if not self.check(not self.df, "events.csv", ln, "sequence",
                          f"member {k}: visit in destructive foraging"):
            return
        d = self.dist(p, self.R[j])
        self.check(d <= POS, "events.csv", ln, "ndf-remove",
                   f"member {k} visits reward {j} from {fmt(d)} m (a visit is on the reward)")
        self.collect_common(m, s, e, p, "visit")
        rlo, rhi = self.release(m, j, t)
        self.hide.setdefault((k, j), []).append((t, ln, rlo, rhi))

    def check_arrival_complete(self, m, s, ln):
        """collect: arrival: every alive reward within c of the arrival point got."""
        arr = s["arr"]
        if arr is None or not self.df or m.collect != "arrival":
            return
        d = self.dists(arr["pos"])
        near = [int(j) for j in np.nonzero(d < m.c - POS)[0]]
        for j in near:
            cl = self.collected.get(j)
            self.check(j in arr["got"] or (cl is not None and cl < arr["line"]), "events.csv",
                       arr["line"], "collect-missed",
                       f"member {m.k} arrives {fmt(float(d[j]))} m from alive reward {j} (c={fmt(m.c)}) "
                       f"and does not collect it (collect: arrival)")

    def ev_mode_forage(self, m, s, e, p):
        k, t, ln = m.k, e["t"], e["line"]
        tt = self.TT(m)
        a = s["appr"]
        at_end = abs(t - self.T) <= tt
        if a is not None:
            # an approach stopped by the end of the trial (the cut case was handled)
            self.check(at_end, "events.csv", ln, "approach-path",
                       f"member {k} leaves Mode B at t={fmt(t)} in the middle of its approach to reward "
                       f"{a['j']} (events.csv:{a['line']}), nobody collected it")
            self.finish_approach(m, a, t, ln, stopped=True)
            s["appr"] = None
            s["mode"] = "A"
            s["look"] = None
            return
        ok = s["mode"] == "B" and s["look"] is not None
        self.check(ok, "events.csv", ln, "sequence", f"member {k}: mode_forage outside a Mode B look")
        self.check_arrival_complete(m, s, ln)
        d = self.dists(p)
        near = np.nonzero(d < m.rd - POS)[0]
        near = self.available_sure(m, near, t, ln)
        self.check(not near, "events.csv", ln, "forage-in-range",
                   lambda: f"member {k} returns to Mode A with reward {near[0]} {fmt(float(d[near[0]]))} m "
                           f"away, available (r_d={fmt(m.rd)})")
        if s["look"] is not None and not any(l[0] == k and l[1] == t for l in self.looks[-3:]):
            self.looks.append((k, t, ln, p.copy()))
        s["mode"] = "A"
        s["look"] = None
        s["arr"] = None
        if not at_end:
            self.forage_starts[k].append((t, ln))

    def ev_end(self, m, s, e, p):
        k, t, ln = m.k, e["t"], e["line"]
        tt = self.TT(m)
        self.check(abs(t - self.T) <= tt, "events.csv", ln, "sequence",
                   f"member {k}'s end at t={fmt(t)}, the trial's time is {fmt(self.T)}")
        a = s["appr"]
        if a is not None:
            self.finish_approach(m, a, t, ln, stopped=True)
            s["appr"] = None
        if s["look"] is not None and s["arr"] is not None:
            self.check_arrival_complete(m, s, ln)
        s["ended"] = True
        s["look"] = None

    def ev_cluster_found(self, m, s, e, p):
        c = e["cl"]
        if c is None or not 0 <= c < len(self.S.get("clusters", [])):
            self.check(False, "events.csv", e["line"], "cluster-found",
                       f"cluster_found of cluster {c}")
            return
        if c in self.found:
            self.check(False, "events.csv", e["line"], "cluster-found",
                       f"cluster {c} found again (first at events.csv:{self.found[c]['line']})")
            return
        self.checks += 1
        self.found[c] = dict(e, mode=s["mode"], det=s["det"], look=s["look"])

    def ev_cluster_depleted(self, m, s, e, p):
        c = e["cl"]
        self.checks += 1
        if c in self.depleted_ev:
            self.check(False, "events.csv", e["line"], "cluster-summary", f"cluster {c} depleted twice")
        self.depleted_ev[c] = e

    # ------------------------------------------------------------ missed detections
    def check_missed_detections(self):
        for m in self.members:
            idx = np.nonzero(m.pfg)[0]
            if len(idx) == 0 or self.n == 0:
                continue
            B = max(1, CHUNK // max(1, self.n))
            R1, R0 = m.rd - POS, m.rd + POS
            tt = self.TT(m)
            for b0 in range(0, len(idx), B):
                ii = idx[b0:b0 + B]
                a, b = m.ppa[ii], m.ppb[ii]
                L = np.linalg.norm(b - a, axis=1)
                d = (b - a) / L[:, None]
                mid = 0.5 * (a + b)
                w = self.mi(self.R[None, :, :] - mid[:, None, :]) + (mid - a)[:, None, :]
                al = np.einsum("bnk,bk->bn", w, d)
                ww = np.einsum("bnk,bnk->bn", w, w)
                u = np.clip(al, 0, L[:, None])
                close = w - u[..., None] * d[:, None, :]
                mind2 = np.einsum("bnk,bnk->bn", close, close)
                hit = (mind2 < R1 * R1) & (ww > R0 * R0)
                self.checks += hit.size
                for (q, j) in zip(*np.nonzero(hit)):
                    g = ii[q]
                    perp2 = ww[q, j] - al[q, j] ** 2
                    u_in = al[q, j] - math.sqrt(max(0.0, R1 * R1 - perp2))
                    u_out = max(0.0, al[q, j] - math.sqrt(max(0.0, R0 * R0 - perp2)))
                    t_in = m.pta[g] + u_in / m.v
                    t_out = m.pta[g] + u_out / m.v
                    j = int(j)
                    if self.df:
                        tc = self.coll_time.get(j)
                        if tc is not None and tc <= t_in + tt:
                            continue
                    else:
                        bad = False
                        for (tv, vl, rlo, rhi) in self.hide.get((m.k, j), []):
                            if tv <= t_in + tt and rhi >= t_out - tt:
                                bad = True
                        if bad:
                            continue
                    self.check(False, "trajectory.csv", int(m.pline[g]), "missed-detection",
                               f"member {m.k}'s forage segment enters the r_d={fmt(m.rd)} ball of reward {j} "
                               f"at t={fmt(t_in)} (closest {fmt(math.sqrt(mind2[q, j]))} m) while it is "
                               f"available to it ({'collected at ' + fmt(self.coll_time.get(j)) if self.df else 'not hidden'})"
                               f" and detects nothing")

    # ------------------------------------------------------------ flights
    def check_flights(self):
        mf = int(self.stop.get("max_flights", 10 ** 18))
        for m in self.members:
            tt = self.TT(m)
            fl = m.flights
            used_det = set()
            exp_starts = []
            if not self.mode_b_at_start(m):
                exp_starts.append((0.0, None))
            exp_starts += list(self.forage_starts[m.k])
            prev_t0 = -np.inf
            for i, f in enumerate(fl):
                ln = f["line"]
                self.check(f["index"] == i, "flights.csv", ln, "flight-index",
                           f"member {m.k}'s flight index {f['index']}, expected {i}")
                self.check(f["t0"] >= prev_t0, "flights.csv", ln, "flight-index",
                           f"member {m.k}'s flight starts at {fmt(f['t0'])}, before its previous one")
                prev_t0 = f["t0"]
                t0 = f["t0"]
                te = t0 + f["exe"] / m.v
                f["te"] = te
                err = self.on_path(m, t0, f["x0"])
                self.check(err <= POS, "flights.csv", ln, "flight-path",
                           f"member {m.k}'s flight starts at {f['x0'][:self.D].tolist()}, {fmt(err)} m from "
                           f"its path at t={fmt(t0)}")
                plen = self.s_at(m, te) - self.s_at(m, t0)
                self.check(abs(plen - f["exe"]) <= 2 * POS + REL_SUM * f["exe"], "flights.csv", ln, "flight-path",
                           f"member {m.k}'s flight executed_length {fmt(f['exe'])}, its path from t={fmt(t0)} "
                           f"to t={fmt(te)} is {fmt(plen)} m")
                inside = (m.pta >= t0 - tt) & (m.ptb <= te + tt)
                nf = np.nonzero(inside & ~m.pfg)[0]
                self.check(len(nf) == 0, "trajectory.csv", int(m.pline[nf[0]]) if len(nf) else None,
                           "flight-path", f"member {m.k}'s flight (flights.csv:{ln}) runs in collect mode")
                self.check(f["exe"] <= f["cmd"] + POS, "flights.csv", ln, "flight-path",
                           f"executed_length {fmt(f['exe'])} > commanded {fmt(f['cmd'])}")
                end = f["end"]
                pe = self.pos(m, te)
                if end == "completed":
                    self.check(abs(f["exe"] - f["cmd"]) <= POS, "flights.csv", ln, "flight-path",
                               f"a completed flight of {fmt(f['exe'])} m, commanded {fmt(f['cmd'])}")
                elif end == "detection":
                    hit = [x for x in self.detects[m.k] if abs(x[0] - te) <= tt]
                    if self.check(bool(hit), "flights.csv", ln, "flight-path",
                                  f"member {m.k}'s flight ends `detection` at t={fmt(te)} with no detect there"):
                        used_det.add(hit[0][1])
                elif end == "boundary":
                    onwall = np.any(np.minimum(np.abs(pe - self.lo), np.abs(pe - self.hi))[:self.D] <= POS)
                    self.check(self.boundary == "truncate" and onwall, "flights.csv", ln, "flight-path",
                               f"a `boundary` flight end at {pe[:self.D].tolist()} ({self.boundary} arena)")
                elif end == "stopped":
                    self.check(abs(te - self.T) <= tt, "flights.csv", ln, "flight-path",
                               f"a `stopped` flight ends at t={fmt(te)}, the trial at {fmt(self.T)}")
                else:
                    self.check(False, "flights.csv", ln, "flight-path", f"flight end `{end}` (no obstacles, kinematic)")
                if self.boundary == "truncate":
                    gd = pe - f["x0"]
                    self.check(np.linalg.norm(f["gd"] - gd) <= 2 * POS and np.linalg.norm(f["cd"] - gd) <= 2 * POS,
                               "flights.csv", ln, "flight-path",
                               f"ground_d {f['gd'][:self.D].tolist()} / commanded_d {f['cd'][:self.D].tolist()}, "
                               f"the flown displacement is {gd[:self.D].tolist()}")
                if end in ("completed", "boundary") and te < self.T - tt:
                    exp_starts.append((te, None))
            for (t, ln, j) in self.detects[m.k]:
                self.check(ln in used_det, "events.csv", ln, "flight-path",
                           f"member {m.k}'s detect at t={fmt(t)} ends none of its flights")
            # flight-sequence
            exp_starts.sort(key=lambda x: x[0])
            got = [f["t0"] for f in fl]
            ok = len(got) == len(exp_starts) and all(abs(a - b[0]) <= tt for a, b in zip(got, exp_starts))
            if not ok:
                # name the first mismatch
                for q in range(max(len(got), len(exp_starts))):
                    a = got[q] if q < len(got) else None
                    b = exp_starts[q][0] if q < len(exp_starts) else None
                    if a is None or b is None or abs(a - b) > tt:
                        ln = fl[q]["line"] if q < len(fl) else None
                        self.check(False, "flights.csv", ln, "flight-sequence",
                                   f"member {m.k}'s flight {q} starts at t={fmt(a)}, a flight was due at "
                                   f"t={fmt(b)} (start, mode_forage or the previous flight's end)")
                        break
            else:
                self.checks += 1
            self.check(len(fl) <= mf, "flights.csv", None, "status",
                       f"member {m.k} flew {len(fl)} flights, stop.max_flights is {mf}")

    def mode_b_at_start(self, m):
        ev = [self.events[i] for i in m.events
              if self.events[i]["kind"] not in ("cluster_found", "cluster_depleted")][:1]
        return bool(ev) and ev[0]["kind"] == "mode_collect" and ev[0]["t"] == 0

    def check_traj_modes(self):
        for m in self.members:
            tt = self.TT(m)
            iv = sorted(self.approach_iv[m.k])
            col = np.nonzero(~m.pfg)[0]
            starts = np.array([x[0] for x in iv]) if iv else np.zeros(0)
            bad = 0
            for g in col:
                q = int(np.searchsorted(starts, m.pta[g] + tt, "right")) - 1
                ok = q >= 0 and iv[q][0] - tt <= m.pta[g] and m.ptb[g] <= iv[q][1] + tt
                self.checks += 1
                if not ok and bad < 5:
                    bad += 1
                    self.v_("trajectory.csv", int(m.pline[g]), "traj-mode",
                            f"member {m.k} moves in collect mode at t={fmt(m.pta[g])}..{fmt(m.ptb[g])} "
                            f"outside any of its approaches")
            fl = sorted((f["t0"], f["te"]) for f in m.flights)
            fs = np.array([x[0] for x in fl]) if fl else np.zeros(0)
            bad = 0
            for g in np.nonzero(m.pfg)[0]:
                q = int(np.searchsorted(fs, m.pta[g] + tt, "right")) - 1
                ok = q >= 0 and fl[q][0] - tt <= m.pta[g] and m.ptb[g] <= fl[q][1] + tt
                self.checks += 1
                if not ok and bad < 5:
                    bad += 1
                    self.v_("trajectory.csv", int(m.pline[g]), "traj-mode",
                            f"member {m.k} moves in forage mode at t={fmt(m.pta[g])}..{fmt(m.ptb[g])} "
                            f"outside any of its flights")

    # ------------------------------------------------------------ summary
    def check_summary(self):
        S = self.S
        mem = S["team"]["members"]

        def eq(a, b, rel=REL_SUM, abs_=POS):
            return abs(a - b) <= rel * max(abs(a), abs(b)) + abs_

        for key in ("distance", "flights", "visits", "rewards_collected"):
            tot = sum(x[key] for x in mem)
            self.check(eq(S[key], tot) if key == "distance" else S[key] == tot, "summary.json", None,
                       "summary-total", f"{key} is {fmt(S[key])}, the members' sum is {fmt(tot)}")
        dist = S["distance"]
        self.check(abs(S["efficiency"] - (S["visits"] / dist if dist > 0 else 0.0)) <=
                   1e-12 * abs(S["efficiency"]) + 1e-300, "summary.json", None, "summary-total",
                   f"efficiency {fmt(S['efficiency'])}, visits / distance is "
                   f"{fmt(S['visits'] / dist if dist > 0 else 0.0)}")
        # per member against the logs
        first_by = {}
        for j, k in self.coll_by.items():
            first_by[k] = first_by.get(k, 0) + 1
        for m in self.members:
            x = mem[m.k]
            self.check(eq(x["distance"], float(m.s[-1])), "summary.json", None, "summary-member",
                       f"member {m.k}'s distance {fmt(x['distance'])}, its polyline is {fmt(float(m.s[-1]))} m")
            self.check(x["flights"] == len(m.flights), "summary.json", None, "summary-member",
                       f"member {m.k}'s flights {x['flights']}, flights.csv has {len(m.flights)}")
            nv = sum(1 for i in m.events if self.events[i]["kind"] in ("collect", "visit"))
            self.check(x["visits"] == nv, "summary.json", None, "summary-member",
                       f"member {m.k}'s visits {x['visits']}, events.csv has {nv} collect/visit")
            self.check(x["rewards_collected"] == first_by.get(m.k, 0), "summary.json", None, "summary-member",
                       f"member {m.k}'s rewards_collected {x['rewards_collected']}, it "
                       f"{'collected' if self.df else 'visited first'} {first_by.get(m.k, 0)}")
            d = x["distance"]
            self.check(abs(x["efficiency"] - (x["visits"] / d if d > 0 else 0.0)) <=
                       1e-12 * abs(x["efficiency"]) + 1e-300, "summary.json", None, "summary-total",
                       f"member {m.k}'s efficiency {fmt(x['efficiency'])}, visits / distance "
                       f"{fmt(x['visits'] / d if d > 0 else 0.0)}")
            self.check(x.get("status") == S["status"], "summary.json", None, "summary-member",
                       f"member {m.k}'s status {x.get('status')}, the trial's {S['status']}")
        fl = S.get("flight_lengths", {})
        allf = [f for m in self.members for f in m.flights]
        if fl:
            self.check(fl.get("count") == len(allf), "summary.json", None, "summary-total",
                       f"flight_lengths.count {fl.get('count')}, flights.csv has {len(allf)} rows")
            mad = sum(f["exe"] for f in allf)
            self.check(eq(fl.get("mode_a_distance", 0.0), mad), "summary.json", None, "summary-total",
                       f"mode_a_distance {fmt(fl.get('mode_a_distance'))}, the flights sum to {fmt(mad)}")
            if allf and fl.get("mean_executed_length") is not None:
                self.check(eq(fl["mean_executed_length"], mad / len(allf)), "summary.json", None,
                           "summary-total", f"mean_executed_length {fmt(fl['mean_executed_length'])}, "
                                            f"{fmt(mad / len(allf))} from flights.csv")
        self.check(S["flights"] == len(allf), "summary.json", None, "summary-total",
                   f"flights {S['flights']}, flights.csv has {len(allf)} rows")
        nvis = sum(1 for e in self.events if e["kind"] in ("collect", "visit"))
        self.check(S["visits"] == nvis, "summary.json", None, "summary-total",
                   f"visits {S['visits']}, events.csv has {nvis} collect/visit events")
        # rewards.csv
        self.check(S["rewards_total"] == self.n, "summary.json", None, "rewards-csv",
                   f"rewards_total {S['rewards_total']}, rewards.csv has {self.n} rows")
        self.check(S["rewards_collected"] == len(self.coll_time), "summary.json", None, "rewards-csv",
                   f"rewards_collected {S['rewards_collected']}, {len(self.coll_time)} distinct rewards "
                   f"{'collected' if self.df else 'visited'} in events.csv")
        for j in range(self.n):
            a, b = self.rct[j], self.coll_time.get(j)
            self.check((a is None and b is None) or (a is not None and b is not None and a == b),
                       "rewards.csv", j + 2, "rewards-csv",
                       f"reward {j}'s collected_time {fmt(a)}, first collect/visit in events.csv at {fmt(b)}")
        off = 0
        for ci, c in enumerate(get(self.W, "rewards.clusters")):
            cnt = int(c["count"])
            bad = np.nonzero(self.rcl[off:off + cnt] != ci)[0]
            self.check(len(bad) == 0, "rewards.csv", off + int(bad[0]) + 2 if len(bad) else None, "rewards-csv",
                       f"rewards {off}..{off + cnt - 1} are cluster {ci}'s")
            off += cnt
        self.check_status()

    def check_status(self):
        S, T = self.S, self.T
        st = S["status"]
        when = self.stop.get("when", "all_collected")
        maxt = float(self.stop.get("max_time", np.inf) or np.inf)
        mf = int(self.stop.get("max_flights", 10 ** 18))
        sb = S["team"].get("stopped_by")
        tt = max(self.TT(m) for m in self.members)
        self.check(isinstance(sb, int) and 0 <= sb < self.size, "summary.json", None, "status",
                   f"stopped_by {sb}")
        self.check(T <= maxt + tt, "summary.json", None, "status", f"time {fmt(T)} beyond max_time {fmt(maxt)}")
        # the moment the stop rule was met, if ever
        met = None
        clusters = S.get("clusters", [])
        notice = None          # collect: path, the rule met by a pick-up: noticed later
        if when == "all_collected" and self.n > 0 and len(self.coll_time) == self.n:
            met = max(self.coll_time.values())
            jl = max(self.coll_time, key=lambda j: (self.coll_time[j], self.coll_line[j]))
            met_by = self.coll_by[jl]
            if self.events[self.coll_line[jl] - 2].get("pickup"):
                notice = self.next_decision(met)
        elif when == "all_clusters_found" and clusters and all(c.get("first_detection_time") is not None
                                                              for c in clusters):
            met = max(c["first_detection_time"] for c in clusters)
            met_by = max(clusters, key=lambda c: c["first_detection_time"]).get("first_member")
        if st == "completed":
            if not self.check(met is not None, "summary.json", None, "status",
                              f"status completed but stop.when={when} is not met"):
                pass
            elif notice is not None:
                # met by a pick-up on the way: noticed at the next member's decision (the end
                # of a move of any member, docs/model.md 9a); stopped_by the picker or a
                # member that decides then (the docs do not say which)
                tn, deciders = notice
                self.check(abs(T - tn) <= tt, "summary.json", None, "status",
                           f"status completed at time {fmt(T)}; the rule was met by a pick-up at {fmt(met)}, "
                           f"the next decision of a member is at {fmt(tn)}")
                self.check(sb == met_by or sb in deciders, "summary.json", None, "status",
                           f"stopped_by {sb}, member {met_by} met the rule (a pick-up), members {sorted(deciders)} "
                           f"decide next")
            else:
                self.check(abs(met - T) <= tt, "summary.json", None, "status",
                           f"status completed at time {fmt(T)}, the rule was met at {fmt(met)}")
                self.check(sb == met_by, "summary.json", None, "status",
                           f"stopped_by {sb}, member {met_by} completed the trial")
        else:
            due = met if notice is None else notice[0]
            self.check(met is None or due >= T - tt, "summary.json", None, "status",
                       f"status {st} at {fmt(T)}, but stop.when={when} was met at {fmt(met)}"
                       + (f" (a pick-up, noticed at {fmt(due)})" if notice is not None else ""))
        if st == "max_time":
            self.check(abs(T - maxt) <= tt, "summary.json", None, "status",
                       f"status max_time at time {fmt(T)}, max_time is {fmt(maxt)}")
        if st == "max_flights":
            if isinstance(sb, int) and 0 <= sb < self.size:
                m = self.members[sb]
                ok = len(m.flights) == mf and m.flights and abs(m.flights[-1]["te"] - T) <= self.TT(m) \
                    and m.flights[-1]["end"] != "stopped"
                self.check(ok, "summary.json", None, "status",
                           f"status max_flights, but stopped_by member {sb} flew {len(m.flights)} of {mf} "
                           f"flights, the last not ending at time {fmt(T)}")
        self.check(st in ("completed", "max_time", "max_flights", "interrupted"), "summary.json", None,
                   "status", f"status {st} for the kinematic searcher")

    def next_decision(self, t):
        """(time, members) of the first decision of any member at or after t: the end of a
        move (a flight's end, an arrival, a cut) where the member acts (detect, approach,
        mode_forage, a flight's start or the trial's stop); (inf, set()) when none."""
        cand = []
        for e in self.events:
            if e["kind"] in ("detect", "approach", "mode_forage") or \
                    (e["kind"] == "collect" and not e.get("pickup")):
                cand.append((e["t"], e["k"]))
        for m in self.members:
            for f in m.flights:
                if f["end"] != "stopped" and "te" in f:
                    cand.append((f["te"], m.k))
        tt = max(self.TT(m) for m in self.members)
        cand = [c for c in cand if c[0] >= t - tt]
        if not cand:
            return (np.inf, set())
        t0 = min(c[0] for c in cand)
        return (t0, {k for (tc, k) in cand if tc <= t0 + tt})

    # ------------------------------------------------------------ clusters
    def check_clusters(self):
        S = self.S
        clusters = S.get("clusters", [])
        nc = len(clusters)
        tt = max(self.TT(m) for m in self.members)
        for c in range(nc):
            C = clusters[c]
            fdt, fm = C.get("first_detection_time"), C.get("first_member")
            ev = self.found.get(c)
            if fdt is None:
                self.check(ev is None and fm == -1, "summary.json", None, "cluster-found",
                           f"cluster {c} not found in the summary (first_member {fm}) but cluster_found "
                           f"at events.csv:{ev['line'] if ev else None}")
            elif self.check(ev is not None, "summary.json", None, "cluster-found",
                            f"cluster {c} found at {fmt(fdt)} but no cluster_found event"):
                k, t, j, ln = ev["k"], ev["t"], ev["j"], ev["line"]
                m = self.members[k]
                self.check(t == fdt and k == fm, "events.csv", ln, "cluster-found",
                           f"cluster {c}'s cluster_found by member {k} at t={fmt(t)}, the summary says "
                           f"first_member {fm} at first_detection_time {fmt(fdt)}")
                ok = j is not None and 0 <= j < self.n and self.rcl[j] == c
                if self.check(ok, "events.csv", ln, "cluster-found",
                              f"cluster {c}'s cluster_found names reward {j} of cluster "
                              f"{self.rcl[j] if ok or (j is not None and 0 <= j < self.n) else None}"):
                    d = self.dist(self.pos(m, t), self.R[j])
                    self.check(d <= m.rd + POS, "events.csv", ln, "cluster-found",
                               f"cluster {c} found from {fmt(d)} m of reward {j}, member {k}'s r_d={fmt(m.rd)}")
                    if self.df:
                        cl = self.coll_line.get(j)
                        self.check(cl is None or cl > ln, "events.csv", ln, "cluster-found",
                                   f"cluster {c} found by its reward {j}, collected at events.csv:{cl}")
                    else:
                        self.check(self.hidden_state(m, j, t, ln) != "sure", "events.csv", ln, "cluster-found",
                                   f"cluster {c} found by its reward {j}, hidden for member {k}")
                # at a detect or a look of that member at that moment
                pts = [x for x in self.detect_pts if x[0] == k and abs(x[1] - t) <= tt] + \
                      [x for x in self.looks if x[0] == k and abs(x[1] - t) <= tt]
                nxt = [self.events[i] for i in m.events if abs(self.events[i]["t"] - t) <= tt and
                       self.events[i]["kind"] in ("detect", "approach", "mode_forage", "mode_collect")]
                self.check(bool(pts) or bool(nxt), "events.csv", ln, "cluster-found",
                           f"cluster {c} found by member {k} at t={fmt(t)}, neither a detection nor a look")
                dd = C.get("first_detection_distance")
                sd = self.s_at(m, fdt)
                self.check(dd is not None and abs(dd - sd) <= 2 * POS + REL_SUM * sd, "summary.json", None,
                           "cluster-summary", f"cluster {c}'s first_detection_distance {fmt(dd)}, member {fm}'s "
                                              f"path length at {fmt(fdt)} is {fmt(sd)}")
            # collections
            idx = np.nonzero(self.rcl == c)[0]
            got = [(self.coll_time[int(j)], self.coll_line[int(j)], int(j)) for j in idx if int(j) in self.coll_time]
            self.check(C.get("collected") == len(got), "summary.json", None, "cluster-summary",
                       f"cluster {c}'s collected {C.get('collected')}, events.csv has {len(got)}")
            self.check(C.get("count") == len(idx), "summary.json", None, "cluster-summary",
                       f"cluster {c}'s count {C.get('count')}, rewards.csv has {len(idx)}")
            fct, fcd, dep = C.get("first_collection_time"), C.get("first_collection_distance"), C.get("depleted_time")
            if got:
                t1, l1, j1 = min(got)
                self.check(fct == t1, "summary.json", None, "cluster-summary",
                           f"cluster {c}'s first_collection_time {fmt(fct)}, first collect at {fmt(t1)}")
                k1 = self.coll_by[j1]
                sd = self.s_at(self.members[k1], t1)
                self.check(fcd is not None and abs(fcd - sd) <= 2 * POS + REL_SUM * sd, "summary.json", None,
                           "cluster-summary", f"cluster {c}'s first_collection_distance {fmt(fcd)}, collecting "
                                              f"member {k1}'s path length then is {fmt(sd)}")
                if fdt is not None:
                    self.check(fdt <= t1 + tt, "summary.json", None, "cluster-registration",
                               f"cluster {c} first detected at {fmt(fdt)}, after its first collection {fmt(t1)}")
                else:
                    self.check(False, "summary.json", None, "cluster-registration",
                               f"cluster {c} collected at {fmt(t1)} but never detected")
            else:
                self.check(fct is None and fcd is None, "summary.json", None, "cluster-summary",
                           f"cluster {c} has first_collection_time {fmt(fct)}, nothing collected")
            if got and len(got) == len(idx):
                tl, ll, jl = max(got, key=lambda x: (x[0], x[1]))
                self.check(dep == tl, "summary.json", None, "cluster-summary",
                           f"cluster {c}'s depleted_time {fmt(dep)}, last collect at {fmt(tl)}")
                de = self.depleted_ev.get(c)
                if self.check(de is not None, "events.csv", None, "cluster-summary",
                              f"cluster {c} depleted at {fmt(tl)} without a cluster_depleted event"):
                    self.check(de["t"] == tl and de["k"] == self.coll_by[jl], "events.csv", de["line"],
                               "cluster-summary", f"cluster_depleted of {c} by member {de['k']} at {fmt(de['t'])}, "
                                                  f"member {self.coll_by[jl]} collected its last reward at {fmt(tl)}")
            else:
                self.check(dep is None and c not in self.depleted_ev, "summary.json", None, "cluster-summary",
                           f"cluster {c} depleted_time {fmt(dep)} with {len(got)} of {len(idx)} collected")
        # arrival_order
        order = S.get("arrival_order", [])
        fd = [(clusters[c]["first_detection_time"], c) for c in range(nc)
              if clusters[c].get("first_detection_time") is not None]
        ok = sorted(order) == sorted(c for _, c in fd) and \
            all(clusters[order[i]]["first_detection_time"] <= clusters[order[i + 1]]["first_detection_time"]
                for i in range(len(order) - 1))
        self.check(ok, "summary.json", None, "cluster-summary",
                   f"arrival_order {order}, first detections {sorted(fd)}")
        # registration: by the first detection / look that had one of the cluster's rewards in range
        fdts = [clusters[c].get("first_detection_time") for c in range(nc)]
        for (k, t, ln, j) in self.detect_pts:
            c = int(self.rcl[j])
            if c >= 0:
                self.check(fdts[c] is not None and fdts[c] <= t + tt, "events.csv", ln, "cluster-registration",
                           f"member {k} detects reward {j} of cluster {c} at t={fmt(t)}; the cluster's "
                           f"first_detection_time is {fmt(fdts[c])}")
        if nc == 0:
            return
        for (k, t, ln, p) in self.looks:
            m = self.members[k]
            d = self.dists(p)
            near = np.nonzero((d < m.rd - POS) & (self.rcl >= 0))[0]
            cls = {}
            for j in self.available_sure(m, near, t, ln if ln else 0):
                cls.setdefault(int(self.rcl[j]), j)
            for c, j in cls.items():
                self.check(fdts[c] is not None and fdts[c] <= t + tt, "events.csv", ln or None,
                           "cluster-registration",
                           f"member {k} looks at t={fmt(t)} with reward {j} of cluster {c} "
                           f"{fmt(float(d[j]))} m away (r_d={fmt(m.rd)}); the cluster's first_detection_time "
                           f"is {fmt(fdts[c])}")


def audit(run_dir):
    a = Auditor(run_dir)
    a.run()
    return a.out, a.checks, a.stats


def solo(solo_dir, team_dir):
    """NDF: member 0 of the team writes the single searcher's rows, exactly."""
    out, checks = [], 0
    s = json.load(open(os.path.join(solo_dir, "summary.json")))
    t = json.load(open(os.path.join(team_dir, "summary.json")))
    if t["world"]["search"]["foraging"] != "non_destructive":
        raise Malformed(f"{team_dir}: --solo applies to non-destructive teams")
    if s["seed"] != t["seed"]:
        raise Malformed(f"--solo: seeds differ ({s['seed']}, {t['seed']})")
    for name in ("trajectory.csv", "flights.csv", "events.csv"):
        a = open(os.path.join(solo_dir, name)).read().splitlines()
        b = open(os.path.join(team_dir, name)).read().splitlines()
        b0 = [b[0]] + [r for r in b[1:] if r.rsplit(",", 1)[1] == "0"]
        if a[-1].rsplit(",", 1)[1] != "0":
            raise Malformed(f"{solo_dir}/{name}: not a single searcher")
        for i in range(max(len(a), len(b0))):
            checks += 1
            x = a[i] if i < len(a) else None
            y = b0[i] if i < len(b0) else None
            if x != y:
                out.append(f"{team_dir}/{name}: solo-path: member 0's row {i + 1} is {y!r}, the single "
                           f"searcher's ({solo_dir}) is {x!r}")
                break
    return out, checks


def main(argv):
    args = argv[1:]
    if not args or args[0] in ("-h", "--help"):
        print(__doc__.split("\n\n")[1])
        return 2
    total_v, total_c, folders = 0, 0, 0
    stats = {}
    show = False
    if "--stats" in args:
        args.remove("--stats")
        show = True
    try:
        if args[0] == "--solo":
            if len(args) != 3:
                print("usage: audit_team.py --solo SOLO_DIR TEAM_DIR", file=sys.stderr)
                return 2
            out, c = solo(args[1], args[2])
            for line in out:
                print(line)
            print(f"audit_team: solo comparison, {c} checks, {len(out)} violations")
            return 1 if out else 0
        for d in args:
            out, c, st = audit(d)
            folders += 1
            for line in out:
                print(line)
            total_v += len(out)
            total_c += c
            for key, val in st.items():
                stats[key] = max(stats.get(key, 0), val) if key.startswith("max_") else stats.get(key, 0) + val
    except Malformed as e:
        print(f"malformed: {e}")
        return 2
    print(f"audit_team: {folders} folders, {total_c} checks, {total_v} violations")
    if show:
        print("audit_team stats: " + ", ".join(f"{k}={fmt(v)}" for k, v in stats.items()))
    return 1 if total_v else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
