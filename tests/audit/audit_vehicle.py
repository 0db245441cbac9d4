#!/usr/bin/python3
"""Independent audit of levysim's quadrotor outputs: attitude estimate, battery, obstacles.

    audit_vehicle.py [--replay-tol FRAC] [-v] RUN_DIR [RUN_DIR...]

Written from docs/model.md (section 7: "Translational lift and blade flapping",
"Rotor-speed noise", "Energy", "Sensors and estimation", "The battery"; section 2a, "The
quadrotor among obstacles"; section 10) and README.md ("The quadrotor", "Sensors,
estimation and the battery", "Outputs", "Cluttered worlds") only. No simulator source or
C++ test was read. Standard library and numpy only; the obstacle geometry is this file's
own (not audit_run.py's), so the two audits do not share a mistake.

Checks made, by brute force over every trajectory.csv row
-----------------------------------------------------------
A. navigation.attitude = imu (resolved in summary.json["world"]):
   A1 trajectory.csv ends with est_qw,est_qx,est_qy,est_qz,attitude_error_deg;
   A2 every row's estimated quaternion is unit to 1e-6 (the true one too);
   A3 every row's attitude_error_deg equals 2 atan2(|vec(q_est* q)|, |scalar(q_est* q)|)
      (= 2 acos |<q_est, q>| for unit quaternions, computed the well-conditioned way), in
      degrees, within the precision the CSV prints (see "Tolerances");
   A4 summary.json has mean_attitude_error_deg and max_attitude_error_deg; max over rows
      <= summary max + tolerance; 0 <= summary mean <= summary max; the summary mean
      (over physics steps) is within a factor MEAN_FACTOR of the row mean.
B. agent.battery set (a map in the resolved world):
   B1 summary.json has battery {energy_wh, remaining_charge, voltage, rewards_per_wh};
   B2 energy_wh * 3600 = energy / efficiency + avionics_power * time  (1e-6 relative);
   B3 rewards_per_wh = rewards_collected / energy_wh                  (1e-9 relative);
   B4 status battery_depleted  =>  cutoff*cells - 0.05 V <= voltage <= cutoff*cells
      (+1e-9), or remaining_charge <= 1e-9;  any other status  =>  voltage >=
      cutoff*cells and remaining_charge > 0 (the trial would have ended otherwise);
   B5 0 <= remaining_charge <= initial_charge, and the charge drawn,
      (initial_charge - remaining_charge) * capacity, lies within
      [energy_wh / (max V_oc of the pack over the charge range flown),
       energy_wh / (cutoff * cells)]     (plus 1e-6 relative slack each way: the last
      step may end just below the cut-off);
   B6 (replay, loose) the shaft power km sum w_i^3 from the logged rotor speeds,
      integrated (trapezoid) over the rows, matches summary "energy" within REPLAY_TOL;
      replaying the documented battery equations on that power (piecewise linear between
      rows, dt = 1 ms) gives remaining_charge and voltage within REPLAY_TOL of the summary
      (charge as a fraction of capacity drawn; voltage relative). Only the rows' sampling
      (50 Hz of a 1 kHz process) separates the replay from the simulator, hence a loose
      tolerance; it catches model-level disagreements (pack vs cell resistance, energy
      at the terminals vs shaft, ...), not rounding.
C. C1 without imu: no est_* column and no attitude-error field in summary.json;
   C2 without a battery: no "battery" key in summary.json.
D. Obstacles (world.obstacles non-empty, agent.type quadrotor; docs/model.md 2a). The
   geometry: closed boxes (full `size`, `yaw_deg` counter-clockwise about +z) and upright
   cylinders (`center` x, y; 3D: `base`, `height`); 2D worlds use footprints and the
   rows' (x, y) (a 2D footprint is a wall 1 km below to 1 km above the flight altitude,
   so the 3D distance from the flight altitude is the footprint's). sd = the exact signed
   distance to the shape (rounded around edges, negative inside); a row's clearance is
   its minimum over the obstacles. r = agent.vehicle.collision_radius,
   R = r + agent.obstacle_margin. Every row against every obstacle, every event.
   D1a no row lies inside the body's reach: clearance >= r - PEN, PEN = max(crash_speed /
       physics_rate, 0.02 m) (a contact slower than crash_speed is no crash; Bullet's
       contacts are soft, and a body pushed along a surface sinks up to about 1 cm in);
       except the last row of a `crashed` run (D4 judges it). The minimum is reported.
   D1b the margin, on every `forage` row: clearance >= min(R, c_leg) - te - EPS, where
       te is the row's own tracking_error (the distance to the reference), c_leg the
       vehicle's clearance where its current leg began, and EPS = vmax (1/control_rate
       + 1/physics_rate) + 1e-6 (the reference and the state may be a control period
       apart). Why: a leg starts at the vehicle's true position and stops where the
       reference's centre would come within R; one that starts within R heads away or
       along (else it has length zero), so by convexity the reference keeps
       min(R, c_leg) all along the leg, and the signed distance is 1-Lipschitz, so the
       vehicle keeps that less its distance to the reference. Leg starts: t = 0, every
       flight's start (flights.csv) and every row off the log_rate grid ("rows come at
       log_rate plus leg ends"); a row at a leg start is held to the leg it ends. A leg
       end that falls on the grid (1 in 20 at 50 Hz) leaves no such row: a grid row
       after which tracking_error drops below half and by 5 mm (the new reference
       starts at the vehicle) is taken as a possible leg start too, and may only lower
       a row's floor (min of the two), so it cannot cause a report.
       `collect` rows (Mode B approaches "fly the free line of sight without a margin")
       are exempt; the forage rows right after an approach are covered by c_leg (the
       flight starts where the approach left the vehicle) rather than by a time window.
       Also reported: the same slack against T = summary max_tracking_error instead of
       te (the doc's "keeps about 0.5 m ..., less the tracking error"), and D1b' every
       row's te <= T (+ print precision).
   D1c a row that touches (clearance <= r + TOUCH) does not move into the surface
       (minus the velocity along the outward normal at the nearest point) faster than
       crash_speed unless it is the last row of a `crashed` run: that touch is a crash.
       Slow touches are allowed (the doc: a reward near a wall, a slow touch) and
       counted.
   D2  every `detect` event: the segment from the event's position to its reward
       (rewards.csv) runs through no obstacle for more than LOS_TOL, and the reward is
       within r_d (+1e-6 m); every `approach` event: the same from where the approach
       starts (its target within r_d: Mode B picks among rewards within r_d; a detected
       one is at r_d).
   D3  every flight with end `obstacle`: where it ends (the next flight's start, or the
       last row) is within [R - te - EPS, R + te + EPS] of some obstacle (te: the row at
       that moment), the reference having stopped at R to 1e-6 m; for a flight of
       executed length 0 or on `reflect` (a wedge: 16 zero-length legs, each starting
       within R + 0.1 m) the upper end is R + 0.1 + te + EPS. The row at the end must
       exist (a leg end) and equal the next flight's start. D3b: on `truncate`, a flight
       that follows an `obstacle` end (at once: no Mode B comes between) is not a
       zero-length `obstacle` flight (its direction was "drawn again ..., judged against
       every obstacle within R + 0.1 m").
   D3c (a NOTE, printed, not a failure): on `truncate`, any other flight of executed
       length 0. The doc says a leg heading closer to an obstacle within R + 0.1 m "has
       length zero" and that truncate "ends the flight (`obstacle`) and such a direction
       is drawn again for the next flight", but also that the stop follows the boundary
       "as for the idealized searcher", whose truncate redraws such a direction so that
       "every counted flight has a length". Which holds when the flight before did not
       end at an obstacle (Mode B; a `completed` flight that stopped within R + 0.1 m)
       is not stated.
   D4  `crashed`: if `failure` names an obstacle ("hit obstacles[K] at S m/s"), K exists,
       S >= crash_speed - 0.005 (printed to 2 decimals), the last row is within
       [r - S/physics_rate - PEN, r + CRASH_TOL] of obstacles[K] (CRASH_TOL = 0.02 m:
       the row may be a step before the contact, Bullet reports contacts a hair before
       touching) and no other obstacle is nearer by more than CRASH_TOL; the last flight
       ends `failed`. Any other status: `failure`, if present, names no obstacle.
   A world without obstacles (or not a quadrotor) skips D.

Tolerances
----------
* Printed precision: each CSV column is printed with some number S of significant
  digits (%g-style, trailing zeros stripped); S is taken as the most common count in the
  column, and a value x is then exact to h(x) = 0.5 * 10^(floor(log10|x|) - S + 1).
* Angle: quaternion multiplication by a unit quaternion is an isometry of R^4 and the
  half-angle is the arc distance to +-(1,0,0,0), so a perturbation d of q_est and e of q
  moves the angle by at most 2 * 2 (|d| + |e|) (the extra 2: re-normalising a vector
  near the unit sphere at most doubles its error); plus h(attitude_error_deg) for the
  printed error itself, plus 1e-9 deg.
* Unit norm: 1e-6 (the brief), far above the 9-digit printing (~1e-9).
* Obstacles: LOS_TOL = 1e-6 m of run through an obstacle (the model blocks beyond
  kGrazeLength = 1e-9 m and bisects sight to 1e-9 m; events are printed to 17 digits, so
  our recomputation is good to ~1e-12 m; a graze through a corner may run 1e-9 m).
  TOUCH = 1e-3 m. The clearance floors above come with their own justification.
* Measured (urban_blocks truncate and reflect, forest reflect, a 3D world, the courtyard,
  a crash; 300 s each): least clearance 0.0600000000000023 m (a slow touch in an
  approach, at 0.0056 m/s into the wall); least forage clearance 0.335 m (urban reflect:
  an approach's momentum carried into the next flight, tracking error 0.35 m there);
  least D1b slack before EPS 4.2e-5 m (EPS, ~8 mm, is never needed); obstacle ends
  -0.094 .. +0.0036 m from R (the zero-length one +0.084 m); every line of sight at a
  detection or approach runs 0 m through obstacles; the crash row 0.0603 m from its
  obstacle, moving into it at 0.3897 m/s ("0.39 m/s").
Exit status: 0 all passed, 1 any failure, 2 unreadable or malformed input.
"""

import csv
import json
import math
import os
import re
import sys

import numpy as np

MEAN_FACTOR = 2.0          # summary mean vs row mean (rows are 50 Hz samples of it)
REPLAY_TOL = 0.02          # B6: 2%
UNIT_TOL = 1e-6
ENERGY_REL = 1e-6
DEPLETED_BAND = 0.05       # V below the cut-off allowed at a depletion
EST_COLS = ["est_qw", "est_qx", "est_qy", "est_qz", "attitude_error_deg"]
ATT_FIELDS = ["mean_attitude_error_deg", "max_attitude_error_deg"]
BATTERY_KEYS = ["energy_wh", "remaining_charge", "voltage", "rewards_per_wh"]
BATTERY_FIELDS = ["capacity_mah", "cells", "soc", "ocv", "resistance", "cutoff",
                  "efficiency", "avionics_power", "initial_charge"]


class Malformed(Exception):
    pass


def sig_digits(s):
    """Significant digits in a decimal string as printed."""
    m = s.strip().lower().split("e")[0].lstrip("+-").replace(".", "")
    m = m.lstrip("0")
    return max(len(m), 1)


def half_ulp(x, S):
    x = np.abs(np.asarray(x, dtype=float))
    out = np.zeros_like(x)
    nz = x > 0
    out[nz] = 0.5 * 10.0 ** (np.floor(np.log10(x[nz])) - S + 1)
    return out


def read_csv(path):
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = next(r)
        rows = [row for row in r]
    return header, rows


def columns(header, rows, names):
    """numpy values and inferred significant digits of the named columns."""
    idx = [header.index(n) for n in names]
    vals, sig = {}, {}
    for n, i in zip(names, idx):
        strs = [row[i] for row in rows]
        vals[n] = np.array([float(s) for s in strs])
        # the column's print precision: the most common significant-digit count (a
        # %.Sg printer gives S digits to ~90% of values; a stray longer cell cannot
        # tighten every other row's tolerance)
        counts = {}
        for s in strs:
            k = sig_digits(s)
            counts[k] = counts.get(k, 0) + 1
        sig[n] = max(counts, key=lambda k: (counts[k], k)) if strs else 17
    return vals, sig


def qmul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def ocv_max(soc, ocv, lo, hi):
    """Largest per-cell open-circuit voltage of the linear table over s in [lo, hi]."""
    pts = [lo, hi] + [s for s in soc if lo <= s <= hi]
    return max(float(np.interp(p, soc, ocv)) for p in pts)


TOUCH = 1e-3               # D1c: a row this close to the body's radius touches
LOS_TOL = 1e-6             # D2: run (m) through an obstacle that surely blocks a line
CRASH_TOL = 0.02           # D4: the last row of a crash within r + this of the obstacle
WEDGE_SLACK = 0.1          # D3: the doc's "within R + 0.1 m"
CRASH_RE = re.compile(r"obstacles\[(\d+)\]\s+at\s+([-+0-9.eE]+)\s*m/s")


class Shapes:
    """The world's obstacles (docs/model.md 2a), our own geometry: closed boxes and
    upright cylinders; in 2D their footprints. Arrays over the n obstacles: kind (0 box,
    1 cylinder), c centre (a 3D cylinder's at mid-height), h half extents in the shape's
    frame (a cylinder: r, r[, height / 2]), cs, sn its yaw."""

    def __init__(self, specs, D):
        if not isinstance(specs, list):
            raise Malformed(f"obstacles is not a list: {specs!r}")
        self.D = D
        kind, cen, half, yaw = [], [], [], []
        for i, o in enumerate(specs):
            try:
                (k, p), = o.items()
                if k == "box":
                    c = [float(v) for v in p["center"]][:D]
                    sz = [float(v) for v in p["size"]][:D]
                    if len(c) != D or len(sz) != D or min(sz) <= 0:
                        raise ValueError("center/size")
                    kind.append(0)
                    cen.append(c)
                    half.append([0.5 * v for v in sz])
                    yaw.append(math.radians(float(p.get("yaw_deg") or 0.0)))
                elif k == "cylinder":
                    c = [float(v) for v in p["center"]][:2]
                    r = float(p["radius"])
                    if len(c) != 2 or r <= 0:
                        raise ValueError("center/radius")
                    kind.append(1)
                    if D == 3:
                        ht, base = float(p["height"]), float(p.get("base") or 0.0)
                        if ht <= 0:
                            raise ValueError("height")
                        cen.append(c + [base + 0.5 * ht])
                        half.append([r, r, 0.5 * ht])
                    else:
                        cen.append(c)
                        half.append([r, r])
                    yaw.append(0.0)
                else:
                    raise ValueError(f"kind {k!r}")
            except (AttributeError, KeyError, TypeError, ValueError) as e:
                raise Malformed(f"world.obstacles[{i}] = {o!r}: {e}")
        self.n = len(kind)
        self.kind = np.array(kind, int)
        self.c = np.array(cen, float).reshape(-1, D)
        self.h = np.array(half, float).reshape(-1, D)
        yaw = np.array(yaw, float)
        self.cs, self.sn = np.cos(yaw), np.sin(yaw)

    def _local(self, X):
        """Points X (P,D) in every obstacle's frame: (P,n,D), rotated by -yaw."""
        r = X[:, None, :] - self.c[None, :, :]
        out = r.copy()
        out[..., 0] = self.cs * r[..., 0] + self.sn * r[..., 1]
        out[..., 1] = -self.sn * r[..., 0] + self.cs * r[..., 1]
        return out

    def sd(self, X):
        """Signed distances (P,n) of points X (P,D) to every obstacle."""
        X = np.asarray(X, float).reshape(-1, self.D)
        out = np.empty((len(X), self.n))
        for a in range(0, len(X), 4096):
            l = self._local(X[a:a + 4096])
            q = np.abs(l) - self.h                                  # boxes
            sd_b = np.sqrt((np.maximum(q, 0.0) ** 2).sum(2)) + np.minimum(q.max(2), 0.0)
            rho = np.hypot(l[..., 0], l[..., 1]) - self.h[:, 0]     # cylinders
            if self.D == 3:
                qc = np.stack([rho, q[..., 2]], 2)
                sd_c = np.sqrt((np.maximum(qc, 0.0) ** 2).sum(2)) + np.minimum(qc.max(2), 0.0)
            else:
                sd_c = rho
            out[a:a + 4096] = np.where(self.kind == 1, sd_c, sd_b)
        return out

    def normal(self, x, j):
        """Outward unit normal of obstacle j at its point nearest to x (x outside or on
        it; inside: the direction of the nearest face)."""
        l = self._local(np.asarray(x, float)[None, :])[0, j]
        h = self.h[j]
        if self.kind[j] == 0:
            q = np.abs(l) - h
            if q.max() > 0:
                nl = np.maximum(q, 0.0) * np.sign(l)
            else:
                nl = np.zeros(self.D)
                k = int(np.argmax(q))
                nl[k] = 1.0 if l[k] >= 0 else -1.0
        else:
            rho = math.hypot(l[0], l[1])
            radial = np.zeros(self.D)
            if rho > 0:
                radial[0], radial[1] = l[0] / rho, l[1] / rho
            qr = rho - h[0]
            if self.D == 2:
                nl = radial
            else:
                qz = abs(l[2]) - h[2]
                ez = np.array([0.0, 0.0, 1.0 if l[2] >= 0 else -1.0])
                if qr > 0 and qz > 0:
                    nl = qr * radial + qz * ez
                elif qr >= qz:
                    nl = radial
                else:
                    nl = ez
        n = nl.copy()
        n[0] = self.cs[j] * nl[0] - self.sn[j] * nl[1]
        n[1] = self.sn[j] * nl[0] + self.cs[j] * nl[1]
        m = float(np.linalg.norm(n))
        return n / m if m > 0 else n

    def runs(self, A, B):
        """Length (m) of the segment A -> B inside each obstacle: (n,). Boxes by slabs in
        their frame; cylinders by the disc's quadratic (and the z slab in 3D)."""
        A, B = np.asarray(A, float), np.asarray(B, float)
        a = self._local(A[None, :])[0]                      # (n,D)
        d = self._local(B[None, :])[0] - a
        lo, hi = np.zeros(self.n), np.ones(self.n)

        def slab(lo, hi, ak, dk, hk, sel):
            with np.errstate(divide="ignore", invalid="ignore"):
                s1, s2 = (-hk - ak) / dk, (hk - ak) / dk
            par = dk == 0
            inside = np.abs(ak) <= hk
            l1 = np.where(par, np.where(inside, -np.inf, np.inf), np.minimum(s1, s2))
            h1 = np.where(par, np.where(inside, np.inf, -np.inf), np.maximum(s1, s2))
            return np.where(sel, np.maximum(lo, l1), lo), np.where(sel, np.minimum(hi, h1), hi)

        box, cyl = self.kind == 0, self.kind == 1
        for k in (0, 1):
            lo, hi = slab(lo, hi, a[:, k], d[:, k], self.h[:, k], box)
        if self.D == 3:
            lo, hi = slab(lo, hi, a[:, 2], d[:, 2], self.h[:, 2], np.ones(self.n, bool))
        qa = d[:, 0] ** 2 + d[:, 1] ** 2
        qb = a[:, 0] * d[:, 0] + a[:, 1] * d[:, 1]
        qc = a[:, 0] ** 2 + a[:, 1] ** 2 - self.h[:, 0] ** 2
        disc = qb * qb - qa * qc
        sq = np.sqrt(np.maximum(disc, 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            s1, s2 = (-qb - sq) / qa, (-qb + sq) / qa
        par = qa == 0
        l1 = np.where(par, np.where(qc <= 0, -np.inf, np.inf), np.where(disc >= 0, s1, np.inf))
        h1 = np.where(par, np.where(qc <= 0, np.inf, -np.inf), np.where(disc >= 0, s2, -np.inf))
        lo, hi = np.where(cyl, np.maximum(lo, l1), lo), np.where(cyl, np.minimum(hi, h1), hi)
        return np.maximum(hi - lo, 0.0) * float(np.linalg.norm(B - A))


class Audit:
    def __init__(self, folder):
        self.folder = folder
        self.failures = []
        self.checks = 0
        self.notes = []
        self.warnings = []      # printed always, never a failure

    def fail(self, file, row, msg):
        where = os.path.join(self.folder, file) + (f" row {row}" if row is not None else "")
        self.failures.append(f"FAIL {where}: {msg}")

    def check(self, ok, file, row, msg):
        self.checks += 1
        if not ok:
            self.fail(file, row, msg)
        return ok

    # ------------------------------------------------------------------ world
    def load(self):
        sp = os.path.join(self.folder, "summary.json")
        tp = os.path.join(self.folder, "trajectory.csv")
        try:
            with open(sp) as f:
                self.s = json.load(f)
            self.header, self.rows = read_csv(tp)
        except (OSError, ValueError, StopIteration) as e:
            raise Malformed(f"{self.folder}: {e}")
        w = self.s.get("world")
        if not isinstance(w, dict):
            raise Malformed(f"{sp}: no resolved world")
        self.w = w
        agent = w.get("agent") or {}
        self.quadrotor = agent.get("type") == "quadrotor"
        nav = w.get("navigation") or {}
        self.imu = nav.get("attitude", "ground_truth") == "imu"
        bat = agent.get("battery")
        self.battery = None
        if isinstance(bat, dict):
            veh = agent.get("vehicle") if isinstance(agent.get("vehicle"), dict) else {}
            base = veh.get("battery") if isinstance(veh.get("battery"), dict) else {}
            merged = dict(base)
            merged.update(bat)          # "an inline map overrides ... key by key"
            self.battery = merged
        self.vehicle = agent.get("vehicle") if isinstance(agent.get("vehicle"), dict) else {}
        self.obstacles = self.quadrotor and bool(w.get("obstacles"))

    # ------------------------------------------------------------------ A
    def audit_imu(self):
        T = "trajectory.csv"
        h = self.header
        # The team member column, `agent`, comes last (after the estimator's).
        if h and h[-1] == "agent":
            h = h[:-1]
        if not self.check(h[-5:] == EST_COLS, T, 1,
                          f"imu run: header must end with {','.join(EST_COLS)}[,agent], ends "
                          f"with {','.join(h[-5:])}"):
            if not all(c in h for c in EST_COLS):
                return
        for c in ATT_FIELDS:
            self.check(isinstance(self.s.get(c), (int, float)), "summary.json", None,
                       f"imu run: {c} missing or not a number ({self.s.get(c)!r})")
        if not self.rows:
            self.fail(T, None, "no rows")
            return
        names = ["qw", "qx", "qy", "qz"] + EST_COLS
        v, S = columns(h, self.rows, names)
        q = np.array([v["qw"], v["qx"], v["qy"], v["qz"]])
        e = np.array([v["est_qw"], v["est_qx"], v["est_qy"], v["est_qz"]])
        err = v["attitude_error_deg"]
        n_e = np.sqrt((e * e).sum(0))
        n_q = np.sqrt((q * q).sum(0))
        # printing error of each quaternion (Euclidean norm of per-component half-ulps)
        dq = np.sqrt(sum(half_ulp(v[c], S[c]) ** 2 for c in ["qw", "qx", "qy", "qz"]))
        de = np.sqrt(sum(half_ulp(v[c], S[c]) ** 2
                         for c in ["est_qw", "est_qx", "est_qy", "est_qz"]))
        qn = q / n_q
        en = e / n_e
        r = qmul((en[0], -en[1], -en[2], -en[3]), tuple(qn))
        vec = np.sqrt(r[1] ** 2 + r[2] ** 2 + r[3] ** 2)
        ang = np.degrees(2.0 * np.arctan2(vec, np.abs(r[0])))
        tol = np.degrees(4.0 * (dq + de)) + half_ulp(err, S["attitude_error_deg"]) + 1e-9
        # also the brief's literal formula, for the report
        dot = np.clip(np.abs((qn * en).sum(0)), 0.0, 1.0)
        ang_acos = np.degrees(2.0 * np.arccos(dot))
        self.row_stats = dict(rows=len(err), max_dev=float(np.max(np.abs(ang - err))),
                              max_tol=float(np.max(tol)),
                              max_dev_acos=float(np.max(np.abs(ang_acos - err))))
        for i in range(len(err)):
            line = i + 2
            self.checks += 3
            if not abs(n_e[i] - 1.0) <= UNIT_TOL:
                self.fail(T, line, f"estimated quaternion not unit: |q_est| = {n_e[i]!r} "
                          f"({', '.join(self.rows[i][h.index(c)] for c in EST_COLS[:4])})")
            if not abs(n_q[i] - 1.0) <= UNIT_TOL:
                self.fail(T, line, f"true quaternion not unit: |q| = {n_q[i]!r}")
            if not abs(ang[i] - err[i]) <= tol[i]:
                self.fail(T, line, f"attitude_error_deg = {self.rows[i][h.index('attitude_error_deg')]}"
                          f" but the angle between est and true attitude is {ang[i]:.9g} deg"
                          f" (|diff| {abs(ang[i] - err[i]):.3g} > tol {tol[i]:.3g}; t = "
                          f"{self.rows[i][h.index('t')]})")
        smax = self.s.get("max_attitude_error_deg")
        smean = self.s.get("mean_attitude_error_deg")
        if isinstance(smax, (int, float)) and isinstance(smean, (int, float)):
            imax = int(np.argmax(err))
            tmax = half_ulp(err[imax:imax + 1], S["attitude_error_deg"])[0] + 1e-9
            self.check(err[imax] <= smax + tmax, T, imax + 2,
                       f"row attitude_error_deg {err[imax]!r} exceeds summary "
                       f"max_attitude_error_deg {smax!r}")
            self.check(0.0 <= smean <= smax * (1 + 1e-12) + 1e-15, "summary.json", None,
                       f"mean_attitude_error_deg {smean!r} not within [0, max {smax!r}]")
            rmean = float(np.mean(err))
            ratio = smean / rmean if rmean > 0 else (1.0 if smean == 0 else math.inf)
            self.row_stats.update(row_mean=rmean, summary_mean=smean, ratio=ratio,
                                  row_max=float(err[imax]), summary_max=smax)
            self.check(1.0 / MEAN_FACTOR <= ratio <= MEAN_FACTOR, "summary.json", None,
                       f"mean_attitude_error_deg {smean!r} vs row mean {rmean!r}: ratio "
                       f"{ratio:.4g} outside [1/{MEAN_FACTOR}, {MEAN_FACTOR}]")

    # ------------------------------------------------------------------ B
    def audit_battery(self):
        J = "summary.json"
        b = self.battery
        missing = [k for k in BATTERY_FIELDS if k not in b]
        if missing:
            raise Malformed(f"{self.folder}: resolved battery lacks {missing}")
        sb = self.s.get("battery")
        if not self.check(isinstance(sb, dict), J, None,
                          f"battery set but summary has no battery map ({sb!r})"):
            return
        miss = [k for k in BATTERY_KEYS if not isinstance(sb.get(k), (int, float))]
        if not self.check(not miss, J, None, f"battery lacks numeric {miss}: {sb!r}"):
            return
        ewh, rem, volt, rpw = (float(sb[k]) for k in BATTERY_KEYS)
        energy, time = self.s.get("energy"), self.s.get("time")
        if not self.check(isinstance(energy, (int, float)) and isinstance(time, (int, float)),
                          J, None, f"energy {energy!r} / time {time!r} missing"):
            return
        eff, avi = float(b["efficiency"]), float(b["avionics_power"])
        cells, cap = int(b["cells"]), float(b["capacity_mah"]) / 1000.0
        cutoff, init = float(b["cutoff"]), float(b["initial_charge"])
        soc, ocv = [float(x) for x in b["soc"]], [float(x) for x in b["ocv"]]
        # B2
        expect = energy / eff + avi * time
        got = ewh * 3600.0
        self.check(abs(got - expect) <= ENERGY_REL * abs(expect), J, None,
                   f"energy_wh*3600 = {got!r} J but energy/efficiency + avionics_power*time"
                   f" = {energy!r}/{eff} + {avi}*{time!r} = {expect!r} J (rel "
                   f"{abs(got - expect) / abs(expect) if expect else math.inf:.3g})")
        # B3
        rc = self.s.get("rewards_collected")
        if ewh > 0:
            exp_rpw = rc / ewh
            self.check(abs(rpw - exp_rpw) <= 1e-9 * max(abs(exp_rpw), 1e-300), J, None,
                       f"rewards_per_wh {rpw!r} != rewards_collected/energy_wh = "
                       f"{rc}/{ewh!r} = {exp_rpw!r}")
        # B4
        vcut = cutoff * cells
        status = self.s.get("status")
        if status == "battery_depleted":
            at_cut = vcut - DEPLETED_BAND <= volt <= vcut + 1e-9
            empty = rem <= 1e-9
            self.check(at_cut or empty, J, None,
                       f"battery_depleted but voltage {volt!r} not within [{vcut - DEPLETED_BAND:.4g},"
                       f" {vcut:.4g}] V and remaining_charge {rem!r} not ~0")
        else:
            self.check(volt >= vcut - 1e-9 and rem > 0, J, None,
                       f"status {status} but voltage {volt!r} < cut-off {vcut} V or "
                       f"remaining_charge {rem!r} <= 0 (the trial should have ended "
                       f"battery_depleted)")
        # B5
        self.check(-1e-12 <= rem <= init + 1e-12, J, None,
                   f"remaining_charge {rem!r} outside [0, initial_charge {init}]")
        drawn = (init - rem) * cap                       # A h
        vmax = ocv_max(soc, ocv, max(min(rem, init), 0.0), init) * cells
        lo, hi = ewh / vmax, ewh / vcut
        self.bounds = dict(drawn=drawn, lo=lo, hi=hi, vmax=vmax)
        self.check(lo * (1 - 1e-6) <= drawn <= hi * (1 + 1e-6), J, None,
                   f"charge drawn (initial {init} - remaining {rem!r}) x {cap} Ah = "
                   f"{drawn!r} Ah outside [energy_wh/V_oc,max = {ewh!r}/{vmax:.4g} = {lo!r},"
                   f" energy_wh/(cutoff*cells) = {ewh!r}/{vcut:.4g} = {hi!r}] Ah")
        # B6
        self.replay(b, energy, time, rem, volt)

    def replay(self, b, energy, time, rem, volt):
        J = "summary.json"
        h = self.header
        need = ["t", "w1", "w2", "w3", "w4"]
        if not all(c in h for c in need) or len(self.rows) < 2 or "km" not in self.vehicle:
            self.notes.append("replay skipped (no rotor speeds or km)")
            return
        v, _ = columns(h, self.rows, need)
        t = v["t"]
        km = float(self.vehicle["km"])
        p = km * (v["w1"] ** 3 + v["w2"] ** 3 + v["w3"] ** 3 + v["w4"] ** 3)
        # rows with equal t (leg ends) are harmless for the trapezoid
        e_rows = float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(t)))
        rel = abs(e_rows - energy) / energy if energy else math.inf
        self.replay_stats = dict(energy_rows=e_rows, energy=energy, energy_rel=rel)
        self.check(rel <= REPLAY_TOL, J, None,
                   f"energy {energy!r} J vs km sum w^3 integrated over the rows {e_rows!r} J"
                   f" (rel {rel:.3g} > {REPLAY_TOL})")
        # battery replay, dt = 1 / physics_rate
        rate = float((self.w.get("agent") or {}).get("physics_rate", 1000.0))
        dt = 1.0 / rate
        n = int(round(time * rate))
        tt = (np.arange(n) + 0.5) * dt               # step midpoints
        ps = np.interp(tt, t, p)
        eff, avi = float(b["efficiency"]), float(b["avionics_power"])
        cells, R = int(b["cells"]), float(b["resistance"])
        cap_as = float(b["capacity_mah"]) / 1000.0 * 3600.0
        soc_t, ocv_t = np.array(b["soc"], float), np.array(b["ocv"], float)
        s = float(b["initial_charge"])
        vcut = float(b["cutoff"]) * cells
        V = float(np.interp(s, soc_t, ocv_t)) * cells
        ewh = 0.0
        for k in range(n):
            pe = ps[k] / eff + avi
            voc = float(np.interp(s, soc_t, ocv_t)) * cells
            disc = voc * voc - 4 * R * pe
            if disc < 0:
                break
            I = (voc - math.sqrt(disc)) / (2 * R)
            V = voc - I * R
            s -= I * dt / cap_as
            ewh += V * I * dt / 3600.0
            if V < vcut or s <= 0:
                break
        init = float(b["initial_charge"])
        drawn_sim, drawn_rep = init - rem, init - s
        rel_c = abs(drawn_rep - drawn_sim) / max(drawn_sim, 1e-12)
        rel_v = abs(V - volt) / volt
        self.replay_stats.update(remaining_replay=s, remaining=rem, voltage_replay=V,
                                 voltage=volt, charge_rel=rel_c, voltage_rel=rel_v,
                                 replay_steps=k + 1, steps=n)
        self.check(rel_c <= REPLAY_TOL, J, None,
                   f"replayed battery draws {drawn_rep:.6g} of capacity (remaining "
                   f"{s:.6g}), summary {drawn_sim:.6g} (remaining {rem!r}): rel {rel_c:.3g}")
        self.check(rel_v <= REPLAY_TOL, J, None,
                   f"replayed final voltage {V:.6g} V vs summary {volt!r} V: rel {rel_v:.3g}")

    # ------------------------------------------------------------------ C
    def audit_absences(self):
        if not self.imu:
            est = [c for c in self.header if c.startswith("est_")]
            self.check(not est and "attitude_error_deg" not in self.header,
                       "trajectory.csv", 1,
                       f"attitude not imu but columns {est + [c for c in self.header if c == 'attitude_error_deg']}")
            present = [c for c in self.s if "attitude_error" in c]
            self.check(not present, "summary.json", None,
                       f"attitude not imu but summary has {present}")
        if self.battery is None:
            self.check("battery" not in self.s, "summary.json", None,
                       f"no battery set (agent.battery = "
                       f"{(self.w.get('agent') or {}).get('battery')!r}) but summary has "
                       f"battery {self.s.get('battery')!r}")

    # ------------------------------------------------------------------ D
    def _table(self, name):
        path = os.path.join(self.folder, name)
        try:
            return read_csv(path)
        except (OSError, StopIteration) as e:
            raise Malformed(f"{path}: {e}")

    def audit_obstacles(self):
        T, F, E, J = "trajectory.csv", "flights.csv", "events.csv", "summary.json"
        w, agent, veh = self.w, self.w.get("agent") or {}, self.vehicle
        D = int(w.get("dimensions", 2))
        try:
            rc = float(veh["collision_radius"])
            margin = float(agent.get("obstacle_margin", 0.5))
            crash_speed = float(agent.get("crash_speed", 1.0))
            prate = float(agent.get("physics_rate", 1000.0))
            crate = float(agent.get("control_rate", 500.0))
            lrate = float(agent.get("log_rate", 50.0))
            rd = float((w.get("search") or {})["detection_radius"])
        except (KeyError, TypeError, ValueError) as e:
            raise Malformed(f"{self.folder}: resolved world lacks a quadrotor/obstacle key: {e}")
        R = rc + margin
        boundary = (w.get("arena") or {}).get("boundary", "truncate")
        S = Shapes(w["obstacles"], D)
        h = self.header
        need = ["t", "x", "y", "z", "mode", "vx", "vy", "vz", "tracking_error"]
        miss = [c for c in need if c not in h]
        if miss:
            raise Malformed(f"{self.folder}/{T}: no column {miss}")
        if not self.rows:
            raise Malformed(f"{self.folder}/{T}: no rows")
        v, sig = columns(h, self.rows, ["t", "x", "y", "z", "vx", "vy", "vz", "tracking_error"])
        t = v["t"]
        X = np.stack([v["x"], v["y"], v["z"]][:D], 1)
        V = np.stack([v["vx"], v["vy"], v["vz"]][:D], 1)
        te = v["tracking_error"]
        mode = np.array([r[h.index("mode")] for r in self.rows])
        fh, frows = self._table("flights.csv")
        eh, erows = self._table("events.csv")
        rh, rrows = self._table("rewards.csv")
        try:
            fi = {c: fh.index(c) for c in ["t_start", "x0", "y0", "z0", "executed_length", "end"]}
            ei = {c: eh.index(c) for c in ["t", "kind", "reward", "x", "y", "z"]}
            ri = {c: rh.index(c) for c in ["index", "x", "y", "z"]}
            fl = [dict(t=float(r[fi["t_start"]]), end=r[fi["end"]], length=float(r[fi["executed_length"]]),
                       x=np.array([float(r[fi[c]]) for c in ("x0", "y0", "z0")][:D])) for r in frows]
            ev = [dict(t=float(r[ei["t"]]), kind=r[ei["kind"]], reward=r[ei["reward"]],
                       x=np.array([float(r[ei[c]]) for c in ("x", "y", "z")][:D])) for r in erows]
            rw = {int(r[ri["index"]]): np.array([float(r[ri[c]]) for c in ("x", "y", "z")][:D]) for r in rrows}
        except (ValueError, IndexError) as e:
            raise Malformed(f"{self.folder}: flights/events/rewards: {e}")
        status = self.s.get("status")
        crashed = status == "crashed"
        n = len(t)
        sdm = S.sd(X)                                       # (rows, obstacles)
        jn = np.argmin(sdm, 1)
        clear = sdm[np.arange(n), jn]
        vmax = float(np.max(np.sqrt((V * V).sum(1))))
        # Bullet's contacts are soft: a body the controller keeps pushing against a surface
        # (a slow approach sliding round a corner) sinks up to about a centimetre into it
        # before the penetration recovery holds it (docs/model.md 2a): 2 cm allowed.
        pen = max(crash_speed / prate, 0.02)
        eps = vmax * (1.0 / crate + 1.0 / prate) + 1e-6
        Tmax = self.s.get("max_tracking_error")
        st = self.obstacle_stats = dict(obstacles=S.n, R=R, rows=n, min_clearance=float(clear.min()),
                                        t_min_clearance=float(t[int(np.argmin(clear))]), pen=pen, eps=eps)
        shown = {}

        def report(ok, file, line, msg, key="D"):
            # every violation counts; the first 20 of each check (key) are printed
            self.checks += 1
            if not ok:
                shown[key] = shown.get(key, 0) + 1
                if shown[key] <= 20:
                    self.fail(file, line, msg)
                elif shown[key] == 21:
                    self.fail(file, None, f"... further {key} violations not printed")
                else:
                    self.failures.append("(suppressed)")
            return ok

        def where(i):
            return f"t = {t[i]!r} ({mode[i]}) at {X[i].tolist()}"

        # D1a
        last = n - 1
        for i in range(n):
            if crashed and i == last:
                continue
            report(clear[i] >= rc - pen, T, i + 2,
                   f"{where(i)}: clearance {clear[i]:.6g} m to obstacles[{jn[i]}] < "
                   f"collision_radius {rc} - {pen:.3g}: the body is inside the obstacle", "D1a")
        # D1b: leg starts and their clearances
        offgrid = np.abs(t * lrate - np.round(t * lrate)) > 1e-6 * max(1.0, lrate)
        starts = {0.0: float(clear[0])}
        for i in np.nonzero(offgrid)[0]:
            starts[float(t[i])] = float(clear[i])
        for f in fl:
            starts.setdefault(f["t"], float(S.sd(f["x"][None])[0].min()))
        def floors(starts):
            st_t = np.array(sorted(starts))
            st_c = np.array([starts[k] for k in st_t])
            k = np.searchsorted(st_t, t, side="left") - 1    # latest start strictly before t
            k[k < 0] = 0
            return st_t, st_c, k, np.minimum(R, st_c[k])

        st_t, st_c, k, floor = floors(starts)
        # a leg end on the log grid leaves no off-grid row; the reference restarts at the
        # vehicle there, so the next row's tracking error drops: such rows may start legs
        # too, and may only lower the floor (never raise it)
        drop = np.zeros(n, bool)
        drop[:-1] = (te[1:] < 0.5 * te[:-1]) & (te[:-1] - te[1:] > 0.005)
        more = dict(starts)
        for i in np.nonzero(drop & ~offgrid)[0]:
            more.setdefault(float(t[i]), float(clear[i]))
        floor = np.minimum(floor, floors(more)[3])
        st["grid_leg_starts"] = len(more) - len(starts)
        forage = mode == "forage"
        slack = clear - (floor - te - eps)
        if forage.any():
            fi_ = np.nonzero(forage)[0]
            st.update(forage_rows=int(forage.sum()), min_forage_clearance=float(clear[forage].min()),
                      min_slack_row_te=float((slack - eps)[forage].min()),
                      t_min_slack=float(t[fi_[int(np.argmin(slack[forage]))]]))
            st["min_clear_plus_te_minus_R"] = float((clear + te - R)[forage].min())
            if isinstance(Tmax, (int, float)):
                st["min_slack_summary_T"] = float((clear - (floor - Tmax))[forage].min())
        for i in np.nonzero(forage)[0]:
            report(slack[i] >= 0, T, i + 2,
                   f"{where(i)}: clearance {clear[i]:.6g} m to obstacles[{jn[i]}] < {floor[i]:.6g} = min(R = "
                   f"{R:.6g}, {st_c[k[i]]:.6g} at the leg start t = {st_t[k[i]]!r}) - tracking_error "
                   f"{te[i]:.6g} - {eps:.3g}: the margin is not kept", "D1b")
        if isinstance(Tmax, (int, float)):
            tol_te = half_ulp(te, sig["tracking_error"]) + 1e-12
            bad = np.nonzero(te > Tmax + tol_te)[0]
            report(len(bad) == 0, T, int(bad[0]) + 2 if len(bad) else None,
                   f"{len(bad)} rows' tracking_error exceeds summary max_tracking_error {Tmax!r}"
                   + (f" (first {te[bad[0]]!r} at t = {t[bad[0]]!r})" if len(bad) else ""))
        # D1c: touches
        touches, fast = 0, 0.0
        for i in np.nonzero(clear <= rc + TOUCH)[0]:
            touches += 1
            nrm = S.normal(X[i], jn[i])
            into = -float(V[i] @ nrm)
            fast = max(fast, into)
            if crashed and i == last:
                continue
            report(into <= crash_speed, T, i + 2,
                   f"{where(i)}: touches obstacles[{jn[i]}] (clearance {clear[i]:.6g} m) moving into it"
                   f" at {into:.4g} m/s > crash_speed {crash_speed} but the run did not end crashed there", "D1c")
        st.update(touching_rows=touches, touching_forage=int(np.sum(forage & (clear <= rc + TOUCH))),
                  max_speed_into_at_touch=fast)
        # D2: line of sight at detections and approach starts
        nd = na = 0
        maxrun = 0.0
        for line, e in enumerate(ev, start=2):
            if e["kind"] not in ("detect", "approach"):
                continue
            try:
                p = rw[int(e["reward"])]
            except (ValueError, KeyError):
                report(False, E, line, f"{e['kind']} of reward {e['reward']!r}: no such reward in rewards.csv")
                continue
            runs = S.runs(e["x"], p)
            j = int(np.argmax(runs))
            maxrun = max(maxrun, float(runs[j]))
            dist = float(np.linalg.norm(p - e["x"]))
            if e["kind"] == "detect":
                nd += 1
            else:
                na += 1
            report(runs[j] <= LOS_TOL, E, line,
                   f"t = {e['t']!r}: {e['kind']} of reward {e['reward']} at {p.tolist()} from "
                   f"{e['x'].tolist()}: the line of sight runs {runs[j]:.6g} m through obstacles[{j}]", "D2")
            report(dist <= rd + 1e-6, E, line,
                   f"t = {e['t']!r}: {e['kind']} of reward {e['reward']} at distance {dist:.9g} m > r_d {rd}", "D2r")
        st.update(detects=nd, approaches=na, max_sight_run=maxrun)
        # D3: obstacle ends
        tindex = {float(x): i for i, x in enumerate(t)}
        offs = []
        for fno, f in enumerate(fl):
            line = fno + 2
            if f["end"] == "obstacle":
                if fno + 1 < len(fl):
                    tend, xend = fl[fno + 1]["t"], fl[fno + 1]["x"]
                    i = tindex.get(tend)
                    if not report(i is not None, T, None,
                                  f"flight {fno} ends obstacle at t = {tend!r} (the next flight's start) "
                                  f"but no trajectory row has that time (rows come at leg ends)"):
                        continue
                    report(float(np.max(np.abs(X[i] - xend))) <= 1e-9 * max(1.0, float(np.max(np.abs(xend)))),
                           F, line + 1, f"flight {fno + 1} starts at {xend.tolist()} but the row at t = "
                           f"{tend!r} is at {X[i].tolist()}")
                else:
                    i = last
                    tend, xend = t[i], X[i]
                sdj = S.sd(xend[None])[0]                  # where flights.csv says it ended
                top = R + te[i] + eps + (WEDGE_SLACK if (f["length"] == 0 or boundary == "reflect") else 0.0)
                bot = R - te[i] - eps
                ok = np.nonzero((sdj >= bot) & (sdj <= top))[0]
                jj = int(np.argmin(np.abs(sdj - R)))
                offs.append(float(sdj[jj] - R))
                report(len(ok) > 0, F, line,
                       f"flight {fno} ends obstacle at t = {tend!r}, {xend.tolist()}, but no obstacle's "
                       f"clearance lies in [{bot:.6g}, {top:.6g}] (R = {R:.6g}, tracking_error "
                       f"{te[i]:.4g}); the nearest to R: obstacles[{jj}] at {sdj[jj]:.6g} m", "D3")
                if boundary == "truncate" and fno + 1 < len(fl):
                    # an obstacle end goes straight on to the next flight (no Mode B between)
                    report(fl[fno + 1]["length"] > 0 or fl[fno + 1]["end"] != "obstacle", F, line + 1,
                           f"flight {fno + 1} follows an obstacle end at once and has length 0: on "
                           f"truncate its direction is drawn again against obstacles within R + 0.1 m")
        zero = [k for k, f in enumerate(fl) if f["length"] == 0]
        if boundary == "truncate":
            # D3c, a note and not a failure: docs/model.md leaves it open (below)
            for k in zero:
                if k and fl[k - 1]["end"] == "obstacle" and fl[k - 1]["t"] <= fl[k]["t"]:
                    continue                                # D3b's failure
                self.warnings.append(
                    f"NOTE {os.path.join(self.folder, F)} row {k + 2}: flight {k} (t = {fl[k]['t']!r}) has "
                    f"executed length 0 and ends {fl[k]['end']!r} on truncate, "
                    + ("the first flight" if k == 0 else "after Mode B" if fl[k - 1]["end"] == "detection"
                       else f"after a flight that ended {fl[k - 1]['end']!r}") +
                    " (not an obstacle end): counted, although sections 2 and 2a say truncate redraws a direction that would end the flight at"
                    " once ('every counted flight has a length') and the quadrotor's stop follows"
                    " arena.boundary 'as for the idealized searcher'")
        st.update(obstacle_ends=len(offs), zero_length_flights=len(zero))
        if offs:
            st.update(end_minus_R_min=min(offs), end_minus_R_max=max(offs))
        # D4: crashes
        failure = self.s.get("failure")
        m = CRASH_RE.search(failure) if isinstance(failure, str) else None
        if crashed and m:
            kk, speed = int(m.group(1)), float(m.group(2))
            if report(kk < S.n, J, None, f"failure {failure!r} names obstacles[{kk}] but the world has "
                      f"{S.n} obstacles"):
                c = float(sdm[last, kk])
                st.update(crash_obstacle=kk, crash_clearance=c, crash_speed=speed,
                          crash_row_speed_into=-float(V[last] @ S.normal(X[last], kk)))
                report(rc - speed / prate - pen <= c <= rc + CRASH_TOL, T, last + 2,
                       f"{failure!r}: the last row {where(last)} is {c:.6g} m from obstacles[{kk}], not "
                       f"within [{rc - speed / prate - pen:.4g}, {rc + CRASH_TOL:.4g}] (collision_radius {rc})")
                report(c <= clear[last] + CRASH_TOL, T, last + 2,
                       f"{failure!r}: the last row is {c:.6g} m from obstacles[{kk}] but {clear[last]:.6g} m"
                       f" from obstacles[{jn[last]}]")
            report(speed >= crash_speed - 0.005, J, None,
                   f"{failure!r}: a crash at {speed} m/s, not above crash_speed {crash_speed}")
            report(bool(fl) and fl[-1]["end"] == "failed", F, len(fl) + 1,
                   f"crashed but the last flight ends {fl[-1]['end'] if fl else None!r}, not 'failed'")
        elif crashed:
            st["crash"] = f"not an obstacle: {failure!r}"
            self.notes.append(f"crashed without naming an obstacle: {failure!r}")
        else:
            report(not (isinstance(failure, str) and "obstacles[" in failure), J, None,
                   f"status {status} but failure {failure!r} names an obstacle")

    def run(self):
        self.load()
        self.audit_absences()
        if self.imu:
            self.audit_imu()
        if self.battery is not None:
            self.audit_battery()
        if self.obstacles:
            self.audit_obstacles()
        return self.failures


def main(argv):
    global REPLAY_TOL
    args = argv[1:]
    if len(args) >= 2 and args[0] == "--replay-tol":
        REPLAY_TOL = float(args[1])
        args = args[2:]
    verbose = False
    if args and args[0] in ("-v", "--verbose"):
        verbose, args = True, args[1:]
    if not args:
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 2
    total_fail, total_checks, bad = 0, 0, False
    for folder in args:
        a = Audit(folder)
        try:
            fails = a.run()
        except Malformed as e:
            print(f"MALFORMED {e}")
            bad = True
            continue
        for f in fails:
            if f != "(suppressed)":
                print(f)
        for wn in a.warnings:
            print(wn)
        total_fail += len(fails)
        total_checks += a.checks
        kind = ", ".join(k for k, on in (("imu", a.imu), ("battery", a.battery is not None),
                                         ("obstacles", a.obstacles)) if on) or "plain"
        print(f"{folder}: {kind}, {len(a.rows)} rows, {a.checks} checks, {len(fails)} failures")
        if verbose:
            for name in ("row_stats", "bounds", "replay_stats", "obstacle_stats"):
                if hasattr(a, name):
                    print(f"  {name}: " + ", ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}"
                                                    for k, v in getattr(a, name).items()))
            for n in a.notes:
                print(f"  note: {n}")
    print(f"audit_vehicle: {len(args)} folders, {total_checks} checks, {total_fail} failures")
    if bad:
        return 2
    return 1 if total_fail else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
