#!/usr/bin/python3
"""Independent audit of levysim's quadrotor attitude-estimate and battery outputs.

    audit_vehicle.py [--replay-tol FRAC] RUN_DIR [RUN_DIR...]

Written from docs/model.md (section 7: "Translational lift and blade flapping",
"Rotor-speed noise", "Energy", "Sensors and estimation", "The battery"; section 10) and
README.md ("The quadrotor", "Sensors, estimation and the battery", "Outputs") only. No
simulator source or C++ test was read. Standard library and numpy only.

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
Exit status: 0 all passed, 1 any failure, 2 unreadable or malformed input.
"""

import csv
import json
import math
import os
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


class Audit:
    def __init__(self, folder):
        self.folder = folder
        self.failures = []
        self.checks = 0
        self.notes = []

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

    # ------------------------------------------------------------------ A
    def audit_imu(self):
        T = "trajectory.csv"
        h = self.header
        if not self.check(h[-5:] == EST_COLS, T, 1,
                          f"imu run: header must end with {','.join(EST_COLS)}, ends with "
                          f"{','.join(h[-5:])}"):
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

    def run(self):
        self.load()
        self.audit_absences()
        if self.imu:
            self.audit_imu()
        if self.battery is not None:
            self.audit_battery()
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
            print(f)
        total_fail += len(fails)
        total_checks += a.checks
        kind = ", ".join(k for k, on in (("imu", a.imu), ("battery", a.battery is not None)) if on) or "plain"
        print(f"{folder}: {kind}, {len(a.rows)} rows, {a.checks} checks, {len(fails)} failures")
        if verbose:
            for name in ("row_stats", "bounds", "replay_stats"):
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
