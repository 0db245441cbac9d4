#!/usr/bin/python3
"""Independent brute-force auditor for levysim run folders.

    audit_run.py RUN_DIR [RUN_DIR...]

Prints one line per violation, then `audit: N folders, M checks, K violations`.
Exit status: 0 no violation, 1 violations, 2 unreadable or malformed input.
Importable: `audit(run_dir) -> list[str]` (raises `Malformed`).

Written from the model specification only (no simulator source was read): the path is
rebuilt from trajectory.csv, the events are replayed in file order, and every geometric
claim is re-derived by brute force (every path piece against every reward, numpy).

Conventions
-----------
* "line L" in a message is the line of the CSV file (the header is line 1).
* Distances in a periodic arena are minimum-image distances. Trajectory segments lie
  inside the arena (wraps split them), so a reward's nearest image is found per *piece*:
  long segments are cut into pieces shorter than L_min - 2 R_max, for which the image
  nearest the piece midpoint is the only one that can come within R_max (any other
  image is farther than L/2 - len/2 > R_max on some axis). All threshold questions
  ("closer than r_d", "within c", "farther than r_o") are then exact.

Tolerances (one place, justified)
---------------------------------
* REL = 1e-9: the relative tolerance the specification asks for (radii, lengths).
* ROUND = 1e-12: an absolute floor proportional to the coordinate scale. Doubles of
  magnitude X carry rounding ~1.1e-16 X per operation; a handful of operations stay far
  below 1e-12 X, so this floor never hides a real error of consequence (1e-9 m in a
  1000 m arena) while absorbing the simulator's and our own rounding.
* Radius comparisons against R (r_d, c, r_o): tol_R = REL*R + ROUND*scale.
* Position equality (event vs path, visit vs reward, inside-arena): POS = REL*scale,
  scale = the largest arena extent (the specification's "1e-9 x scale").
* Time equality: TT = POS/speed + ROUND*T_end: the time needed to move POS, plus the
  rounding of a clock that has reached T_end.
* Where a tolerance band makes a case ambiguous (a path that grazes a sphere to within
  the tolerance) the auditor accepts either outcome and never reports it.
* Measured on real runs (arenas of 50-200 m): |distance - r_d| at detect events
  <= 7e-14 m, |distance - c| at arrivals <= 8e-15 m, |segment length - speed x dt|
  <= 5e-13 m; the tolerances above are 4-5 orders of magnitude larger, and 4-7 orders
  smaller than any injected fault (0.01 m).

Choices where the specification is silent or ambiguous
------------------------------------------------------
* No `search.collect` in summary.world: the old binary, treated as `arrival`.
* A forage piece that *starts* strictly inside the r_d ball of an available reward is
  not reported as a missed detection ("a ball behind the start is no detection"); the
  cause, being inside such a ball when Mode A resumes, is what check_mode_forage
  reports (the rule "at mode_forage none within r_d, except hidden ones in NDF").
  A piece that starts outside and goes strictly inside is a missed detection.
* NDF hidden set: hidden from the visit (event order) until the first instant the
  path, in either mode, is farther than r_o from the reward (continuous, from the
  segments). A reward is "available" only when surely released (beyond r_o + tol);
  between r_o - tol and r_o + tol it is ambiguous and never reported either way.
* Detection ties: rewards within tol of r_d at the end of a detecting segment count
  as entered at the same point; the detect must name the lowest index among them.
* A mode_forage written at the stop time right before `end` while an approach is
  unfinished closes the interrupted Mode B; it is not held to the mode_forage rule.
* cluster_found is checked with the necessary conditions only (at a detection or
  Mode B look-again time, a reward of the cluster within r_d there, not before the
  path first comes within r_d of one of its rewards, not after the first
  detect/approach/collect/visit of one of its rewards); whether *every* look-again
  registers *every* cluster in range is not asserted.
* arrival_order: clusters with equal first_detection_time may come in any order.
* c == r_d with `path`: a reward collected at the instant it would be detected is
  no longer available, so a detect event for it is reported (detect only available
  rewards), as is a Mode B episode without an approach.
"""

import csv
import json
import math
import os
import sys

import numpy as np

REL = 1e-9
ROUND = 1e-12

TRAJ_HEADER = ["t", "x", "y", "z", "mode"]
FLIGHT_HEADER = ["index", "t_start", "x0", "y0", "z0", "commanded_length",
                 "executed_length", "end"]
EVENT_HEADER = ["t", "kind", "reward", "cluster", "x", "y", "z"]
REWARD_HEADER = ["index", "cluster", "x", "y", "z", "collected_time"]
EVENT_KINDS = {"detect", "mode_collect", "approach", "collect", "visit",
               "cluster_found", "cluster_depleted", "mode_forage", "end"}
FLIGHT_ENDS = {"completed", "detection", "boundary", "stopped", "failed"}
# Chunk size for piece x reward matrices (elements); keeps memory ~100 MB at most.
CHUNK = 300_000


class Malformed(Exception):
    """Unreadable or malformed run folder (missing file, bad header, bad number)."""


# ----------------------------------------------------------------------------- reading

def _read_csv(path, header, prefix=False):
    """Rows of a CSV file whose header must equal `header` (or start with it)."""
    if not os.path.isfile(path):
        raise Malformed(f"{path}: missing file")
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise Malformed(f"{path}: unreadable: {e}")
    if not rows:
        raise Malformed(f"{path}: empty file, no header")
    hdr = rows[0]
    ok = hdr[:len(header)] == header if prefix else hdr == header
    if not ok:
        raise Malformed(f"{path}: bad header {hdr!r}, expected {header!r}"
                        f"{' (prefix)' if prefix else ''}")
    for i, r in enumerate(rows[1:]):
        if len(r) != len(hdr):
            raise Malformed(f"{path} line {i + 2}: {len(r)} fields, header has {len(hdr)}")
    return rows[1:]


def _num(s, where, optional=False):
    if s == "":
        if optional:
            return None
        raise Malformed(f"{where}: empty number")
    try:
        return float(s)
    except ValueError:
        raise Malformed(f"{where}: not a number: {s!r}")


def _int(s, where, optional=False):
    if s == "":
        if optional:
            return -1
        raise Malformed(f"{where}: empty integer")
    try:
        return int(s)
    except ValueError:
        raise Malformed(f"{where}: not an integer: {s!r}")


def _get(d, path, where="summary.json"):
    cur = d
    for k in path.split("."):
        if not isinstance(cur, dict) or k not in cur:
            raise Malformed(f"{where}: missing key {path}")
        cur = cur[k]
    return cur


def _close(a, b, rel=REL, abs_=0.0):
    return abs(a - b) <= rel * max(abs(a), abs(b)) + abs_


def _fmt(x):
    return f"{x:.17g}" if isinstance(x, float) else str(x)


# ----------------------------------------------------------------------------- auditor

class Auditor:
    """One run folder: loads it, derives the replay state, runs every check."""

    def __init__(self, run_dir):
        self.dir = run_dir.rstrip("/")
        self.violations = []
        self.nchecks = 0
        self._load()
        self._derive()

    # ------------------------------------------------------------------ reporting
    def bad(self, file, where, what):
        self.violations.append(f"{self.dir}: {file} {where}: {what}")

    def count(self, n=1):
        self.nchecks += int(n)

    # ------------------------------------------------------------------ loading
    def _load(self):
        p = os.path.join(self.dir, "summary.json")
        if not os.path.isfile(p):
            raise Malformed(f"{p}: missing file")
        try:
            with open(p) as f:
                self.summary = json.load(f)
        except (OSError, ValueError) as e:
            raise Malformed(f"{p}: unreadable JSON: {e}")
        S = self.summary
        for k in ("status", "time", "distance", "rewards_collected", "rewards_total",
                  "visits", "efficiency", "flights", "clusters", "arrival_order", "world"):
            _get(S, k)
        w = S["world"]
        self.D = int(_get(w, "dimensions"))
        if self.D not in (2, 3):
            raise Malformed(f"{p}: world.dimensions must be 2 or 3, got {self.D}")
        D = self.D
        self.lo = np.array(_get(w, "arena.min"), float)[:D]
        self.hi = np.array(_get(w, "arena.max"), float)[:D]
        if self.lo.shape != (D,) or self.hi.shape != (D,) or np.any(self.hi <= self.lo):
            raise Malformed(f"{p}: bad arena min/max")
        self.L = self.hi - self.lo
        self.boundary = _get(w, "arena.boundary")
        if self.boundary not in ("truncate", "reflect", "periodic"):
            raise Malformed(f"{p}: unknown arena.boundary {self.boundary!r}")
        self.periodic = self.boundary == "periodic"
        s = _get(w, "search")
        self.rd = float(_get(s, "detection_radius"))
        self.c = float(_get(s, "collect_radius"))
        self.ro = float(s.get("restart_distance") if s.get("restart_distance") is not None
                        else self.rd)
        self.speed = float(_get(s, "speed"))
        self.foraging = _get(s, "foraging")
        if self.foraging not in ("destructive", "non_destructive"):
            raise Malformed(f"{p}: unknown search.foraging {self.foraging!r}")
        self.ndf = self.foraging == "non_destructive"
        # search.collect is new: a summary without it was written by the binary that
        # always behaved as `arrival` (brief: "then treat as the old behaviour").
        self.collect = s.get("collect", "arrival") or "arrival"
        if self.collect not in ("picked", "arrival", "path"):
            raise Malformed(f"{p}: unknown search.collect {self.collect!r}")
        self.policy = s.get("policy")
        self.stop = w.get("stop", {}) or {}
        self.start = np.array(_get(w, "start"), float)[:D]
        if self.speed <= 0 or self.rd <= 0 or self.c < 0:
            raise Malformed(f"{p}: non-positive speed/detection_radius or negative collect_radius")

        self.scale = float(max(np.max(self.L), np.max(np.abs(self.lo)), np.max(np.abs(self.hi))))
        self.POS = REL * self.scale
        self.T_end = float(S["time"])
        self.TT = self.POS / self.speed + ROUND * max(1.0, abs(self.T_end))

        # --- trajectory.csv
        fn = os.path.join(self.dir, "trajectory.csv")
        rows = _read_csv(fn, TRAJ_HEADER)
        if not rows:
            raise Malformed(f"{fn}: no vertices")
        self.T = np.array([_num(r[0], f"{fn} line {i + 2}") for i, r in enumerate(rows)])
        P3 = np.array([[_num(v, f"{fn} line {i + 2}") for v in r[1:4]] for i, r in enumerate(rows)])
        self.mode = np.array([r[4] for r in rows])
        self.P3traj = P3
        self.P = P3[:, :D].copy()

        # --- flights.csv
        fn = os.path.join(self.dir, "flights.csv")
        rows = _read_csv(fn, FLIGHT_HEADER, prefix=True)
        self.f_index = np.array([_int(r[0], f"{fn} line {i + 2}") for i, r in enumerate(rows)], int)
        self.f_t = np.array([_num(r[1], f"{fn} line {i + 2}") for i, r in enumerate(rows)])
        F3 = np.array([[_num(v, f"{fn} line {i + 2}") for v in r[2:5]] for i, r in enumerate(rows)]).reshape(-1, 3)
        self.f_p3 = F3
        self.f_p = F3[:, :D]
        self.f_cmd = np.array([_num(r[5], f"{fn} line {i + 2}") for i, r in enumerate(rows)])
        self.f_exe = np.array([_num(r[6], f"{fn} line {i + 2}") for i, r in enumerate(rows)])
        self.f_end = [r[7] for r in rows]

        # --- events.csv
        fn = os.path.join(self.dir, "events.csv")
        rows = _read_csv(fn, EVENT_HEADER)
        self.e_t = np.array([_num(r[0], f"{fn} line {i + 2}") for i, r in enumerate(rows)])
        self.e_kind = [r[1] for r in rows]
        self.e_rew = np.array([_int(r[2], f"{fn} line {i + 2}", True) for i, r in enumerate(rows)], int)
        self.e_cl = np.array([_int(r[3], f"{fn} line {i + 2}", True) for i, r in enumerate(rows)], int)
        E3 = np.array([[_num(v, f"{fn} line {i + 2}") for v in r[4:7]] for i, r in enumerate(rows)]).reshape(-1, 3)
        self.e_p3 = E3
        self.e_p = E3[:, :D]

        # --- rewards.csv
        fn = os.path.join(self.dir, "rewards.csv")
        rows = _read_csv(fn, REWARD_HEADER)
        self.r_index = np.array([_int(r[0], f"{fn} line {i + 2}") for i, r in enumerate(rows)], int)
        self.r_cl = np.array([_int(r[1], f"{fn} line {i + 2}", True) for i, r in enumerate(rows)], int)
        R3 = np.array([[_num(v, f"{fn} line {i + 2}") for v in r[2:5]] for i, r in enumerate(rows)]).reshape(-1, 3)
        self.r_p3 = R3
        self.Q = R3[:, :D].copy()
        ct = [_num(r[5], f"{fn} line {i + 2}", optional=True) for i, r in enumerate(rows)]
        self.r_ct = np.array([np.nan if v is None else v for v in ct])
        self.N = len(rows)
        for k in range(len(self.e_t)):
            if self.e_rew[k] >= self.N or self.e_rew[k] < -1:
                raise Malformed(f"events.csv line {k + 2}: reward index {self.e_rew[k]} out of range")
        # Rewards are addressed by their index column; the file order must be 0..N-1
        # (checked in check_rewards_file); here we only need a usable mapping.
        if not np.array_equal(self.r_index, np.arange(self.N)):
            raise Malformed(f"rewards.csv: index column is not 0..{self.N - 1} in order")

    # ------------------------------------------------------------------ geometry
    def mi(self, d):
        """Minimum-image displacement (identity unless periodic)."""
        if self.periodic:
            return d - self.L * np.round(d / self.L)
        return d

    def tol(self, R):
        return REL * R + ROUND * self.scale

    def dist_to_rewards(self, x):
        """Distances from point x to every reward (minimum image)."""
        d = self.mi(self.Q - x[None, :])
        return np.sqrt((d * d).sum(1))

    def geom(self, A, B, Q):
        """Piece x reward geometry for pieces A->B (m,D) and points Q (n,D).

        Returns d_start, d_end, d_min, s_un (projection parameter on the line, unclipped),
        h2 (squared distance to the line), ahead (reward ahead of the piece end,
        i.e. distance still decreasing there) and ell (piece lengths)."""
        u = B - A
        if self.periodic:
            mid = 0.5 * (A + B)
            Qi = mid[:, None, :] + self.mi(Q[None, :, :] - mid[:, None, :])
        else:
            Qi = np.broadcast_to(Q[None, :, :], (A.shape[0],) + Q.shape)
        w = Qi - A[:, None, :]
        uu = (u * u).sum(1)
        safe = np.where(uu > 0, uu, 1.0)
        wu = np.einsum("mnd,md->mn", w, u)
        s_un = np.where(uu[:, None] > 0, wu / safe[:, None], 0.0)
        d_start = np.sqrt(np.einsum("mnd,mnd->mn", w, w))
        e = w - u[:, None, :]
        d_end = np.sqrt(np.einsum("mnd,mnd->mn", e, e))
        s = np.clip(s_un, 0.0, 1.0)
        cpt = w - s[:, :, None] * u[:, None, :]
        d_min = np.sqrt(np.einsum("mnd,mnd->mn", cpt, cpt))
        hp = w - s_un[:, :, None] * u[:, None, :]
        h2 = np.einsum("mnd,mnd->mn", hp, hp)
        ahead = np.einsum("mnd,md->mn", e, u) > 0
        return d_start, d_end, d_min, s_un, h2, ahead, np.sqrt(uu)

    # ------------------------------------------------------------------ derived state
    def _derive(self):
        n = len(self.T)
        dP = self.P[1:] - self.P[:-1]
        dt = self.T[1:] - self.T[:-1]
        # A wrap: two consecutive rows at the same time, far apart on some axis, in a
        # periodic arena (validated in check_trajectory_kinematics).
        if self.periodic and n > 1:
            self.wrap = (np.abs(dt) <= self.TT) & np.any(np.abs(dP) > 0.5 * self.L, axis=1)
        else:
            self.wrap = np.zeros(max(n - 1, 0), bool)
        self.seglen = np.where(self.wrap, 0.0, np.sqrt((dP * dP).sum(1)))
        self.cum = np.concatenate([[0.0], np.cumsum(self.seglen)])
        # Mode of segment j (vertex j -> j+1) is the mode written on vertex j+1.
        self.segmode = self.mode[1:]

        # Pieces: non-wrap segments, cut so that one periodic image suffices.
        Rmax = max(self.rd, self.ro, self.c)
        Rmax += self.tol(Rmax)
        maxlen = np.inf
        if self.periodic:
            maxlen = 0.5 * (float(np.min(self.L)) - 2.0 * Rmax)
            if maxlen <= 0:
                raise Malformed(f"{self.dir}: auditor limitation: a radius >= L/2 in a periodic arena")
        A, B, ta, tb, seg, last = [], [], [], [], [], []
        for j in np.nonzero(~self.wrap)[0] if n > 1 else []:
            k = 1 if not np.isfinite(maxlen) else max(1, int(math.ceil(self.seglen[j] / maxlen)))
            p0, p1 = self.P[j], self.P[j + 1]
            for i in range(k):
                f0, f1 = i / k, (i + 1) / k
                A.append(p0 if i == 0 else p0 + f0 * (p1 - p0))
                B.append(p1 if i == k - 1 else p0 + f1 * (p1 - p0))
                ta.append(self.T[j] + f0 * dt[j])
                tb.append(self.T[j + 1] if i == k - 1 else self.T[j] + f1 * dt[j])
                seg.append(j)
                last.append(i == k - 1)
        D = self.D
        self.pA = np.array(A, float).reshape(-1, D)
        self.pB = np.array(B, float).reshape(-1, D)
        self.pta = np.array(ta, float)
        self.ptb = np.array(tb, float)
        self.pseg = np.array(seg, int)
        self.plast = np.array(last, bool)
        self.pforage = (self.segmode[self.pseg] == "forage") if len(seg) else np.zeros(0, bool)

        # Per-reward event bookkeeping (file order): first collect/visit event index.
        E = len(self.e_t)
        self.first_take_ev = np.full(self.N, E + 1, int)   # event index, E+1 = never
        self.first_take_t = np.full(self.N, np.inf)
        self.take_events = []
        for k in range(E):
            if self.e_kind[k] in ("collect", "visit") and self.e_rew[k] >= 0:
                r = self.e_rew[k]
                self.take_events.append(k)
                if self.first_take_ev[r] > E:
                    self.first_take_ev[r] = k
                    self.first_take_t[r] = self.e_t[k]
        # DF: a reward is dead from its first collect on.
        self.t_dead = self.first_take_t if not self.ndf else np.full(self.N, np.inf)

        # NDF hidden intervals, computed from the path (not from events): for each visit,
        # the first time the path is farther than r_o -/+ tol from the reward.
        self.visits = {}   # reward -> list of (event index, t_visit, rel_early, rel_late)
        if self.ndf:
            for k in self.take_events:
                if self.e_kind[k] != "visit":
                    continue
                r = self.e_rew[k]
                re, rl = self._release_times(self.Q[r], self.e_t[k])
                self.visits.setdefault(r, []).append((k, self.e_t[k], re, rl))
        # Path positions at event times.
        self.e_pathdist = self._event_path_match()

    def _release_times(self, q, t_v):
        """First times after t_v at which the path is farther than r_o - tol (early)
        and r_o + tol (late) from q. On a straight piece the distance is convex, so the
        first piece whose end is outside the ball holds the first exit point."""
        t_o = self.tol(self.ro)
        out = []
        k0 = int(np.searchsorted(self.pta, t_v - self.TT, "left"))
        for R in (self.ro - t_o, self.ro + t_o):
            k, res = k0, np.inf
            W = 64
            while k < len(self.pta):
                sl = slice(k, min(k + W, len(self.pta)))
                ds, de, dm, s_un, h2, ahead, ell = self.geom(self.pA[sl], self.pB[sl], q[None, :])
                ds, de, s_un, h2 = ds[:, 0], de[:, 0], s_un[:, 0], h2[:, 0]
                hit = np.nonzero((de > R) | (ds > R))[0]
                if len(hit):
                    i = hit[0]
                    g = sl.start + i
                    if ds[i] > R:
                        res = self.pta[g]
                    else:
                        s_out = s_un[i] + math.sqrt(max(R * R - h2[i], 0.0)) / max(ell[i], 1e-300)
                        s_out = min(max(s_out, 0.0), 1.0)
                        res = self.pta[g] + s_out * (self.ptb[g] - self.pta[g])
                    break
                k = sl.stop
                W *= 2
            out.append(res)
        return out[0], out[1]

    def path_at(self, t):
        """Interpolated path position at time t (None outside the path)."""
        n = len(self.T)
        j = int(np.searchsorted(self.T, t, "right")) - 1
        if j < 0 or j >= n:
            return None
        if j == n - 1 or self.wrap[j] or self.T[j + 1] <= self.T[j]:
            return self.P[j]
        f = (t - self.T[j]) / (self.T[j + 1] - self.T[j])
        return self.P[j] + f * (self.P[j + 1] - self.P[j])

    def cumdist_at(self, t):
        """Path length flown up to time t."""
        n = len(self.T)
        j = int(np.searchsorted(self.T, t, "right")) - 1
        if j < 0:
            return 0.0
        if j >= n - 1:
            return float(self.cum[-1])
        if self.wrap[j] or self.T[j + 1] <= self.T[j]:
            return float(self.cum[j])
        f = (t - self.T[j]) / (self.T[j + 1] - self.T[j])
        return float(self.cum[j] + f * self.seglen[j])

    def _event_path_match(self):
        """For each event: the smallest distance between its position and the path at
        its time (vertices within TT of the time, or the interpolated point)."""
        E = len(self.e_t)
        best = np.full(E, np.inf)
        for k in range(E):
            t, x = self.e_t[k], self.e_p[k]
            lo = int(np.searchsorted(self.T, t - self.TT, "left"))
            hi = int(np.searchsorted(self.T, t + self.TT, "right"))
            cands = [self.P[lo:hi]] if hi > lo else []
            p = self.path_at(t)
            if p is not None:
                cands.append(p[None, :])
            if cands:
                C = np.concatenate(cands)
                d = self.mi(C - x[None, :])
                best[k] = float(np.sqrt((d * d).sum(1)).min())
        return best

    def vertex_of_event(self, k, prefer_mode=None):
        """Index of a trajectory vertex at event k's time and position (within TT and
        POS), or -1. Several rows can share a time and place (a mode switch); then the
        last one written in `prefer_mode` is returned when there is one."""
        t, x = self.e_t[k], self.e_p[k]
        lo = int(np.searchsorted(self.T, t - self.TT, "left"))
        hi = int(np.searchsorted(self.T, t + self.TT, "right"))
        ok = []
        for j in range(lo, hi):
            d = self.mi(self.P[j] - x)
            if float(np.sqrt((d * d).sum())) <= self.POS:
                ok.append(j)
        if not ok:
            return -1
        pref = [j for j in ok if prefer_mode is not None and self.mode[j] == prefer_mode and j > 0]
        return pref[-1] if pref else ok[-1]

    def ndf_state(self, r, t, ev=None):
        """NDF status of reward r at time t: 'available', 'hidden' or 'ambiguous'.
        Hidden from a visit (event index < ev when given, else time <= t) until the path
        is first farther than r_o; ambiguous inside the tolerance band."""
        last = None
        for (k, tv, re, rl) in self.visits.get(r, []):
            if (ev is not None and k < ev) or (ev is None and tv <= t):
                last = (k, tv, re, rl)
        if last is None:
            return "available"
        _, tv, re, rl = last
        if t >= rl:
            return "available"
        if t < re:
            return "hidden"
        return "ambiguous"

    def available_at_event(self, k, idx=None):
        """Booleans for rewards idx (default all): surely available at event k (DF:
        alive, i.e. not collected by an earlier event; NDF: neither hidden nor
        ambiguous at the event's time, counting visits written before event k)."""
        idx = np.arange(self.N) if idx is None else np.asarray(idx, int)
        if not self.ndf:
            return self.first_take_ev[idx] > k
        return np.array([self.ndf_state(r, self.e_t[k], ev=k) == "available" for r in idx], bool)

    # ------------------------------------------------------------------ running
    def run(self):
        for chk in CHECKS:
            chk(self)
        return self.violations, self.nchecks


# ============================================================================ checks
# Each check is a function of the Auditor; its docstring states the rule it checks.

def check_files(a):
    """File-level consistency: 2D runs have z = 0 in every file; reward rows lie in the
    arena; reward clusters index summary.clusters; modes and flight ends are known."""
    if a.D == 2:
        for name, arr in (("trajectory.csv", a.P3traj), ("flights.csv", a.f_p3),
                          ("events.csv", a.e_p3), ("rewards.csv", a.r_p3)):
            a.count(len(arr))
            for i in np.nonzero(arr[:, 2] != 0)[0][:20]:
                a.bad(name, f"line {i + 2}", f"z = {_fmt(arr[i, 2])} in a 2D run")
    tolA = REL * a.L
    a.count(a.N)
    out = np.nonzero(np.any((a.Q < a.lo - tolA) | (a.Q > a.hi + tolA), axis=1))[0]
    for i in out:
        a.bad("rewards.csv", f"line {i + 2}", f"reward {i} outside the arena: {a.Q[i].tolist()}")
    ncl = len(a.summary["clusters"])
    for i in np.nonzero((a.r_cl < -1) | ((a.r_cl >= ncl) & (a.r_cl != -1)))[0]:
        a.bad("rewards.csv", f"line {i + 2}", f"cluster {a.r_cl[i]} not in summary.clusters (n={ncl})")
    a.count(len(a.mode))
    for i in np.nonzero((a.mode != "forage") & (a.mode != "collect"))[0][:20]:
        a.bad("trajectory.csv", f"line {i + 2}", f"unknown mode {a.mode[i]!r}")
    for i, e in enumerate(a.f_end):
        a.count()
        if e not in FLIGHT_ENDS:
            a.bad("flights.csv", f"line {i + 2}", f"unknown end {e!r}")
    for k, kind in enumerate(a.e_kind):
        a.count()
        if kind not in EVENT_KINDS:
            a.bad("events.csv", f"line {k + 2}", f"unknown event kind {kind!r}")
        elif kind in ("detect", "approach", "collect", "visit") and a.e_rew[k] < 0:
            a.bad("events.csv", f"line {k + 2}", f"{kind} without a reward")
        elif kind in ("cluster_found", "cluster_depleted") and not (0 <= a.e_cl[k] < ncl):
            a.bad("events.csv", f"line {k + 2}", f"{kind} with cluster {a.e_cl[k]} not in 0..{ncl - 1}")
        if a.e_rew[k] >= 0 and a.e_cl[k] != a.r_cl[a.e_rew[k]] and kind != "cluster_depleted":
            a.bad("events.csv", f"line {k + 2}",
                  f"{kind}: cluster column {a.e_cl[k]} but reward {a.e_rew[k]} is in cluster {a.r_cl[a.e_rew[k]]}")


def check_trajectory_kinematics(a):
    """Path: starts at world.start at t = 0; every vertex inside the arena (REL x arena
    size); time never decreases; every non-wrap segment has length = speed x duration
    (REL relative, plus the rounding floor); wraps only in periodic arenas, between
    opposite faces with the other coordinates equal; total length = summary distance;
    last time = summary time."""
    n = len(a.T)
    a.count(2)
    if a.T[0] != 0.0:
        a.bad("trajectory.csv", "line 2", f"path does not start at t = 0 (t = {_fmt(a.T[0])})")
    if np.linalg.norm(a.mi(a.P[0] - a.start)) > a.POS:
        a.bad("trajectory.csv", "line 2", f"path does not start at world.start {a.start.tolist()}: {a.P[0].tolist()}")
    tolA = REL * a.L
    a.count(n)
    for i in np.nonzero(np.any((a.P < a.lo - tolA) | (a.P > a.hi + tolA), axis=1))[0][:50]:
        a.bad("trajectory.csv", f"line {i + 2}", f"vertex outside the arena: {a.P[i].tolist()}")
    if n < 2:
        return
    dt = np.diff(a.T)
    a.count(n - 1)
    for j in np.nonzero(dt < 0)[0][:50]:
        a.bad("trajectory.csv", f"line {j + 3}", f"time decreases: {_fmt(a.T[j])} -> {_fmt(a.T[j + 1])}")
    # Segment length vs speed x duration.
    nonwrap = ~a.wrap
    vdt = a.speed * dt
    err = np.abs(a.seglen - vdt)
    lim = REL * np.maximum(a.seglen, vdt) + ROUND * (a.scale + a.speed * abs(a.T_end))
    a.count(int(nonwrap.sum()))
    for j in np.nonzero(nonwrap & (err > lim))[0][:50]:
        a.bad("trajectory.csv", f"lines {j + 2}-{j + 3}",
              f"segment length {_fmt(a.seglen[j])} != speed*duration {_fmt(vdt[j])} (dt = {_fmt(dt[j])})")
    # Wraps.
    for j in np.nonzero(a.wrap)[0]:
        a.count()
        p0, p1 = a.P[j], a.P[j + 1]
        ok = True
        for ax in range(a.D):
            if abs(p1[ax] - p0[ax]) > 0.5 * a.L[ax]:
                on = (abs(p0[ax] - a.lo[ax]) <= a.POS and abs(p1[ax] - a.hi[ax]) <= a.POS) or \
                     (abs(p0[ax] - a.hi[ax]) <= a.POS and abs(p1[ax] - a.lo[ax]) <= a.POS)
                ok &= on
            else:
                ok &= abs(p1[ax] - p0[ax]) <= a.POS
        if not ok:
            a.bad("trajectory.csv", f"lines {j + 2}-{j + 3}",
                  f"jump at t = {_fmt(a.T[j])} is not a wrap between opposite faces: {p0.tolist()} -> {p1.tolist()}")
    # Totals.
    total = float(a.cum[-1])
    a.count(2)
    if not _close(total, float(a.summary["distance"]), abs_=ROUND * a.scale):
        a.bad("summary.json", "distance", f"summary distance {_fmt(a.summary['distance'])} != path length {_fmt(total)}")
    if not _close(float(a.T[-1]), a.T_end, abs_=a.TT):
        a.bad("summary.json", "time", f"summary time {_fmt(a.T_end)} != last vertex time {_fmt(float(a.T[-1]))}")


def check_events_on_path(a):
    """Every event's position is the searcher's position at its time (the path,
    interpolated within a segment, or a vertex at that time), within POS; event times
    never decrease; `end` is the last event, once, at summary time and the last vertex."""
    E = len(a.e_t)
    a.count(E)
    for k in np.nonzero(a.e_pathdist > a.POS)[0][:100]:
        a.bad("events.csv", f"line {k + 2}",
              f"{a.e_kind[k]} at t = {_fmt(a.e_t[k])}: position {a.e_p[k].tolist()} is "
              f"{_fmt(float(a.e_pathdist[k]))} m off the path")
    for k in np.nonzero(np.diff(a.e_t) < 0)[0][:50]:
        a.bad("events.csv", f"line {k + 3}", f"event time decreases: {_fmt(a.e_t[k])} -> {_fmt(a.e_t[k + 1])}")
    ends = [k for k in range(E) if a.e_kind[k] == "end"]
    a.count(3)
    if ends != [E - 1]:
        a.bad("events.csv", "end", f"`end` must be the last event, exactly once; found at lines {[k + 2 for k in ends]}")
    if E and a.e_kind[-1] == "end":
        if not _close(float(a.e_t[-1]), a.T_end, abs_=a.TT):
            a.bad("events.csv", f"line {E + 1}", f"end at t = {_fmt(a.e_t[-1])} != summary time {_fmt(a.T_end)}")
        if np.linalg.norm(a.mi(a.e_p[-1] - a.P[-1])) > a.POS:
            a.bad("events.csv", f"line {E + 1}", f"end position {a.e_p[-1].tolist()} != last vertex {a.P[-1].tolist()}")


def check_event_grammar(a):
    """Event order (the mode machine): detect only in Mode A, followed at the same time
    by mode_collect (cluster_found may come between); mode_collect without a detect
    only at t = 0; approach/collect/visit only in Mode B; collect only in DF (and in Mode
    A only for `path`), visit only in NDF; every approach's target is reached (its
    collect/visit) before the next approach or mode_forage; the first approach after a
    detect targets the detected reward; trajectory segments of positive duration carry
    the mode the events say the searcher was in; every Mode B episode has an approach."""
    state = "A"
    pending = None           # detected reward awaiting mode_collect
    target, reached = None, True
    after_detect = None
    mode_times = []          # (t, new mode)
    n_approach = 1
    E = len(a.e_t)
    # Mode B at t = 0 without a detect is legal only at t = 0.
    for k in range(E):
        kind, r, t = a.e_kind[k], a.e_rew[k], a.e_t[k]
        a.count()
        where = f"line {k + 2}"
        if kind == "detect":
            if state != "A":
                a.bad("events.csv", where, f"detect of reward {r} in Mode B (sensing is off in Mode B)")
            if pending is not None:
                a.bad("events.csv", where, f"detect of reward {r} while detect of {pending} awaits mode_collect")
            pending = (r, t)
        elif kind == "cluster_found":
            pass
        elif kind == "mode_collect":
            if state != "A":
                a.bad("events.csv", where, "mode_collect while already in Mode B")
            if pending is None:
                if t != 0.0:
                    a.bad("events.csv", where, f"mode_collect at t = {_fmt(t)} without a detect (only legal at t = 0)")
                after_detect = None
            else:
                if abs(t - pending[1]) > a.TT:
                    a.bad("events.csv", where, f"mode_collect at {_fmt(t)} is not at its detect time {_fmt(pending[1])}")
                if r >= 0 and r != pending[0]:
                    a.bad("events.csv", where, f"mode_collect names reward {r}, detect named {pending[0]}")
                after_detect = pending[0]
            pending = None
            state = "B"
            mode_times.append((t, "collect"))
            target, reached = None, True
            n_approach = 0
        elif kind == "approach":
            if state != "B":
                a.bad("events.csv", where, f"approach of reward {r} in Mode A")
            if not reached:
                a.bad("events.csv", where, f"approach of {r} before the previous target {target} was reached")
            if after_detect is not None and r != after_detect:
                a.bad("events.csv", where, f"first approach after detect targets {r}, the detected reward is {after_detect}")
            after_detect = None
            target, reached = r, False
            n_approach += 1
        elif kind in ("collect", "visit"):
            if kind == "collect" and a.ndf:
                a.bad("events.csv", where, "collect event in a non-destructive run")
            if kind == "visit" and not a.ndf:
                a.bad("events.csv", where, "visit event in a destructive run")
            if state != "B" and not (kind == "collect" and a.collect == "path"):
                a.bad("events.csv", where, f"{kind} of reward {r} in Mode A")
            if r == target:
                reached = True
        elif kind == "mode_forage":
            if state != "B":
                a.bad("events.csv", where, "mode_forage while in Mode A")
            if not reached and not _closing_mode_forage(a, k):
                a.bad("events.csv", where, f"mode_forage before the target {target} was reached")
            if n_approach == 0:
                a.bad("events.csv", where, "Mode B episode without any approach (Mode B starts with the "
                                           "detected reward as target)")
            state = "A"
            mode_times.append((t, "forage"))
            target, reached = None, True
        if kind != "detect" and kind != "cluster_found" and pending is not None and kind != "mode_collect":
            a.bad("events.csv", where, f"{kind} follows detect of {pending[0]} before mode_collect")
            pending = None
    # Segment labels versus event-derived mode.
    if len(a.T) < 2:
        return
    mt = np.array([m[0] for m in mode_times]) if mode_times else np.zeros(0)
    dt = np.diff(a.T)
    # Segments shorter than TT sit on a mode switch: their label is not decidable.
    pos = np.nonzero((dt > a.TT) & ~a.wrap)[0]
    a.count(len(pos))
    nbad = 0
    for j in pos:
        tm = 0.5 * (a.T[j] + a.T[j + 1])
        i = int(np.searchsorted(mt, tm, "right")) - 1
        expect = "forage" if i < 0 else mode_times[i][1]
        if a.segmode[j] != expect:
            nbad += 1
            if nbad <= 20:
                a.bad("trajectory.csv", f"line {j + 3}",
                      f"segment {_fmt(a.T[j])}..{_fmt(a.T[j + 1])} labelled {a.segmode[j]} but the events put the searcher in {expect}")


def check_forage_no_missed_detection(a):
    """THE KEY RULE. On every Mode A (forage) piece, no available reward comes strictly
    closer than r_d (by more than tol) when the piece starts outside its ball (a piece
    that starts inside is the mode_forage check's business; the spec: a ball behind the
    start is no detection). Available: DF alive (not collected before the piece starts);
    NDF not hidden, with hidden-from-visit-until-farther-than-r_o computed from the path.
    Also: a forage segment that ends at r_d (+-tol) from an available reward it is still
    approaching must carry a detect for the lowest-index such reward (ties)."""
    t_d = a.tol(a.rd)
    M = len(a.pta)
    if M == 0 or a.N == 0:
        return
    fidx = np.nonzero(a.pforage)[0]
    m = max(1, CHUNK // max(a.N, 1))
    missed = []
    touches = {}    # vertex index (segment end) -> list of (reward, distance)
    for c0 in range(0, len(fidx), m):
        g = fidx[c0:c0 + m]
        ds, de, dm, s_un, h2, ahead, ell = a.geom(a.pA[g], a.pB[g], a.Q)
        a.count(ds.size)
        ii, rr = np.nonzero((ds >= a.rd - t_d) & (dm < a.rd - t_d))
        for i, r in zip(ii, rr):
            missed.append((g[i], r, dm[i, r], s_un[i, r]))
        last = a.plast[g]
        ii, rr = np.nonzero(last[:, None] & (np.abs(de - a.rd) <= t_d) & ahead)
        for i, r in zip(ii, rr):
            touches.setdefault(a.pseg[g[i]] + 1, []).append((r, de[i, r]))

    def available_on_piece(p, r):
        ta = a.pta[p]
        if not a.ndf:
            return a.t_dead[r] > ta
        return a.ndf_state(r, ta) == "available"

    nrep = 0
    for (p, r, dmin, s) in missed:
        if not available_on_piece(p, r):
            continue
        nrep += 1
        j = a.pseg[p]
        s = min(max(s, 0.0), 1.0)
        tpt = a.pta[p] + s * (a.ptb[p] - a.pta[p])
        hid = ""
        if a.ndf and r in a.visits:
            k, tv, re, rl = [v for v in a.visits[r] if v[1] <= a.pta[p]][-1]
            hid = (f"; last visited at t = {_fmt(tv)} (events.csv line {k + 2}), "
                   f"path left its r_o ball at t = {_fmt(rl)}")
        a.bad("trajectory.csv", f"lines {j + 2}-{j + 3}",
              f"Mode A path passes {_fmt(float(dmin))} m (< r_d = {_fmt(a.rd)}) from available reward {r} "
              f"at t ~ {_fmt(float(tpt))} without a detection{hid}")

    # Detections at segment ends.
    detects = {}
    for k in range(len(a.e_t)):
        if a.e_kind[k] == "detect":
            detects.setdefault(a.vertex_of_event(k, "forage"), []).append(k)
    for v, lst in touches.items():
        av = [(r, d) for (r, d) in lst
              if (a.t_dead[r] > a.T[v - 1] if not a.ndf else a.ndf_state(r, a.T[v - 1]) == "available")]
        a.count()
        if not av:
            continue
        rmin = min(r for r, _ in av)
        got = [a.e_rew[k] for k in detects.get(v, [])]
        if not got:
            a.bad("trajectory.csv", f"line {v + 2}",
                  f"forage segment ends at r_d ({_fmt(float(dict(av)[rmin]))} m) from available reward {rmin} "
                  f"at t = {_fmt(a.T[v])} with no detect event")
        elif rmin not in got:
            a.bad("events.csv", f"line {detects[v][0] + 2}",
                  f"detect of reward {got[0]} but available reward {rmin} (lower index) is also entered at r_d there")


def check_detect_events(a):
    """Every detect event: at a trajectory vertex whose incoming segment is forage, at
    distance r_d (+-tol) from its reward, the reward available (DF alive; NDF not
    hidden) and still being approached (not a ball behind the start)."""
    t_d = a.tol(a.rd)
    for k in range(len(a.e_t)):
        if a.e_kind[k] != "detect" or a.e_rew[k] < 0:
            continue
        a.count(4)
        r, t, x = a.e_rew[k], a.e_t[k], a.e_p[k]
        where = f"line {k + 2}"
        d = float(np.linalg.norm(a.mi(a.Q[r] - x)))
        if abs(d - a.rd) > t_d:
            a.bad("events.csv", where, f"detect of reward {r} at t = {_fmt(t)} at distance {_fmt(d)} != r_d = {_fmt(a.rd)}")
        v = a.vertex_of_event(k, "forage")
        if v < 0:
            a.bad("events.csv", where, f"detect of reward {r} at t = {_fmt(t)} is not at a trajectory vertex")
        elif v == 0 or a.mode[v] != "forage":
            a.bad("events.csv", where, f"detect of reward {r} at t = {_fmt(t)} does not end a forage segment")
        if not a.ndf:
            if a.first_take_ev[r] < k:
                a.bad("events.csv", where, f"detect of reward {r} already collected at t = {_fmt(a.first_take_t[r])}")
        else:
            st = a.ndf_state(r, t, ev=k)
            if st == "hidden":
                k2, tv, re, rl = [vv for vv in a.visits[r] if vv[0] < k][-1]
                a.bad("events.csv", where,
                      f"detect of hidden reward {r} at t = {_fmt(t)}: visited at {_fmt(tv)}, path not yet "
                      f"farther than r_o (first leaves at {_fmt(re)})")
        # Approaching: the last positive-length segment into v heads into the ball.
        if v > 0 and abs(d - a.rd) <= t_d:
            j = v - 1
            while j >= 0 and (a.seglen[j] == 0 or a.wrap[j]) and a.T[j] == a.T[v]:
                j -= 1
            if j >= 0 and a.seglen[j] > 0 and abs(a.T[j + 1] - a.T[v]) <= a.TT:
                u = a.P[j + 1] - a.P[j]
                w = a.mi(a.Q[r] - a.P[v])
                if np.dot(u, w) < -a.POS * np.linalg.norm(u):
                    a.bad("events.csv", where, f"detect of reward {r} at t = {_fmt(t)}: the path is leaving its ball")


def check_mode_forage(a):
    """When Mode A resumes (mode_forage) no available reward is within r_d - tol of the
    searcher: DF none alive; NDF none except hidden ones. At t = 0 likewise: an alive
    reward within r_d of the start must put the searcher in Mode B at t = 0."""
    t_d = a.tol(a.rd)
    for k in range(len(a.e_t)):
        if a.e_kind[k] != "mode_forage":
            continue
        a.count()
        if _closing_mode_forage(a, k):
            j = k - 1
            while j >= 0 and a.e_kind[j] not in ("approach", "collect", "visit"):
                j -= 1
            if j >= 0 and a.e_kind[j] == "approach":
                continue
        d = a.dist_to_rewards(a.e_p[k])
        near = np.nonzero(d < a.rd - t_d)[0]
        bad = near[a.available_at_event(k, near)]
        if len(bad):
            lst = ", ".join(f"{r} at {_fmt(float(d[r]))} m" for r in bad[:5])
            a.bad("events.csv", f"line {k + 2}",
                  f"mode_forage at t = {_fmt(a.e_t[k])} with {len(bad)} available reward(s) within r_d = "
                  f"{_fmt(a.rd)}: {lst}{' ...' if len(bad) > 5 else ''}")
    a.count()
    d0 = a.dist_to_rewards(a.P[0])
    near = np.nonzero(d0 < a.rd - t_d)[0]
    starts_b = any(a.e_kind[k] == "mode_collect" and a.e_t[k] == 0.0 for k in range(len(a.e_t)))
    if len(near) and not starts_b:
        a.bad("events.csv", "t = 0", f"rewards {near[:5].tolist()} within r_d of the start but no mode_collect at t = 0")


def _closing_mode_forage(a, k):
    """A mode_forage written at the stop time right before `end` closes an interrupted
    Mode B (the run stopped mid-approach). Choice (the spec is silent): accepted, and
    not held to the mode_forage rule (the searcher never actually resumed Mode A)."""
    return (k + 1 < len(a.e_t) and a.e_kind[k + 1] == "end" and a.e_t[k + 1] == a.e_t[k]
            and abs(a.e_t[k] - a.T_end) <= a.TT)


def _approach_groups(a):
    """Approach groups in file order: each approach with the collect/visit events that
    follow it until the next approach, mode change or end."""
    groups, cur, free = [], None, []
    for k in range(len(a.e_t)):
        kind = a.e_kind[k]
        if kind == "approach":
            if cur:
                groups.append(cur)
            cur = {"k": k, "target": a.e_rew[k], "t": a.e_t[k], "takes": [], "closed_by": None}
        elif kind in ("collect", "visit"):
            if cur is None:
                free.append(k)
            else:
                cur["takes"].append(k)
        elif kind in ("mode_forage", "detect", "end", "mode_collect"):
            if cur:
                cur["closed_by"] = kind
                groups.append(cur)
                cur = None
    if cur:
        groups.append(cur)
    return groups, free


def check_approach_targets(a):
    """Mode B targets: each approach's target is available (DF alive, NDF not hidden)
    and within r_d (+tol) of the searcher when picked; the approach is straight to the
    target's nearest image and stops exactly c short (DF) or at the reward (NDF; the
    position itself is checked by check_ndf_visits), or does not move if already
    within c (DF); the travel time is distance/speed. Look-again choices (DF approaches
    that do not follow a detect) are checked to be uniform over the candidates with a
    6-sigma test on the distance rank and on the index rank of the chosen target
    (spec: "pick one uniformly at random")."""
    t_d, t_c = a.tol(a.rd), a.tol(a.c)
    groups, _ = _approach_groups(a)
    ranks = []
    after_detect, det = set(), False
    for k, kind in enumerate(a.e_kind):
        if kind == "detect":
            det = True
        elif kind == "approach":
            if det:
                after_detect.add(k)
            det = False
    for gi, g in enumerate(groups):
        k, q_i, t_a = g["k"], g["target"], g["t"]
        a.count(3)
        where = f"line {k + 2}"
        s = a.e_p[k]
        d = a.dist_to_rewards(s)
        if q_i < 0:
            continue
        if not a.ndf and a.first_take_ev[q_i] < k:
            a.bad("events.csv", where, f"approach target {q_i} already collected at t = {_fmt(a.first_take_t[q_i])}")
        if a.ndf and a.ndf_state(q_i, t_a, ev=k) == "hidden":
            a.bad("events.csv", where, f"approach target {q_i} is hidden (visited, path not yet beyond r_o)")
        if d[q_i] > a.rd + t_d:
            a.bad("events.csv", where, f"approach target {q_i} at {_fmt(float(d[q_i]))} m > r_d = {_fmt(a.rd)}")
        # Look-again uniformity statistics (DF only; the first approach after a detect
        # has no choice: it targets the detected reward).
        if not a.ndf and k not in after_detect:
            cand = np.nonzero(d <= a.rd)[0]
            cand = cand[a.available_at_event(k, cand)]
            if len(cand) >= 2 and q_i in cand:
                by_dist = cand[np.argsort(d[cand], kind="stable")]
                ranks.append((int(np.nonzero(by_dist == q_i)[0][0]),
                              int(np.nonzero(cand == q_i)[0][0]), len(cand)))
        # Geometry of the approach.
        take_k = [j for j in g["takes"] if a.e_rew[j] == q_i]
        qv = a.mi(a.Q[q_i] - s)
        d0 = float(np.linalg.norm(qv))
        stop = 0.0 if a.ndf else a.c
        travel = max(d0 - stop, 0.0)
        if take_k:
            t_b = a.e_t[take_k[0]]
            e = a.e_p[take_k[0]]
        else:
            if g["closed_by"] != "end" and not (gi == len(groups) - 1 and a.e_kind[-1] == "end"):
                a.bad("events.csv", where, f"approach of {q_i} never reaches its target")
                continue
            t_b = a.T_end
            e = a.path_at(t_b)
            if t_b - t_a > travel / a.speed + a.TT + REL * t_b:
                a.bad("events.csv", where, f"approach of {q_i} runs past its stop point before the end")
        flown = float(np.linalg.norm(a.mi(e - s)))
        if take_k and not a.ndf:
            if d0 > a.c + t_c:
                # must move straight and stop exactly c short of the target
                e_exp = s + (travel / d0) * qv
                off = float(np.linalg.norm(a.mi(e - e_exp)))
                if off > a.POS:
                    a.bad("events.csv", f"line {take_k[0] + 2}",
                          f"approach of {q_i} from {_fmt(d0)} m: arrival {e.tolist()} is {_fmt(off)} m from the point "
                          f"c = {_fmt(a.c)} short of the target ({_fmt(float(np.linalg.norm(a.mi(a.Q[q_i] - e))))} m from it)")
                if abs((t_b - t_a) * a.speed - travel) > REL * travel + a.speed * a.TT + a.POS:
                    a.bad("events.csv", f"line {take_k[0] + 2}",
                          f"approach of {q_i}: took {_fmt(t_b - t_a)} s for {_fmt(travel)} m at speed {_fmt(a.speed)}")
            elif d0 < a.c - t_c and (flown > a.POS or abs(t_b - t_a) > a.TT):
                # already within c: must not move
                a.bad("events.csv", f"line {take_k[0] + 2}",
                      f"target {q_i} already within c ({_fmt(d0)} m) but the searcher moved {_fmt(flown)} m "
                      f"in {_fmt(t_b - t_a)} s")
        # Straightness: every vertex between t_a and t_b on the segment from s to the
        # stop point (no overshoot).
        lo = int(np.searchsorted(a.T, t_a - a.TT, "left"))
        hi = int(np.searchsorted(a.T, t_b + a.TT, "right"))
        if d0 > 0 and hi > lo:
            u = qv / d0
            V = a.mi(a.P[lo:hi] - s[None, :])
            par = V @ u
            perp = np.linalg.norm(V - par[:, None] * u[None, :], axis=1)
            badv = np.nonzero((perp > a.POS) | (par < -a.POS) | (par > travel + a.POS))[0]
            a.count(hi - lo)
            if len(badv):
                j = lo + badv[0]
                a.bad("trajectory.csv", f"line {j + 2}",
                      f"approach of {q_i} (events.csv line {k + 2}) is not straight to the target: vertex "
                      f"{_fmt(float(perp[badv[0]]))} m off the line, at {_fmt(float(par[badv[0]]))} m along {_fmt(d0)} m")
    # Uniformity test over all look-again choices of the run: the chosen target's rank
    # among the k candidates, by distance and by index, scaled to [0, 1], has mean 1/2
    # and variance (k+1)/(12(k-1)) under a uniform choice. |z| > 6 has probability
    # ~2e-9 by chance, while "always the nearest" or "always the lowest index" gives
    # z between -sqrt(n) and -sqrt(3n): beyond -6 once n >= 50 choices.
    if len(ranks) >= 50:
        var = np.array([(kk + 1) / (12.0 * (kk - 1)) for _, _, kk in ranks])
        for name, col in (("distance", 0), ("index", 1)):
            a.count()
            x = np.array([r[col] / (r[2] - 1) for r in ranks])
            z = (x.sum() - 0.5 * len(x)) / math.sqrt(var.sum())
            if abs(z) > 6:
                a.bad("events.csv", "approach",
                      f"look-again targets are not uniform over the alive rewards within r_d: mean {name}-rank "
                      f"{_fmt(float(x.mean()))} (0.5 expected) over {len(x)} choices, z = {_fmt(float(z))}")


def check_df_collects(a):
    """DF collects: each collect's reward is alive (collected exactly once), within c
    (+tol) of the searcher; `picked`: each approach collects exactly its target;
    `arrival`: the target and every other reward alive within c of the arrival point,
    all at the arrival, no other; `path`: every reward is collected exactly when the
    path first comes within c of it (time band between the first time within c + tol
    and the first time within c - tol), and none is passed within c and left alive."""
    if a.ndf:
        return
    t_c = a.tol(a.c)
    seen = {}
    for k in a.take_events:
        r = a.e_rew[k]
        a.count(2)
        where = f"line {k + 2}"
        if r in seen:
            a.bad("events.csv", where, f"reward {r} collected again (first at line {seen[r] + 2})")
        else:
            seen[r] = k
        d = float(np.linalg.norm(a.mi(a.Q[r] - a.e_p[k])))
        if d > a.c + t_c:
            a.bad("events.csv", where, f"collect of reward {r} at t = {_fmt(a.e_t[k])} from {_fmt(d)} m > c = {_fmt(a.c)}")
    groups, free = _approach_groups(a)
    for k in free:
        a.count()
        if a.collect != "path":
            a.bad("events.csv", f"line {k + 2}", f"collect of {a.e_rew[k]} outside any approach")
    for g in groups:
        a.count()
        q_i, takes = g["target"], g["takes"]
        tgt = [j for j in takes if a.e_rew[j] == q_i]
        if not tgt:
            continue   # reported by check_approach_targets
        t_b, e = a.e_t[tgt[0]], a.e_p[tgt[0]]
        others = [j for j in takes if a.e_rew[j] != q_i]
        where = f"line {g['k'] + 2}"
        if a.collect == "picked":
            if len(takes) != 1:
                a.bad("events.csv", where, f"picked: approach of {q_i} has {len(takes)} collects "
                                          f"({[int(a.e_rew[j]) for j in takes]}), expected only the target")
        elif a.collect == "arrival":
            for j in others:
                if abs(a.e_t[j] - t_b) > a.TT:
                    a.bad("events.csv", f"line {j + 2}", f"arrival: collect of {a.e_rew[j]} at {_fmt(a.e_t[j])} "
                                                        f"is not at the arrival {_fmt(t_b)}")
            d = a.dist_to_rewards(e)
            alive = a.first_take_ev >= min(takes)
            got = set(int(a.e_rew[j]) for j in takes)
            need = set(np.nonzero(alive & (d <= a.c - t_c))[0].tolist()) | {int(q_i)}
            allow = set(np.nonzero(alive & (d <= a.c + t_c))[0].tolist()) | {int(q_i)}
            miss, extra = sorted(need - got), sorted(got - allow)
            if miss:
                a.bad("events.csv", where, f"arrival at t = {_fmt(t_b)}: alive rewards within c not collected: "
                                          + ", ".join(f"{r} at {_fmt(float(d[r]))} m" for r in miss[:5]))
            if extra:
                a.bad("events.csv", where, f"arrival at t = {_fmt(t_b)}: collected rewards not within c: {extra[:5]}")
        else:
            for j in takes:
                if a.e_t[j] < g["t"] - a.TT or a.e_t[j] > t_b + a.TT:
                    a.bad("events.csv", f"line {j + 2}", f"path: collect of {a.e_rew[j]} outside its approach's time span")
    if a.collect == "path":
        te, tl = _first_within(a, [a.c + t_c, a.c - t_c])
        a.count(a.N)
        for r in range(a.N):
            tc = a.first_take_t[r]
            if np.isfinite(tl[r]) and tl[r] < a.T_end - a.TT and not np.isfinite(tc):
                a.bad("rewards.csv", f"line {r + 2}", f"path: reward {r} passed within c at t = {_fmt(float(tl[r]))} "
                                                     f"and left alive")
            elif np.isfinite(tc):
                if tc < te[r] - a.TT or (np.isfinite(tl[r]) and tc > tl[r] + a.TT):
                    a.bad("events.csv", f"line {a.first_take_ev[r] + 2}",
                          f"path: reward {r} collected at t = {_fmt(float(tc))}, but the path first comes within c "
                          f"at t in [{_fmt(float(te[r]))}, {_fmt(float(tl[r]))}]")


def _first_within(a, radii):
    """For each radius: per reward, the first time the path comes within it (inf if
    never). Pieces are scanned in time order, all modes."""
    out = [np.full(a.N, np.inf) for _ in radii]
    M = len(a.pta)
    if M == 0 or a.N == 0:
        return out
    m = max(1, CHUNK // a.N)
    todo = np.ones(a.N, bool)
    for c0 in range(0, M, m):
        if not todo.any():
            break
        sl = slice(c0, min(c0 + m, M))
        cols = np.nonzero(todo)[0]
        ds, de, dm, s_un, h2, ahead, ell = a.geom(a.pA[sl], a.pB[sl], a.Q[cols])
        for ri, R in enumerate(radii):
            hit = dm <= R
            anyh = hit.any(0)
            first = np.argmax(hit, 0)
            for ci in np.nonzero(anyh)[0]:
                r = cols[ci]
                if np.isfinite(out[ri][r]):
                    continue
                i = first[ci]
                p = sl.start + i
                if ds[i, ci] <= R:
                    s = 0.0
                else:
                    s = s_un[i, ci] - math.sqrt(max(R * R - h2[i, ci], 0.0)) / max(ell[i], 1e-300)
                    s = min(max(s, 0.0), 1.0)
                out[ri][r] = a.pta[p] + s * (a.ptb[p] - a.pta[p])
        todo = np.ones(a.N, bool)
        for o in out:
            todo &= ~np.isfinite(o)
    return out


def check_ndf_visits(a):
    """NDF visits: each visit ends AT its reward (distance <= POS = 1e-9 x scale), is
    the target of its approach, one visit per approach; rewards are never removed (a
    reward may be visited again once released). The hidden set itself is derived from
    the path in Auditor._release_times and used by the detection checks."""
    if not a.ndf:
        return
    groups, free = _approach_groups(a)
    for k in free:
        a.count()
        a.bad("events.csv", f"line {k + 2}", f"visit of {a.e_rew[k]} outside any approach")
    for g in groups:
        a.count()
        if len(g["takes"]) > 1 or (g["takes"] and a.e_rew[g["takes"][0]] != g["target"]):
            a.bad("events.csv", f"line {g['k'] + 2}", f"approach of {g['target']} has visits "
                                                     f"{[int(a.e_rew[j]) for j in g['takes']]}, expected only the target")
    for k in a.take_events:
        r = a.e_rew[k]
        a.count()
        d = float(np.linalg.norm(a.mi(a.Q[r] - a.e_p[k])))
        if d > a.POS:
            a.bad("events.csv", f"line {k + 2}", f"visit of reward {r} at t = {_fmt(a.e_t[k])} ends {_fmt(d)} m from it "
                                                f"(must end at the reward)")


def check_flights(a):
    """flights.csv: index 0..F-1; flights in time order, starting on the path at
    (x0,y0,z0); per flight the forage path length in its window [t_start, t_start +
    executed/speed] equals executed_length, and all forage time lies in some flight;
    executed <= commanded; completed => executed = commanded; the flights ending in a
    detection and the detect events correspond one to one, in order, at equal times; boundary only in truncate, ending on a wall; stopped only for the
    last flight, ending at the run's end."""
    F = len(a.f_t)
    a.count(2)
    if not np.array_equal(a.f_index, np.arange(F)):
        a.bad("flights.csv", "index", "index column is not 0..F-1 in order")
    if F != int(a.summary["flights"]):
        a.bad("summary.json", "flights", f"summary flights {a.summary['flights']} != {F} rows in flights.csv")
    te = a.f_t + a.f_exe / a.speed
    det_t = np.array(sorted(a.e_t[k] for k in range(len(a.e_t)) if a.e_kind[k] == "detect"))
    # Forage length inside a time window.
    fmask = (~a.wrap) & (a.segmode == "forage")
    flen = np.concatenate([[0.0], np.cumsum(np.where(fmask, a.seglen, 0.0))])

    def forage_len_until(t):
        j = int(np.searchsorted(a.T, t, "right")) - 1
        if j < 0:
            return 0.0
        if j >= len(a.T) - 1:
            return float(flen[-1])
        base = float(flen[j])
        if fmask[j] and a.T[j + 1] > a.T[j]:
            base += (t - a.T[j]) / (a.T[j + 1] - a.T[j]) * a.seglen[j]
        return base

    tot_exe = 0.0
    for i in range(F):
        a.count(6)
        where = f"line {i + 2}"
        t0, t1 = a.f_t[i], te[i]
        tot_exe += a.f_exe[i]
        if i and t0 < te[i - 1] - a.TT:
            a.bad("flights.csv", where, f"flight starts at {_fmt(t0)} before the previous one ends ({_fmt(te[i - 1])})")
        lo = int(np.searchsorted(a.T, t0 - a.TT, "left"))
        hi = int(np.searchsorted(a.T, t0 + a.TT, "right"))
        p = a.path_at(t0)
        C = [a.P[lo:hi]] + ([p[None, :]] if p is not None else [])
        C = np.concatenate(C)
        dd = np.sqrt((a.mi(C - a.f_p[i][None, :]) ** 2).sum(1)).min() if len(C) else np.inf
        if dd > a.POS:
            a.bad("flights.csv", where, f"flight start {a.f_p[i].tolist()} at t = {_fmt(t0)} is {_fmt(float(dd))} m off the path")
        fl = forage_len_until(t1) - forage_len_until(t0)
        if abs(fl - a.f_exe[i]) > REL * a.f_exe[i] + ROUND * a.scale + a.speed * a.TT:
            a.bad("flights.csv", where, f"executed_length {_fmt(a.f_exe[i])} but the path flies {_fmt(fl)} m in Mode A "
                                        f"during the flight")
        if a.f_exe[i] > a.f_cmd[i] * (1 + REL) + ROUND * a.scale:
            a.bad("flights.csv", where, f"executed_length {_fmt(a.f_exe[i])} > commanded_length {_fmt(a.f_cmd[i])}")
        end = a.f_end[i]
        if end == "completed" and not _close(a.f_exe[i], a.f_cmd[i], abs_=ROUND * a.scale):
            a.bad("flights.csv", where, f"completed flight: executed {_fmt(a.f_exe[i])} != commanded {_fmt(a.f_cmd[i])}")
        if end == "boundary":
            pe = a.path_at(t1)
            onwall = pe is not None and np.any((np.abs(pe - a.lo) <= a.POS) | (np.abs(pe - a.hi) <= a.POS))
            if a.boundary != "truncate":
                a.bad("flights.csv", where, f"end=boundary in a {a.boundary} arena (flights continue there)")
            elif not onwall:
                a.bad("flights.csv", where, f"end=boundary but the flight ends off the walls at {pe}")
        if end == "stopped" and (i != F - 1 or abs(t1 - a.T_end) > a.TT + REL * a.T_end):
            a.bad("flights.csv", where, "end=stopped but not the last flight ending at the run's end")
    # All forage travel is inside flights.
    a.count()
    if not _close(tot_exe, float(flen[-1]), abs_=ROUND * a.scale * max(F, 1)):
        a.bad("flights.csv", "executed_length", f"sum of executed_length {_fmt(tot_exe)} != Mode A path length "
                                               f"{_fmt(float(flen[-1]))}")
    # Flights ending in a detection <-> detect events, one to one and in order.
    di = [i for i in range(F) if a.f_end[i] == "detection"]
    a.count(len(di) + 1)
    if len(di) != len(det_t):
        a.bad("flights.csv", "end", f"{len(di)} flights end in a detection but events.csv has {len(det_t)} detect events")
    for i, d in zip(di, det_t):
        if abs(te[i] - d) > a.TT + REL * abs(d):
            a.bad("flights.csv", f"line {i + 2}", f"flight {i} ends (detection) at t = {_fmt(float(te[i]))}, the "
                                                f"matching detect event is at t = {_fmt(float(d))}")
            break


def check_flight_continuity(a):
    """Within one flight: truncate ends the flight at the wall (no forage continues from
    a wall vertex inside a flight); reflect mirrors the direction on the wall (the normal
    components flip, the others stay); periodic wraps keep the direction; elsewhere the
    direction does not change inside a flight."""
    F = len(a.f_t)
    if F == 0 or len(a.T) < 3:
        return
    te = a.f_t + a.f_exe / a.speed
    # positive-length forage segments
    segs = np.nonzero((~a.wrap) & (a.segmode == "forage") & (a.seglen > 0))[0]
    if len(segs) < 2:
        return
    fl_of = np.searchsorted(a.f_t, a.T[segs] + 0.5 * (a.T[segs + 1] - a.T[segs]), "right") - 1
    nbad = 0
    for i in range(len(segs) - 1):
        j1, j2 = segs[i], segs[i + 1]
        if fl_of[i] != fl_of[i + 1] or fl_of[i] < 0:
            continue
        f = fl_of[i]
        # joined directly (j2 == j1+1) or through a wrap / zero-length rows at one time
        if not all((a.wrap[j] or a.seglen[j] == 0) for j in range(j1 + 1, j2)):
            continue
        tj = a.T[j1 + 1]
        if abs(tj - a.f_t[f]) <= a.TT or abs(tj - te[f]) <= a.TT:
            continue
        a.count()
        u1 = (a.P[j1 + 1] - a.P[j1]) / a.seglen[j1]
        u2 = (a.P[j2 + 1] - a.P[j2]) / a.seglen[j2]
        v = a.P[j1 + 1]
        wall = (np.abs(v - a.lo) <= a.POS) | (np.abs(v - a.hi) <= a.POS)
        wrapped = any(a.wrap[j] for j in range(j1 + 1, j2))
        exp = u1.copy()
        if wall.any() and not wrapped:
            if a.boundary == "truncate":
                nbad += 1
                if nbad <= 20:
                    a.bad("trajectory.csv", f"line {j1 + 3}", f"truncate: flight {f} continues after reaching the wall at {v.tolist()}")
                continue
            if a.boundary == "reflect":
                exp[wall] = -exp[wall]
        tolu = REL + 4 * ROUND * a.scale / min(a.seglen[j1], a.seglen[j2])
        if np.linalg.norm(u2 - exp) > tolu:
            nbad += 1
            if nbad <= 20:
                a.bad("trajectory.csv", f"line {j2 + 3}",
                      f"flight {f}: direction {u2.tolist()} after the vertex at t = {_fmt(tj)} should be {exp.tolist()}"
                      f"{' (mirror on the wall)' if wall.any() and a.boundary == 'reflect' else ''}")


def check_counts(a):
    """Summary counts from the events: rewards_collected = distinct rewards with
    collect/visit events = rewards.csv rows with a collected_time; visits = number of
    collect/visit events; efficiency = visits/distance; rewards_total = rows;
    collected_time = time of the reward's first collect/visit; status consistent with
    world.stop (max_time: time = max_time; completed: all collected); DF runs with
    stop.when = all_collected that collected everything stop with status completed."""
    S = a.summary
    a.count(6)
    distinct = int(np.isfinite(a.first_take_t).sum())
    if int(S["rewards_collected"]) != distinct:
        a.bad("summary.json", "rewards_collected", f"{S['rewards_collected']} != {distinct} distinct rewards in collect/visit events")
    nct = int(np.isfinite(a.r_ct).sum())
    if nct != distinct:
        a.bad("rewards.csv", "collected_time", f"{nct} rows have a collected_time, {distinct} rewards have collect/visit events")
    if int(S["visits"]) != len(a.take_events):
        a.bad("summary.json", "visits", f"{S['visits']} != {len(a.take_events)} collect/visit events")
    if int(S["rewards_total"]) != a.N:
        a.bad("summary.json", "rewards_total", f"{S['rewards_total']} != {a.N} rows in rewards.csv")
    dist = float(S["distance"])
    eff = len(a.take_events) / dist if dist > 0 else 0.0
    e_s = S["efficiency"]
    if e_s is None or not _close(float(e_s), eff, rel=1e-12, abs_=1e-300):
        a.bad("summary.json", "efficiency", f"{e_s} != visits/distance = {_fmt(eff)}")
    bad_ct = np.nonzero(~((np.isnan(a.r_ct) & ~np.isfinite(a.first_take_t)) |
                          (np.abs(a.r_ct - a.first_take_t) <= a.TT)))[0]
    a.count(a.N)
    for r in bad_ct[:20]:
        a.bad("rewards.csv", f"line {r + 2}", f"collected_time {_fmt(float(a.r_ct[r]))} != first collect/visit time "
                                             f"{_fmt(float(a.first_take_t[r]))}")
    st = S["status"]
    mt = a.stop.get("max_time")
    a.count(3)
    if mt is not None and a.T_end > float(mt) + a.TT:
        a.bad("summary.json", "time", f"run time {_fmt(a.T_end)} beyond stop.max_time {mt}")
    if st == "max_time" and mt is not None and not _close(a.T_end, float(mt), abs_=a.TT):
        a.bad("summary.json", "status", f"status max_time but time {_fmt(a.T_end)} != stop.max_time {mt}")
    mf = a.stop.get("max_flights")
    if st == "max_flights" and mf is not None and len(a.f_t) != int(mf):
        a.bad("summary.json", "status", f"status max_flights but {len(a.f_t)} flights != stop.max_flights {mf}")
    if mf is not None and len(a.f_t) > int(mf):
        a.bad("summary.json", "flights", f"{len(a.f_t)} flights > stop.max_flights {mf}")
    if st == "completed" and distinct != a.N:
        a.bad("summary.json", "status", f"status completed but {a.N - distinct} rewards never collected")
    if (not a.ndf and a.stop.get("when") == "all_collected" and distinct == a.N and a.N > 0
            and st != "completed"):
        a.bad("summary.json", "status", f"every reward collected but status {st!r}")


def check_clusters(a):
    """Per cluster (summary.clusters, file order): count and collected from rewards and
    events; first_detection_time = the cluster_found event (at most one), at a detect
    or Mode B look-again point, with one of the cluster's rewards within r_d there,
    not earlier than the first time any of its rewards is within r_d of the path and
    not later than the first detect/approach/collect/visit of one of its rewards;
    first_detection_distance = path length then; first_collection_time/distance (when
    present) = first collect/visit of one of its rewards; depleted_time = last reward's
    collection when all are collected (else null) with a cluster_depleted event then;
    arrival_order = clusters in order of first_detection_time."""
    cl = a.summary["clusters"]
    ncl = len(cl)
    if ncl == 0:
        return
    t_d = a.tol(a.rd)
    tfirst = _first_within(a, [a.rd + t_d])[0]
    reg_kinds = {"detect", "approach", "mode_forage", "collect", "visit", "mode_collect"}
    reg_times = np.array(sorted(a.e_t[k] for k in range(len(a.e_t)) if a.e_kind[k] in reg_kinds))
    E = len(a.e_t)
    found = {}
    for k in range(E):
        if a.e_kind[k] == "cluster_found" and 0 <= a.e_cl[k] < ncl:
            if a.e_cl[k] in found:
                a.bad("events.csv", f"line {k + 2}", f"cluster {a.e_cl[k]} found twice (first at line {found[a.e_cl[k]] + 2})")
            else:
                found[a.e_cl[k]] = k
    depl_ev = {}
    for k in range(E):
        if a.e_kind[k] == "cluster_depleted":
            depl_ev.setdefault(a.e_cl[k], k)
    for i, c in enumerate(cl):
        a.count(8)
        w = f"clusters[{i}]"
        if c.get("index", i) != i:
            a.bad("summary.json", w, f"index {c.get('index')} != position {i}")
        members = np.nonzero(a.r_cl == i)[0]
        if int(c.get("count", -1)) != len(members):
            a.bad("summary.json", w, f"count {c.get('count')} != {len(members)} rewards in rewards.csv")
        taken = members[np.isfinite(a.first_take_t[members])]
        if int(c.get("collected", -1)) != len(taken):
            a.bad("summary.json", w, f"collected {c.get('collected')} != {len(taken)} distinct collected/visited rewards")
        # first detection
        fdt = c.get("first_detection_time")
        if i in found:
            k = found[i]
            tf = a.e_t[k]
            if fdt is None or abs(float(fdt) - tf) > a.TT:
                a.bad("summary.json", w, f"first_detection_time {fdt} != cluster_found time {_fmt(tf)}")
            fdd = c.get("first_detection_distance")
            dd = a.cumdist_at(tf)
            if fdd is None or not _close(float(fdd), dd, abs_=ROUND * a.scale + a.speed * a.TT):
                a.bad("summary.json", w, f"first_detection_distance {fdd} != path length {_fmt(dd)} at t = {_fmt(tf)}")
            tmin = float(tfirst[members].min()) if len(members) else np.inf
            if tf < tmin - a.TT:
                a.bad("events.csv", f"line {k + 2}", f"cluster {i} found at t = {_fmt(tf)} before any of its rewards is "
                                                    f"within r_d of the path (first at {_fmt(tmin)})")
            if not len(reg_times) or np.min(np.abs(reg_times - tf)) > a.TT:
                a.bad("events.csv", f"line {k + 2}", f"cluster {i} found at t = {_fmt(tf)}, not at a detection or look-again point")
            dm = a.dist_to_rewards(a.e_p[k])[members]
            if not len(dm) or dm.min() > a.rd + t_d:
                a.bad("events.csv", f"line {k + 2}", f"cluster {i} found with none of its rewards within r_d "
                                                    f"(nearest {_fmt(float(dm.min())) if len(dm) else 'none'} m)")
            firsts = [j for j in range(E) if a.e_kind[j] in ("detect", "approach", "collect", "visit")
                      and a.e_rew[j] >= 0 and a.r_cl[a.e_rew[j]] == i]
            if firsts and firsts[0] < k and a.e_t[firsts[0]] < tf - a.TT:
                j = firsts[0]
                a.bad("events.csv", f"line {j + 2}", f"{a.e_kind[j]} of reward {a.e_rew[j]} of cluster {i} at t = "
                                                    f"{_fmt(a.e_t[j])} before the cluster is found ({_fmt(tf)})")
        else:
            if fdt is not None:
                a.bad("summary.json", w, f"first_detection_time {fdt} but no cluster_found event")
            firsts = [j for j in range(E) if a.e_kind[j] in ("detect", "approach", "collect", "visit")
                      and a.e_rew[j] >= 0 and a.r_cl[a.e_rew[j]] == i]
            if firsts:
                a.bad("events.csv", f"line {firsts[0] + 2}", f"{a.e_kind[firsts[0]]} of a reward of cluster {i}, "
                                                            f"which is never found")
        # first collection (new keys: checked when present)
        if "first_collection_time" in c:
            fct = c["first_collection_time"]
            if len(taken):
                t1 = float(a.first_take_t[taken].min())
                if fct is None or abs(float(fct) - t1) > a.TT:
                    a.bad("summary.json", w, f"first_collection_time {fct} != first collect/visit {_fmt(t1)}")
            elif fct is not None:
                a.bad("summary.json", w, f"first_collection_time {fct} but no reward of the cluster collected")
        if "first_collection_distance" in c:
            fcd = c["first_collection_distance"]
            if len(taken):
                t1 = float(a.first_take_t[taken].min())
                dd = a.cumdist_at(t1)
                if fcd is None or not _close(float(fcd), dd, abs_=ROUND * a.scale + a.speed * a.TT):
                    a.bad("summary.json", w, f"first_collection_distance {fcd} != path length {_fmt(dd)} at t = {_fmt(t1)}")
            elif fcd is not None:
                a.bad("summary.json", w, f"first_collection_distance {fcd} but no reward of the cluster collected")
        # depletion
        dpt = c.get("depleted_time")
        if len(members) and len(taken) == len(members):
            tl = float(a.first_take_t[members].max())
            if dpt is None or abs(float(dpt) - tl) > a.TT:
                a.bad("summary.json", w, f"depleted_time {dpt} != last collection {_fmt(tl)}")
            if i not in depl_ev or abs(a.e_t[depl_ev[i]] - tl) > a.TT:
                a.bad("events.csv", "cluster_depleted", f"cluster {i} depleted at {_fmt(tl)} without a cluster_depleted event then")
        else:
            if dpt is not None:
                a.bad("summary.json", w, f"depleted_time {dpt} but {len(members) - len(taken)} rewards not collected")
            if i in depl_ev:
                a.bad("events.csv", f"line {depl_ev[i] + 2}", f"cluster_depleted for cluster {i} that is not depleted")
    # arrival order (ties in time may come in any order)
    a.count()
    order = list(a.summary["arrival_order"])
    fd = {i: c.get("first_detection_time") for i, c in enumerate(cl)}
    exp = sorted([i for i in fd if fd[i] is not None], key=lambda i: (fd[i], i))
    ok = sorted(order) == sorted(exp) and all(
        fd.get(order[j]) is not None and fd.get(order[j + 1]) is not None and fd[order[j]] <= fd[order[j + 1]]
        for j in range(len(order) - 1))
    if not ok:
        a.bad("summary.json", "arrival_order", f"{order} != clusters by first_detection_time {exp}")


CHECKS = [
    check_files,
    check_trajectory_kinematics,
    check_events_on_path,
    check_event_grammar,
    check_forage_no_missed_detection,
    check_detect_events,
    check_mode_forage,
    check_approach_targets,
    check_df_collects,
    check_ndf_visits,
    check_flights,
    check_flight_continuity,
    check_counts,
    check_clusters,
]


# ----------------------------------------------------------------------------- API

def audit_with_count(run_dir):
    """(violations, number of elementary checks) for one run folder."""
    return Auditor(run_dir).run()


def audit(run_dir):
    """List of violation strings for one run folder (raises Malformed)."""
    return audit_with_count(run_dir)[0]


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__.strip().splitlines()[2])
        return 2 if len(argv) < 2 else 0
    nv = nc = 0
    malformed = False
    for d in argv[1:]:
        try:
            v, c = audit_with_count(d)
        except Malformed as e:
            print(f"{d}: malformed: {e}")
            malformed = True
            continue
        for line in v:
            print(line)
        nv += len(v)
        nc += c
    print(f"audit: {len(argv) - 1} folders, {nc} checks, {nv} violations")
    if malformed:
        return 2
    return 0 if nv == 0 else 1


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv))
    except BrokenPipeError:          # e.g. piped into head: not an audit failure mode
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(1)
