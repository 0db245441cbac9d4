#!/usr/bin/python3
"""Independent brute-force auditor for levysim run folders.

    audit_run.py RUN_DIR [RUN_DIR...]

Prints one line per violation, then `audit: N folders, M checks, K violations`.
Exit status: 0 no violation, 1 violations, 2 unreadable or malformed input.
Importable: `audit(run_dir) -> list[str]` (raises `Malformed`).

Written from the model specification only (no simulator source was read): the path is
rebuilt from trajectory.csv, the events are replayed in file order, and every geometric
claim is re-derived by brute force (every path piece against every reward, numpy; with
obstacles, every line of sight against every obstacle near it).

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
  registers *every* cluster in range is not asserted (it is for collect: path among
  obstacles, check_obstacle_pickups, and without line of sight, check_passed_by).
* arrival_order: clusters with equal first_detection_time may come in any order.
* c == r_d with `path`: a reward collected at the instant it would be detected is
  no longer available, so a detect event for it is reported (detect only available
  rewards), as is a Mode B episode without an approach.

Obstacles (model 2a)
--------------------
A world without `obstacles` is audited exactly as before (every obstacle branch is
skipped). With obstacles the geometry is our own (class Obstacles): closed boxes
(slab method in the box frame) and cylinders (disc quadratic, z slab in 3D), 2D
footprints in 2D; a segment's *run* through an obstacle is the length of their
intersection; candidates are pruned with a uniform grid of AABBs (cells >= r_d, so a
searcher-to-reward segment meets at most 2 cells per axis) and, for long segments, a
dense AABB test.
* Sight. Blocked = a run > GRAZE = 1e-9 m (the model's kGrazeLength). Before reporting
  that a reward *should* have been seen (missed detection, mode_forage, look-again
  candidates' absence, arrival collects) it must be surely visible: run <= VIS_SURE =
  1e-10 m. Before reporting that a reward was seen *wrongly* (detect, approach target,
  arrival collect, cluster_found) it must be surely hidden: run > OBS_TOL = 1e-6 m. In
  between either outcome is accepted. Measured on real runs: the line of sight at
  detects and approaches runs <= 9.9e-10 m through a corner (visible for the model);
  1e-8 m of flight before an in-ball detection it is already blocked.
* Missed detections (check_obstacle_sight) are found by sampling each chord every
  min(0.05 m, r_d / 200), plus its exact entry, its end and 1e-5 .. 1e-2 m before its
  end: one-sided (a visible window shorter than the step can be missed, never
  invented); an earlier visible moment is reported only when it precedes the detection
  by more than SIGHT_MARGIN = 1e-6 m of flight (the model bisects to 1e-9 m).
* Surfaces: a flight end or a reflection vertex is on an obstacle when within OBS_TOL
  of its surface (measured: <= 1.2e-12 m); a trajectory segment may run through an
  obstacle for at most OBS_TOL (measured: <= 9.9e-10 m, approaches along a line of
  sight that grazes a corner); rewards and the start inside an obstacle deeper than POS.
* Reflections are checked on one face of one obstacle; on an edge, a corner, two
  obstacles or an obstacle and a wall the normal is not unique and the vertex is
  skipped (measured mirror error elsewhere <= 5e-14).
* A reflect flight that ends `obstacle` (wedged, "more than 16 reflections in a row
  without moving") must touch at least two surfaces: on one convex surface a mirrored
  direction always leads away from it.
* cluster_found also needs one of the cluster's rewards within r_d in sight (the
  model registers clusters where rewards are seen: detections and look-agains).

Line of sight off (model 2a, "Without line of sight")
----------------------------------------------------
`search.line_of_sight: false` with obstacles: detection as in open space (obstacles
ignored, they still cut flights), Mode B only along free straight lines, and a blocked
reward *passed by*. The line-of-sight checks are replaced: the open-space missed-
detection check (check_forage_no_missed_detection) and detects exactly on the r_d ball
(check_detect_events) run again, with passed-by rewards counted as unavailable; Mode B
candidates (look-agains, mode_forage, the start, arrival collects) are the rewards
whose straight line is free (`free`: the same segment test as sight, run <= VIS_SURE
to be required, <= OBS_TOL to be allowed); check_obstacle_sight (line of sight) is
skipped. Every other obstacle check runs unchanged (segments free, ends on surfaces,
reflections, rewards outside obstacles).
* Passed by (Auditor._derive_passes, check_passed_by): a detected reward whose line
  from the detection point is blocked, and (reading of the model, see below) every
  reward within r_d with a blocked line at a Mode B look-again point (every approach
  that is not the first one after a detect of its own target, every mode_forage, and
  the start when Mode B does not begin at t = 0). Released at the first moment the path
  (either mode) is farther than r_d + PASS_EPS, PASS_EPS = 1e-9 (1 + r_d) m, with the
  usual tol band (ambiguous, never reported, in between). A passed-by reward must not
  be detected or approached before its release; after a pass-by detection the next
  Mode B event, at the detection's time and point, is an approach of another reward
  or mode_forage, and the next flight starts there.
* The looks: the model passes by "the detected one, and every blocked one in range when
  Mode B looks (at the start, on looking again, on arrival)"; "on arrival" is read as
  the look-again at each arrival point (where the next approach or mode_forage is
  written). At t = 0 with rewards within r_d of the start but none with a free line,
  Mode B does not begin (no mode_collect, "exactly as above"): the start is still a
  look (the rewards are passed by, their clusters registered: levysim writes
  cluster_found at t = 0 with no mode_collect), so t = 0 counts as a registration point.
* Cluster registration ("at every look the rewards in range are registered before the
  blocked ones are passed by"): at every look and every detect, each cluster with an
  available reward (alive, not hidden, not passed by) within r_d - tol, free line or
  not, must be found by then (a sufficient condition, asserted only here).
* collect: arrival: every alive reward within c with a surely free line is collected,
  passed-by ones too ("it can still be collected ... on arrival once its line is
  free"); none behind an obstacle.
* Not exercised by real runs: after a pass-by detection Mode B approaches another
  reward only if one with a free line is within r_d there, which needs an exact tie
  (any other available reward in range would have been detected first); all 326
  pass-by detections of audit_test.sh's runs end in mode_forage. The check is there.
* Measured on audit_test.sh's 15 runs (the town, its sparse field with r_d = 20 m, the
  forest, the 3D world, the low ridges, hand-built walls): detects on the ball within
  7.3e-14 m, approach lines run 0 m through obstacles, pass-by detections' lines run
  >= 0.021 m through their obstacle (326 of them).

Pick-ups on the way among obstacles (model 2a; section 5, `collect: path`)
-------------------------------------------------------------------------
A pick-up needs a free straight line from the searcher to the reward, whatever
line_of_sight says: a reward is picked up at the first moment of its chord through the c
ball from which the line is free, or not at all on that piece of path; approaches pick
up along their line the same way; DF only. check_obstacle_pickups, by brute force over
every trajectory piece (both modes) and every reward, both line-of-sight settings:
* Every collect's line from the event position to the reward runs <= OBS_TOL through
  every obstacle (the model's moment is free: <= GRAZE; OBS_TOL leaves room for our
  face-rule simplification below).
* First moment: each chord through the c - tol ball, clipped at the reward's collection
  less SIGHT_MARGIN (1e-6 m of path; never collected: the run's end less it), is
  sampled at its entry, every h = min(0.05 m, c / 100), at its end and 1e-5 .. 1e-2 m
  before its end; a sample with a surely free line (run <= VIS_SURE) is reported as an
  earlier pick-up the model makes (`picked up there first`) or a missed one (`never
  collected`). Tolerance: levysim bisects the free moment to kSightTolerance = 1e-9 m,
  and 1e-6 m before it every real pick-up inside the ball still has its line running
  >= 1.7e-7 m through its obstacle (measured), 3 orders above VIS_SURE; the
  obstacle-free band of check_df_collects keeps only its lower bound with obstacles.
  One-sided: a free window shorter than h can be missed, never invented.
* Registration (model 10, "a reward hidden from every look can still be collected ...
  its cluster is then registered at that collection"): a cluster_found at no detect or
  look time is at a collect of one of the cluster's own rewards, at its point; at every
  look (the start, every approach but the first of its Mode B episode, every
  mode_forage) each cluster with an alive reward within r_d - tol, surely in sight
  (line of sight off: in range, not passed by), is registered by then: a cluster found
  at a collection was hidden from every earlier look.
* Face rule: our terrain runs apply the model's rule (a segment starting within GRAZE
  of a face and leaving through its plane is not blocked by it) to the first prism
  only. Measured: on a ridge crest a pick-up's line (pk_ridges_s2, events.csv line 554,
  reward 0) runs 1.647e-9 m (exact in rationals) through terrain cell (9, 11) a, whose
  top face the searcher is 8.8e-10 m below and 2.8e-10 m beside, the line leaving
  through that face's plane: free for the model, accepted here (<= OBS_TOL).
* Measured on audit_test.sh's 14 path runs (town, forest, 3D boxes and cylinders,
  ridges, a fence of thin walls, walled pockets; truncate and reflect; line of sight on
  and off; c = r_d once): 4326 collects (7 in Mode A, 2463 on approaches besides their
  targets), their lines run <= 9.9e-10 m through obstacles (but the crest case above);
  66 pick-ups inside the c ball (the line cleared there) in 12 runs, 114 rewards hidden
  within c before their collection, 6 clusters first registered at a collection (the
  pockets); a.pick_stats keeps these numbers per folder.

Terrain (model 2a, "Terrain")
-----------------------------
The last item of world.obstacles may be `{terrain: {origin, cell, heights}}` (3D only;
heights[j][i] at x0 + i cell, y0 + j cell). The solid is the union of 2 (nx-1) (ny-1)
convex prisms, triangle a = (i,j),(i+1,j),(i+1,j+1) and b = (i,j),(i+1,j+1),(i,j+1) of
cell (i, j), each down to 1 m below min(arena floor, lowest height); each prism is an
obstacle under every rule above. levysim's files carry no obstacle index, so messages
name prisms as the model does, `terrain cell (i, j) a|b` (internally prism k =
2 (j (nx-1) + i) + (0 a, 1 b), after the boxes and cylinders). Geometry (class Terrain):
* Runs: a segment is split at its crossings of the grid lines X = k, Y = k and the
  diagonals X - Y = k (grid units); none of these crosses a triangle, so each piece lies
  over one prism and its run through it is the part below that triangle's plane (and
  above the bottom): exact, no candidate search over the 3200 prisms of a 41 x 41 grid.
  Segments above the highest grid point under their xy box are skipped (a 2D sparse
  table of maxima). The face rule of the model is applied (a segment starting within
  GRAZE of a face plane of its first prism and leaving through or along it is not
  blocked by that prism).
* Points: signed distances to a prism are exact (inside, the largest face-plane
  distance; outside, the nearest face or edge); candidates are the cells within the
  tolerance. "Inside the terrain" (rewards, the start, trajectory rows) is reported
  when a lower bound of the depth exceeds the tolerance: min(vertical depth / sqrt(1 +
  G^2), xy distance to the footprint's edge, height above the bottom), G the steepest
  slope (the ground is G-Lipschitz). A point on the footprint's edge below the ground
  height lies on a prism's vertical side (surface, where flights end and reflect); a
  point on the shared vertical side of two prisms under the ground is inside, and such
  a prism is no surface contact (Obstacles.contacts).
* Reflections on a top face are checked on its normal (-dh/dx, -dh/dy, 1)/norm, on a
  footprint side on the horizontal normal; on a cell's edge or diagonal (two prisms) the
  vertex is skipped like a box's edge.
* World: terrain last, footprint meeting the arena, not wholly above the ceiling.
* Measured on hills.yaml and a ridged terrain (7 runs): ends on the ground within
  3e-14 m of the surface, trajectory segments run <= 2.5e-14 m through a prism, mirror
  errors <= 1.6e-14; lines of sight at approaches run up to 9.4e-10 m through a ridge's
  prism (below kGrazeLength: visible for the model).
"""

import csv
import json
import math
import os
import sys

import numpy as np

REL = 1e-9
ROUND = 1e-12

TRAJ_HEADER = ["t", "x", "y", "z", "mode", "agent"]
FLIGHT_HEADER = ["index", "t_start", "x0", "y0", "z0", "commanded_length",
                 "executed_length", "end"]
EVENT_HEADER = ["t", "kind", "reward", "cluster", "x", "y", "z", "agent"]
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
        # This audit is of a single searcher: the team member column (last) is 0 throughout.
        if hdr[-1] == "agent" and r[-1] != "0":
            raise Malformed(f"{path} line {i + 2}: agent {r[-1]!r}, a single searcher is 0")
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


# ----------------------------------------------------------------------------- obstacles
# Obstacles (model section 2a), re-derived here from the world as written in
# summary.json: boxes (centre, full size, yaw about +z) and upright cylinders (centre
# x, y, radius; in 3D z from base to base + height); in 2D their footprints. Closed
# convex sets. A segment is *blocked* by one when it runs through it for more than
# GRAZE; its run through a box is the slab-method interval in the box frame, through a
# cylinder the disc quadratic intersected with the z slab.
GRAZE = 1e-9         # kGrazeLength of the model
VIS_SURE = 1e-10     # a run below this is surely no block (our rounding: ~1e-13 m)
OBS_TOL = 1e-6       # obstacle tolerance: surfaces, free segments, visible-with-tolerance
SIGHT_MARGIN = 1e-6  # m of flight: an earlier visible moment must precede the detection by this


class Obstacles:
    """The world's obstacles as arrays, with a uniform grid for candidate pruning.

    kind 0 = box, 1 = cylinder; c (n,D) centre (a 3D cylinder's at mid-height); h (n,D)
    half extents in the obstacle frame (a cylinder: r, r[, height/2]); cs, sn the yaw
    (boxes; cylinders 1, 0); AABBs blo, bhi."""

    def __init__(self, specs, D, lo, hi, cell, where):
        self.D = D
        kind, cen, half, yaw = [], [], [], []
        self.terrain = None
        self.terrain_pos = []          # positions of terrain items in world.obstacles
        tspec = None
        for i, o in enumerate(specs):
            w = f"{where}: world.obstacles[{i}]"
            if not isinstance(o, dict) or len(o) != 1:
                raise Malformed(f"{w}: expected one of box / cylinder / terrain")
            (k, p), = o.items()
            if k == "terrain":
                if D != 3:
                    raise Malformed(f"{w}: terrain in a 2D world (refused by the model)")
                if tspec is not None:
                    raise Malformed(f"{w}: a second terrain (auditor limitation: one terrain)")
                self.terrain_pos.append(i)
                tspec = (p, w)
                continue
            try:
                if k == "box":
                    c = [float(v) for v in p["center"]]
                    s = [float(v) for v in p["size"]]
                    if len(c) < D or len(s) < D or any(v <= 0 for v in s[:D]):
                        raise Malformed(f"{w}: box center/size need {D} values, sizes > 0")
                    kind.append(0)
                    cen.append(c[:D])
                    half.append([0.5 * v for v in s[:D]])
                    yaw.append(math.radians(float(p.get("yaw_deg", 0.0) or 0.0)))
                elif k == "cylinder":
                    c = [float(v) for v in p["center"]]
                    r = float(p["radius"])
                    if len(c) < 2 or r <= 0:
                        raise Malformed(f"{w}: cylinder center needs x, y and radius > 0")
                    kind.append(1)
                    if D == 3:
                        ht = float(p["height"])
                        base = float(p.get("base", 0.0) or 0.0)
                        if ht <= 0:
                            raise Malformed(f"{w}: cylinder height must be > 0")
                        cen.append([c[0], c[1], base + 0.5 * ht])
                        half.append([r, r, 0.5 * ht])
                    else:
                        cen.append(c[:2])
                        half.append([r, r])
                    yaw.append(0.0)
                else:
                    raise Malformed(f"{w}: unknown obstacle kind {k!r}")
            except (KeyError, TypeError, ValueError) as e:
                raise Malformed(f"{w}: bad obstacle {o!r}: {e}")
        self.n = len(kind)             # boxes and cylinders; terrain prisms follow
        if tspec is not None:
            self.terrain = Terrain(tspec[0], lo, hi, self.n, tspec[1])
        self.ntot = self.n + (self.terrain.n if self.terrain is not None else 0)
        self.kind = np.array(kind, int)
        self.c = np.array(cen, float).reshape(-1, D)
        self.h = np.array(half, float).reshape(-1, D)
        yaw = np.array(yaw, float)
        self.cs, self.sn = np.cos(yaw), np.sin(yaw)
        self.cs[self.kind == 1], self.sn[self.kind == 1] = 1.0, 0.0
        ext = self.h.copy()
        b = self.kind == 0
        ext[b, 0] = np.abs(self.cs[b]) * self.h[b, 0] + np.abs(self.sn[b]) * self.h[b, 1]
        ext[b, 1] = np.abs(self.sn[b]) * self.h[b, 0] + np.abs(self.cs[b]) * self.h[b, 1]
        ext *= 1 + 1e-12
        self.blo, self.bhi = self.c - ext, self.c + ext
        self.inside_arena = np.all((self.bhi >= lo) & (self.blo <= hi), axis=1)
        # Grid: cells of side g >= `cell` (the caller's longest "short" segment), at most
        # ~40k cells; every obstacle listed in each cell its AABB (clipped) meets.
        span = hi - lo
        g = max(float(cell), float(np.max(span)) / (200.0 if D == 2 else 34.0))
        self.g, self.glo = g, lo.copy()
        self.nc = np.maximum(1, np.ceil(span / g).astype(int))
        pairs = []
        for j in range(self.n):
            c0 = self._cell(np.maximum(self.blo[j], lo))
            c1 = self._cell(np.minimum(self.bhi[j], hi))
            if np.any(c1 < c0):
                continue
            grids = np.meshgrid(*[np.arange(c0[k], c1[k] + 1) for k in range(D)], indexing="ij")
            flat = np.ravel_multi_index([gg.ravel() for gg in grids], self.nc)
            pairs.append(np.stack([flat, np.full(flat.size, j)], 1))
        P = np.concatenate(pairs) if pairs else np.zeros((0, 2), int)
        ncell = int(np.prod(self.nc))
        cnt = np.bincount(P[:, 0], minlength=ncell) if len(P) else np.zeros(ncell, int)
        self.maxk = max(1, int(cnt.max()) if ncell else 1)
        self.lists = np.full((ncell, self.maxk), -1, int)
        if len(P):
            P = P[np.lexsort((P[:, 1], P[:, 0]))]
            start = np.concatenate([[0], np.cumsum(cnt)])[P[:, 0]]
            self.lists[P[:, 0], np.arange(len(P)) - start] = P[:, 1]

    def _cell(self, x):
        return np.clip(np.floor((x - self.glo) / self.g).astype(int), 0, self.nc - 1)

    # ------------------------------------------------------------------ candidates
    def _pairs(self, mn, mx):
        """(segment, obstacle) pairs whose AABBs overlap, for AABBs mn..mx (m,D)."""
        m = len(mn)
        if m == 0 or self.n == 0:
            return np.zeros(0, int), np.zeros(0, int)
        short = np.all(mx - mn <= self.g, axis=1)
        I, J = [], []
        si = np.nonzero(short)[0]
        step = max(1, 200_000 // (self.maxk << self.D))
        for c0 in range(0, len(si), step):
            idx = si[c0:c0 + step]
            a0, a1 = self._cell(mn[idx]), self._cell(mx[idx])
            cols = []
            for off in np.ndindex(*([2] * self.D)):
                cc = a0 + np.array(off)
                valid = np.all(cc <= a1, axis=1)
                cc = np.minimum(cc, self.nc - 1)
                L = self.lists[np.ravel_multi_index(cc.T, self.nc)].copy()
                L[~valid] = -1
                cols.append(L)
            C = np.concatenate(cols, axis=1)
            ok = C >= 0
            Cj = np.where(ok, C, 0)
            ok &= np.all((self.blo[Cj] <= mx[idx][:, None, :]) & (self.bhi[Cj] >= mn[idx][:, None, :]), axis=2)
            ii, kk = np.nonzero(ok)
            I.append(idx[ii])
            J.append(Cj[ii, kk])
        li = np.nonzero(~short)[0]
        step = max(1, 400_000 // max(self.n, 1))
        for c0 in range(0, len(li), step):
            idx = li[c0:c0 + step]
            ok = np.all((self.blo[None, :, :] <= mx[idx][:, None, :]) & (self.bhi[None, :, :] >= mn[idx][:, None, :]), axis=2)
            ii, jj = np.nonzero(ok)
            I.append(idx[ii])
            J.append(jj)
        if not I:
            return np.zeros(0, int), np.zeros(0, int)
        I, J = np.concatenate(I), np.concatenate(J)
        o = np.argsort(I, kind="stable")
        return I[o], J[o]

    # ------------------------------------------------------------------ primitives
    def _local(self, X, j):
        """X (P,D) in the frame of obstacles j (P,): rotated by -yaw about the centre."""
        r = X - self.c[j]
        cs, sn = self.cs[j], self.sn[j]
        out = r.copy()
        out[:, 0] = cs * r[:, 0] + sn * r[:, 1]
        out[:, 1] = -sn * r[:, 0] + cs * r[:, 1]
        return out

    def _rot(self, d, j):
        cs, sn = self.cs[j], self.sn[j]
        out = d.copy()
        out[:, 0] = cs * d[:, 0] + sn * d[:, 1]
        out[:, 1] = -sn * d[:, 0] + cs * d[:, 1]
        return out

    @staticmethod
    def _slab(a, d, h):
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            s1 = (-h - a) / d
            s2 = (h - a) / d
        par = d == 0
        inside = np.abs(a) <= h
        lo = np.where(par, np.where(inside, -np.inf, np.inf), np.minimum(s1, s2))
        hi = np.where(par, np.where(inside, np.inf, -np.inf), np.maximum(s1, s2))
        return lo, hi

    def runs(self, A, B, j):
        """Length (m) of segment A->B (P,D) inside obstacle j (P,), per pair."""
        P = len(j)
        if P == 0:
            return np.zeros(0)
        al, dl = self._local(A, j), self._rot(B - A, j)
        lo, hi = np.zeros(P), np.ones(P)
        h = self.h[j]
        box = self.kind[j] == 0
        for k in (0, 1):
            l1, h1 = self._slab(al[:, k], dl[:, k], h[:, k])
            lo = np.where(box, np.maximum(lo, l1), lo)
            hi = np.where(box, np.minimum(hi, h1), hi)
        cyl = ~box
        if cyl.any():
            qa = dl[:, 0] ** 2 + dl[:, 1] ** 2
            qb = al[:, 0] * dl[:, 0] + al[:, 1] * dl[:, 1]
            qc = al[:, 0] ** 2 + al[:, 1] ** 2 - h[:, 0] ** 2
            disc = qb * qb - qa * qc
            sq = np.sqrt(np.maximum(disc, 0.0))
            with np.errstate(divide="ignore", invalid="ignore"):
                s1 = (-qb - sq) / qa
                s2 = (-qb + sq) / qa
            par = qa == 0
            l1 = np.where(par, np.where(qc <= 0, -np.inf, np.inf), np.where(disc >= 0, s1, np.inf))
            h1 = np.where(par, np.where(qc <= 0, np.inf, -np.inf), np.where(disc >= 0, s2, -np.inf))
            lo = np.where(cyl, np.maximum(lo, l1), lo)
            hi = np.where(cyl, np.minimum(hi, h1), hi)
        if self.D == 3:
            l1, h1 = self._slab(al[:, 2], dl[:, 2], h[:, 2])
            lo, hi = np.maximum(lo, l1), np.minimum(hi, h1)
        L = np.sqrt(((B - A) ** 2).sum(1))
        return np.maximum(hi - lo, 0.0) * L

    def sd(self, X, j):
        """Signed distance of points X (P,D) to obstacles j (P,) (negative inside)."""
        if len(j) == 0:
            return np.zeros(0)
        l = self._local(X, j)
        h = self.h[j]
        q = np.abs(l) - h                                   # boxes: per-axis excess
        cyl = self.kind[j] == 1
        rho = np.sqrt(l[:, 0] ** 2 + l[:, 1] ** 2) - h[:, 0]
        if self.D == 2:
            qc = rho[:, None]
        else:
            qc = np.stack([rho, q[:, 2]], 1)                # cylinders: (radial, z)
        sd_b = np.sqrt((np.maximum(q, 0.0) ** 2).sum(1)) + np.minimum(q.max(1), 0.0)
        sd_c = np.sqrt((np.maximum(qc, 0.0) ** 2).sum(1)) + np.minimum(qc.max(1), 0.0)
        return np.where(cyl, sd_c, sd_b)

    def normal(self, x, j, tol):
        """Outward unit normal of obstacle j at surface point x, or None on an edge
        or corner (two faces within tol)."""
        if j >= self.n:
            return self.terrain.normal(x, j - self.n, tol)
        l = self._local(x[None, :], np.array([j]))[0]
        h = self.h[j]
        if self.kind[j] == 0:
            q = np.abs(l) - h
            near = np.nonzero(np.abs(q) <= tol)[0]
            if len(near) != 1 or np.sum(q > -tol) != 1:
                return None
            k = near[0]
            nl = np.zeros(self.D)
            nl[k] = 1.0 if l[k] >= 0 else -1.0
        else:
            rho = math.hypot(l[0], l[1])
            side = abs(rho - h[0]) <= tol
            cap = self.D == 3 and abs(abs(l[2]) - h[2]) <= tol
            if side == cap or rho == 0:
                return None
            nl = np.zeros(self.D)
            if side:
                nl[0], nl[1] = l[0] / rho, l[1] / rho
            else:
                nl[2] = 1.0 if l[2] >= 0 else -1.0
        cs, sn = self.cs[j], self.sn[j]
        n = nl.copy()
        n[0] = cs * nl[0] - sn * nl[1]
        n[1] = sn * nl[0] + cs * nl[1]
        return n

    # ------------------------------------------------------------------ queries
    def name(self, j):
        """An obstacle's name in messages: `obstacle j` (boxes and cylinders, index in
        world.obstacles) or `terrain cell (i, j) a|b` (the model's name for a prism)."""
        j = int(j)
        if j >= self.n and self.terrain is not None:
            return self.terrain.name(j - self.n)
        return f"obstacle {j}"

    def worst(self, A, B):
        """Per segment A->B (m,D): (longest run through one obstacle, that obstacle's
        index or -1)."""
        A = np.asarray(A, float).reshape(-1, self.D)
        B = np.asarray(B, float).reshape(-1, self.D)
        m = len(A)
        out, arg = np.zeros(m), np.full(m, -1, int)
        if self.n:
            mn, mx = np.minimum(A, B), np.maximum(A, B)
            I, J = self._pairs(mn, mx)
            if len(I):
                r = self.runs(A[I], B[I], J)
                o = np.lexsort((r, I))
                last = np.r_[I[o][1:] != I[o][:-1], True]
                sel = o[last]
                out[I[sel]], arg[I[sel]] = r[sel], np.where(r[sel] > 0, J[sel], -1)
        if self.terrain is not None:
            rt, kt = self.terrain.maxrun(A, B, want=True)
            t = rt > out
            out[t], arg[t] = rt[t], np.where(kt[t] >= 0, kt[t] + self.n, -1)
        return out, arg

    def maxrun(self, A, B):
        """Per segment A->B (m,D): its longest run through one obstacle (m)."""
        m = len(A)
        out = np.zeros(m)
        if m and self.terrain is not None:
            out = self.terrain.maxrun(A, B)
        if m == 0 or self.n == 0:
            return out
        mn, mx = np.minimum(A, B), np.maximum(A, B)
        I, J = self._pairs(mn, mx)
        step = 500_000
        for c0 in range(0, len(I), step):
            i, jj = I[c0:c0 + step], J[c0:c0 + step]
            r = self.runs(A[i], B[i], jj)
            st = np.flatnonzero(np.r_[True, i[1:] != i[:-1]])
            v = np.maximum.reduceat(r, st)
            out[i[st]] = np.maximum(out[i[st]], v)
        return out

    def near(self, X, tol, terrain=True):
        """(point, obstacle, signed distance) for every obstacle whose AABB comes
        within tol of a point X (m,D) (terrain prisms: footprint and z range within
        tol; terrain=False: boxes and cylinders only)."""
        I, J = self._pairs(X - tol, X + tol)
        s = self.sd(X[I], J)
        if terrain and self.terrain is not None:
            It, Kt, st = self.terrain.near(X, tol)
            I, J, s = np.concatenate([I, It]), np.concatenate([J, Kt + self.n]), np.concatenate([s, st])
        return I, J, s

    def min_sd(self, X, tol=0.0, terrain=True):
        """Per point: the smallest signed distance to an obstacle whose AABB lies
        within tol (inf if none)."""
        out = np.full(len(X), np.inf)
        I, J, s = self.near(X, tol, terrain)
        if len(I):
            np.minimum.at(out, I, s)
        return out

    def contacts(self, v, tol):
        """Obstacles whose surface passes within tol of point v (D,). A terrain prism
        counts only where v is not surely inside the terrain (deeper than tol): the
        prisms' shared vertical sides are no surface of the terrain."""
        I, J, s = self.near(v[None, :], tol)
        on = J[np.abs(s) <= tol]
        if self.terrain is not None and np.any(on >= self.n):
            lb = float(self.terrain.inside(v[None, :])[0][0])
            if lb > tol:
                on = on[on < self.n]
        return np.unique(on)


# ----------------------------------------------------------------------------- terrain
# Terrain (model 2a, "Terrain"): heights H[j, i] at (x0 + i c, y0 + j c) (row j is y,
# column i is x). Each cell (i, j) is two triangles, a = (i, j), (i+1, j), (i+1, j+1) and
# b = (i, j), (i+1, j+1), (i, j+1) (split along the diagonal (i, j)-(i+1, j+1)); each
# triangle's column down to zb = min(arena floor, lowest height) - 1 m is a convex prism
# and an obstacle of its own. In grid coordinates X = (x - x0) / c, Y = (y - y0) / c the
# triangles are bounded by the three line families X = k, Y = k and X - Y = k (integer
# k), none of which crosses a triangle's interior: a straight segment split at its
# crossings of those lines is a chain of pieces each over one triangle, and its run
# through that triangle's prism is the part of the piece below the triangle's plane (and
# above zb), exact (linear on the piece). A point's height above the ground is exact
# the same way (the cell and triangle under it, the plane's height there); whether it
# lies inside the solid also asks how far it is from the footprint's vertical sides.
TERRAIN_SIDES = ("a", "b")


class Terrain:
    """The terrain of a 3D world as the union of its 2 (nx-1) (ny-1) prisms; prism k =
    2 (j (nx-1) + i) + (0 for a, 1 for b), obstacle index base + k (after the boxes and
    cylinders; levysim's files carry no obstacle index, messages name the cell)."""

    def __init__(self, spec, lo, hi, base, where):
        try:
            self.x0, self.y0 = (float(v) for v in spec["origin"][:2])
            self.c = float(spec["cell"])
            rows = spec["heights"]
        except (KeyError, TypeError, ValueError) as e:
            raise Malformed(f"{where}: bad terrain {list(spec) if isinstance(spec, dict) else spec!r}: {e}")
        if not (self.c > 0 and math.isfinite(self.c)):
            raise Malformed(f"{where}: terrain cell must be > 0, got {self.c}")
        if (not isinstance(rows, list) or len(rows) < 2 or not all(isinstance(r, list) for r in rows)
                or len({len(r) for r in rows}) != 1 or len(rows[0]) < 2):
            raise Malformed(f"{where}: terrain heights must be a rectangular grid of at least 2 x 2")
        try:
            H = np.array(rows, float)
        except (TypeError, ValueError) as e:
            raise Malformed(f"{where}: terrain heights: {e}")
        if not np.all(np.isfinite(H)):
            raise Malformed(f"{where}: terrain heights must be finite")
        self.H = H
        self.ny, self.nx = H.shape
        self.base = int(base)
        self.n = 2 * (self.nx - 1) * (self.ny - 1)
        self.zb = min(float(lo[2]), float(H.min())) - 1.0
        self.hmax = float(H.max())
        self.scale = float(max(np.max(np.abs(lo)), np.max(np.abs(hi)), abs(self.x0), abs(self.y0),
                               abs(self.x0) + self.c * (self.nx - 1), abs(self.y0) + self.c * (self.ny - 1)))
        # per triangle: z = P0 + PU u + PV v with u = X - i, v = Y - j (grid units)
        h00, h10, h01, h11 = H[:-1, :-1], H[:-1, 1:], H[1:, :-1], H[1:, 1:]
        self.P0 = np.stack([h00, h00], -1).ravel()
        self.PU = np.stack([h10 - h00, h11 - h01], -1).ravel()
        self.PV = np.stack([h11 - h10, h01 - h00], -1).ravel()
        # top of each prism (max vertex height), for candidate pruning
        self.top = np.stack([np.maximum(np.maximum(h00, h10), h11),
                             np.maximum(np.maximum(h00, h01), h11)], -1).ravel()
        self.fp_lo = np.array([self.x0, self.y0])
        self.fp_hi = self.fp_lo + self.c * np.array([self.nx - 1, self.ny - 1])
        # the ground is Lipschitz with the steepest face's slope G: a point at vertical
        # depth d under it is at least d / sqrt(1 + G^2) from the top surface
        self.lip = 1.0 / math.sqrt(1.0 + float(np.max((self.PU / self.c) ** 2 + (self.PV / self.c) ** 2)))
        # 2D sparse table of the heights' maxima over 2^a x 2^b blocks of grid points
        # (range maxima in O(1): a segment above the highest point under its xy box misses
        # the ground, which interpolates those points); skipped for huge grids
        La, Lb = self.nx.bit_length(), self.ny.bit_length()
        self.rmq = None
        if La * Lb * self.nx * self.ny <= 4_000_000:
            R = np.full((La, Lb, self.ny, self.nx), -np.inf)
            R[0, 0] = H
            for a in range(La):
                if a:
                    w = 1 << (a - 1)
                    R[a, 0, :, :self.nx - w] = np.maximum(R[a - 1, 0, :, :self.nx - w], R[a - 1, 0, :, w:])
                for b in range(1, Lb):
                    w = 1 << (b - 1)
                    R[a, b, :self.ny - w, :] = np.maximum(R[a, b - 1, :self.ny - w, :], R[a, b - 1, w:, :])
            self.rmq = R

    # ------------------------------------------------------------------ naming
    def cell_of(self, k):
        k = int(k)
        q, t = divmod(k, 2)
        j, i = divmod(q, self.nx - 1)
        return i, j, t

    def name(self, k):
        i, j, t = self.cell_of(k)
        return f"terrain cell ({i}, {j}) {TERRAIN_SIDES[t]}"

    # ------------------------------------------------------------------ points
    def locate(self, x, y):
        """Grid cell, triangle and local (u, v) under points (x, y); inside: within the
        footprint (closed)."""
        X = (np.asarray(x, float) - self.x0) / self.c
        Y = (np.asarray(y, float) - self.y0) / self.c
        inside = (X >= 0) & (X <= self.nx - 1) & (Y >= 0) & (Y <= self.ny - 1)
        i = np.clip(np.floor(X), 0, self.nx - 2).astype(int)
        j = np.clip(np.floor(Y), 0, self.ny - 2).astype(int)
        u, v = X - i, Y - j
        t = (v > u).astype(int)
        k = 2 * (j * (self.nx - 1) + i) + t
        return k, u, v, inside

    def ground(self, X):
        """Per point X (m,3): (ground height under it, -inf outside the footprint;
        prism index k under it, -1 outside)."""
        X = np.asarray(X, float).reshape(-1, 3)
        k, u, v, inside = self.locate(X[:, 0], X[:, 1])
        h = self.P0[k] + self.PU[k] * u + self.PV[k] * v
        return np.where(inside, h, -np.inf), np.where(inside, k, -1)

    def depth(self, X):
        """Per point: how far below the ground surface it lies, vertically (> 0 inside
        the solid; -inf outside the footprint or below zb), and the prism under it."""
        X = np.asarray(X, float).reshape(-1, 3)
        h, k = self.ground(X)
        d = h - X[:, 2]
        return np.where((k >= 0) & (X[:, 2] >= self.zb), d, -np.inf), k

    def inside(self, X):
        """Per point: (a lower bound on its distance to the terrain's surface when it
        lies inside the solid, <= 0 otherwise; its vertical depth under the ground;
        the prism under it). The surface is the ground (bound: vertical depth x
        1/sqrt(1+G^2)), the footprint's vertical sides (the xy distance to the footprint's
        edge) and the bottom."""
        X = np.asarray(X, float).reshape(-1, 3)
        d, k = self.depth(X)
        edge = np.minimum((X[:, :2] - self.fp_lo).min(1), (self.fp_hi - X[:, :2]).min(1))
        lb = np.minimum(np.minimum(d * self.lip, edge), X[:, 2] - self.zb)
        return np.where(np.isfinite(d), lb, -np.inf), d, k

    def _planes(self, k):
        """Prisms k (P,): outward unit normals N (P,5,3) and offsets O (P,5) (inside:
        N.x <= O; faces top, bottom, 3 sides) and the 9 edges E0, E1 (P,9,3)."""
        k = np.asarray(k, int)
        q, t = np.divmod(k, 2)
        j, i = np.divmod(q, self.nx - 1)
        # triangle vertices in grid coordinates, counter-clockwise
        gi = np.stack([i, i + 1, i + 1], 1)
        gj = np.stack([j, j, j + 1], 1)
        bi = np.stack([i, i + 1, i], 1)
        bj = np.stack([j, j + 1, j + 1], 1)
        gi = np.where(t[:, None] == 1, bi, gi)
        gj = np.where(t[:, None] == 1, bj, gj)
        V = np.stack([self.x0 + self.c * gi, self.y0 + self.c * gj, self.H[gj, gi]], 2)     # (P,3,3) top
        Bt = V.copy()
        Bt[:, :, 2] = self.zb
        P = len(k)
        N = np.zeros((P, 5, 3))
        O = np.zeros((P, 5))
        nt = np.cross(V[:, 1] - V[:, 0], V[:, 2] - V[:, 0])
        nt /= np.linalg.norm(nt, axis=1)[:, None]
        N[:, 0] = nt
        O[:, 0] = (nt * V[:, 0]).sum(1)
        N[:, 1, 2] = -1.0
        O[:, 1] = -self.zb
        for e in range(3):
            a, b = V[:, e, :2], V[:, (e + 1) % 3, :2]
            d = b - a
            ne = np.stack([d[:, 1], -d[:, 0]], 1)
            ne /= np.linalg.norm(ne, axis=1)[:, None]
            N[:, 2 + e, :2] = ne
            O[:, 2 + e] = (ne * a).sum(1)
        idx = [(0, 1), (1, 2), (2, 0)]
        E0 = np.concatenate([np.stack([V[:, a] for a, _ in idx], 1), np.stack([Bt[:, a] for a, _ in idx], 1), Bt], 1)
        E1 = np.concatenate([np.stack([V[:, b] for _, b in idx], 1), np.stack([Bt[:, b] for _, b in idx], 1), V], 1)
        return N, O, E0, E1

    def sd(self, X, k):
        """Exact signed distance of points X (P,3) to prisms k (P,) (negative inside):
        inside, the largest face-plane distance (convex polytope); outside, the nearest
        of the faces whose plane the point projects into and of the 9 edges."""
        X = np.asarray(X, float).reshape(-1, 3)
        if len(k) == 0:
            return np.zeros(0)
        N, O, E0, E1 = self._planes(k)
        s = np.einsum("pfd,pd->pf", N, X) - O                       # (P,5)
        Y = X[:, None, :] - s[:, :, None] * N                       # projections on each face plane
        g = np.einsum("pgd,pfd->pfg", N, Y) - O[:, None, :]         # (P,f,g)
        g[:, np.arange(5), np.arange(5)] = -np.inf
        dface = np.where(np.all(g <= 0, axis=2), np.abs(s), np.inf).min(1)
        e = E1 - E0
        ee = np.maximum((e * e).sum(2), 1e-300)
        w = X[:, None, :] - E0
        tt = np.clip((w * e).sum(2) / ee, 0.0, 1.0)
        r = w - tt[:, :, None] * e
        dedge = np.sqrt((r * r).sum(2)).min(1)
        smax = s.max(1)
        return np.where(smax <= 0, smax, np.minimum(dface, dedge))

    def candidates(self, X, tol):
        """(point, prism) pairs whose footprint comes within tol of point X (m,3) in xy
        and whose z range [zb, highest vertex] within tol of its z."""
        X = np.asarray(X, float).reshape(-1, 3)
        m = len(X)
        if m == 0:
            return np.zeros(0, int), np.zeros(0, int)
        gx = (X[:, 0] - self.x0) / self.c
        gy = (X[:, 1] - self.y0) / self.c
        r = tol / self.c
        i0 = np.floor(gx - r).astype(int)
        i1 = np.floor(gx + r).astype(int)
        j0 = np.floor(gy - r).astype(int)
        j1 = np.floor(gy + r).astype(int)
        # a point exactly on the far edge of the footprint belongs to the last cell
        i0 = np.where(gx - r == self.nx - 1, self.nx - 2, i0)
        j0 = np.where(gy - r == self.ny - 1, self.ny - 2, j0)
        nw = int(max(1, np.max(i1 - i0) + 1))
        nh = int(max(1, np.max(j1 - j0) + 1))
        I, K = [], []
        for di in range(nw):
            for dj in range(nh):
                ii, jj = i0 + di, j0 + dj
                ok = (ii <= i1) & (jj <= j1) & (ii >= 0) & (ii <= self.nx - 2) & (jj >= 0) & (jj <= self.ny - 2)
                for t in (0, 1):
                    kk = 2 * (jj * (self.nx - 1) + ii) + t
                    o2 = ok.copy()
                    o2[ok] &= (X[ok, 2] <= self.top[kk[ok]] + tol) & (X[ok, 2] >= self.zb - tol)
                    w = np.nonzero(o2)[0]
                    I.append(w)
                    K.append(kk[w])
        I, K = np.concatenate(I), np.concatenate(K)
        o = np.argsort(I, kind="stable")
        return I[o], K[o]

    def near(self, X, tol):
        """(point, prism, signed distance) for prisms whose footprint and z range come
        within tol of X: the distance is exact, so |sd| <= tol is "on the surface"."""
        I, K = self.candidates(X, tol)
        return I, K, self.sd(np.asarray(X, float).reshape(-1, 3)[I], K)

    def normal(self, x, k, tol):
        """Outward unit normal of prism k at its surface point x, or None on an edge (two
        faces within tol)."""
        N, O, _, _ = self._planes(np.array([k]))
        s = N[0] @ np.asarray(x, float) - O[0]
        near = np.nonzero(np.abs(s) <= tol)[0]
        if len(near) != 1 or np.sum(s > -tol) != 1:
            return None
        return N[0, near[0]].copy()

    # ------------------------------------------------------------------ segments
    def maxrun(self, A, B, want=False):
        """Per segment A->B (m,3): its longest run (m) through one prism, and with want
        the prism (-1 for none). Split at the crossings of X = k, Y = k, X - Y = k; each
        piece lies over one triangle; the run is the part below its plane and above zb.
        The model's face rule: a piece that starts at the segment's start within GRAZE
        of its prism's top face and does not head below it is not blocked by it."""
        A = np.asarray(A, float).reshape(-1, 3)
        B = np.asarray(B, float).reshape(-1, 3)
        m = len(A)
        out = np.zeros(m)
        arg = np.full(m, -1, int)
        if m == 0:
            return (out, arg) if want else out
        # reject: wholly above the highest vertex, or the xy box off the footprint
        keep = ((np.minimum(A[:, 2], B[:, 2]) <= self.hmax) & (np.maximum(A[:, 2], B[:, 2]) >= self.zb)
                & np.all(np.minimum(A[:, :2], B[:, :2]) <= self.fp_hi, axis=1)
                & np.all(np.maximum(A[:, :2], B[:, :2]) >= self.fp_lo, axis=1))
        idx = np.nonzero(keep)[0]
        if len(idx) and self.rmq is not None:
            idx = idx[np.minimum(A[idx, 2], B[idx, 2]) <= self._hmax_under(A[idx], B[idx])]
        STEP = 100_000
        for c0 in range(0, len(idx), STEP):
            s = idx[c0:c0 + STEP]
            r, k = self._runs(A[s], B[s])
            out[s], arg[s] = r, k
        return (out, arg) if want else out

    def _hmax_under(self, A, B):
        """Per segment: the highest grid point of the cells under its xy bounding box."""
        g0 = (np.minimum(A[:, :2], B[:, :2]) - self.fp_lo) / self.c
        g1 = (np.maximum(A[:, :2], B[:, :2]) - self.fp_lo) / self.c
        top = np.array([self.nx - 1, self.ny - 1])
        i0 = np.clip(np.floor(g0), 0, top).astype(int)
        i1 = np.clip(np.ceil(g1), 0, top).astype(int)
        n = i1 - i0 + 1
        a = np.floor(np.log2(n)).astype(int)
        a = np.where((1 << (a + 1)) <= n, a + 1, np.where((1 << a) > n, a - 1, a))   # exact floor(log2)
        R = self.rmq
        ax, ay = a[:, 0], a[:, 1]
        x1, y1 = i1[:, 0] - (1 << ax) + 1, i1[:, 1] - (1 << ay) + 1
        x0, y0 = i0[:, 0], i0[:, 1]
        return np.maximum(np.maximum(R[ax, ay, y0, x0], R[ax, ay, y1, x0]),
                          np.maximum(R[ax, ay, y0, x1], R[ax, ay, y1, x1]))

    def _pieces(self, A, B):
        """Split segments A->B (m,3) over the footprint at the grid lines and diagonals:
        (segment, t_a, t_b, prism, gap(t) = z minus the prism's top plane, zA, dz, L),
        pieces of positive length in segment and parameter order."""
        m = len(A)
        c = self.c
        XA, YA = (A[:, 0] - self.x0) / c, (A[:, 1] - self.y0) / c
        dX, dY = (B[:, 0] - A[:, 0]) / c, (B[:, 1] - A[:, 1]) / c
        zA, dz = A[:, 2], B[:, 2] - A[:, 2]
        L = np.sqrt(((B - A) ** 2).sum(1))
        # clip to the footprint: X in [0, nx-1], Y in [0, ny-1]
        t0, t1 = np.zeros(m), np.ones(m)
        for F, dF, top in ((XA, dX, self.nx - 1), (YA, dY, self.ny - 1)):
            with np.errstate(divide="ignore", invalid="ignore"):
                s1, s2 = (0 - F) / dF, (top - F) / dF
            par = dF == 0
            ins = (F >= 0) & (F <= top)
            lo = np.where(par, np.where(ins, -np.inf, np.inf), np.minimum(s1, s2))
            hi = np.where(par, np.where(ins, np.inf, -np.inf), np.maximum(s1, s2))
            t0, t1 = np.maximum(t0, lo), np.minimum(t1, hi)
        ok = t1 >= t0
        seg = [np.nonzero(ok)[0]] * 2
        tts = [t0[ok], t1[ok]]
        for F, dF in ((XA, dX), (YA, dY), (XA - YA, dX - dY)):
            Fa, Fb = F + t0 * dF, F + t1 * dF
            kmin = np.floor(np.minimum(Fa, Fb)) + 1
            kmax = np.ceil(np.maximum(Fa, Fb)) - 1
            n = np.where(ok & (dF != 0), np.maximum(kmax - kmin + 1, 0), 0).astype(int)
            tot = int(n.sum())
            if tot == 0:
                continue
            rep = np.repeat(np.arange(m), n)
            off = np.arange(tot) - np.repeat(np.cumsum(n) - n, n)
            kk = kmin[rep] + off
            tt = np.clip((kk - F[rep]) / dF[rep], t0[rep], t1[rep])
            seg.append(rep)
            tts.append(tt)
        seg = np.concatenate(seg)
        tt = np.concatenate(tts)
        o = np.lexsort((tt, seg))
        seg, tt = seg[o], tt[o]
        same = seg[1:] == seg[:-1]
        ps, ta, tb = seg[:-1][same], tt[:-1][same], tt[1:][same]
        pos = tb > ta
        ps, ta, tb = ps[pos], ta[pos], tb[pos]
        tm = 0.5 * (ta + tb)
        k, _, _, _ = self.locate(self.x0 + c * (XA[ps] + tm * dX[ps]), self.y0 + c * (YA[ps] + tm * dY[ps]))
        j, i = np.divmod(k // 2, self.nx - 1)

        def gap(t):       # z of the segment minus the plane of the piece's triangle
            uu = XA[ps] + t * dX[ps] - i
            vv = YA[ps] + t * dY[ps] - j
            return zA[ps] + t * dz[ps] - (self.P0[k] + self.PU[k] * uu + self.PV[k] * vv)

        return ps, ta, tb, k, gap, zA, dz, L

    def min_gap(self, A, B):
        """Per segment: its lowest height above the ground surface (vertical; negative
        below it; inf off the footprint): the gap is linear on each piece."""
        A = np.asarray(A, float).reshape(-1, 3)
        B = np.asarray(B, float).reshape(-1, 3)
        out = np.full(len(A), np.inf)
        for c0 in range(0, len(A), 100_000):
            sl = slice(c0, c0 + 100_000)
            ps, ta, tb, k, gap, zA, dz, L = self._pieces(A[sl], B[sl])
            if len(ps):
                np.minimum.at(out[sl], ps, np.minimum(gap(ta), gap(tb)))
        return out

    def _runs(self, A, B):
        m = len(A)
        ps, ta, tb, k, gap, zA, dz, L = self._pieces(A, B)
        lo, hi = ta.copy(), tb.copy()
        for f0, f1 in ((gap(ta), gap(tb)), (self.zb - (zA[ps] + ta * dz[ps]), self.zb - (zA[ps] + tb * dz[ps]))):
            with np.errstate(divide="ignore", invalid="ignore"):
                tc = ta + (tb - ta) * f0 / (f0 - f1)
            both_out = (f0 > 0) & (f1 > 0)
            lo = np.where(both_out, np.inf, np.where((f0 > 0) & (f1 <= 0), np.maximum(lo, tc), lo))
            hi = np.where(both_out, -np.inf, np.where((f0 <= 0) & (f1 > 0), np.minimum(hi, tc), hi))
        run = np.maximum(hi - lo, 0.0) * L[ps]
        # the model's face rule at the segment's start: a segment starting within GRAZE
        # of a face plane of the prism under its first piece and leaving through that
        # plane or along it is not blocked by that prism (convex, behind the plane)
        f = np.nonzero((ta == 0.0) & (run > 0))[0]
        if len(f):
            N, O, _, _ = self._planes(k[f])
            s = np.einsum("pfd,pd->pf", N, A[ps[f]]) - O
            dn = np.einsum("pfd,pd->pf", N, B[ps[f]] - A[ps[f]])
            run[f[np.any((np.abs(s) <= GRAZE) & (dn >= 0), axis=1)]] = 0.0
        out = np.zeros(m)
        arg = np.full(m, -1, int)
        if len(ps):
            o = np.lexsort((run, ps))
            last = np.r_[ps[o][1:] != ps[o][:-1], True]
            sel = o[last]
            out[ps[sel]] = run[sel]
            arg[ps[sel]] = np.where(run[sel] > 0, k[sel], -1)
        return out, arg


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

        # Obstacles (model 2a). None for a world without them: every obstacle-aware
        # branch below is skipped and the folder is audited exactly as before.
        specs = w.get("obstacles") or []
        if not isinstance(specs, list):
            raise Malformed(f"{p}: world.obstacles is not a list")
        self.obs = Obstacles(specs, D, self.lo, self.hi, self.rd, p) if specs else None
        self.los = bool(s.get("line_of_sight", True)) if self.obs is not None else False
        # search.line_of_sight: false with obstacles (model 2a, "Without line of sight"):
        # detection as in open space, Mode B only along free straight lines, blocked
        # rewards passed by until the path is farther than r_d + PASS_EPS.
        self.nolos = self.obs is not None and not self.los
        self.pass_eps = 1e-9 * (1.0 + self.rd)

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

    def sight_run(self, X, R):
        """Per pair (X[i], R[i]): the longest run of the segment through one obstacle
        (0 without obstacles or without line of sight): > GRAZE is blocked."""
        X = np.asarray(X, float).reshape(-1, self.D)
        R = np.asarray(R, float).reshape(-1, self.D)
        if self.obs is None or not self.los:
            return np.zeros(len(X))
        return self.obs.maxrun(np.broadcast_to(X, R.shape).copy() if len(X) == 1 else X, R)

    def line_run(self, X, R):
        """Per pair (X[i], R[i]): the longest run of the straight segment through one
        obstacle, whatever the line-of-sight setting (0 without obstacles): the straight
        approach from X to R is blocked when > GRAZE."""
        X = np.asarray(X, float).reshape(-1, self.D)
        R = np.asarray(R, float).reshape(-1, self.D)
        if self.obs is None or len(R) == 0:
            return np.zeros(len(R))
        return self.obs.maxrun(np.broadcast_to(X, R.shape).copy() if len(X) == 1 else X, R)

    def free(self, x, idx, sure=True):
        """Booleans for rewards idx: the straight line from x to each is free (Mode B
        may approach it). sure=True: surely free (run <= VIS_SURE, before reporting a
        reward that should have been picked); sure=False: free within OBS_TOL (before
        reporting one picked through a wall). Without obstacles every line is free."""
        idx = np.asarray(idx, int)
        if self.obs is None or len(idx) == 0:
            return np.ones(len(idx), bool)
        run = self.line_run(np.asarray(x, float)[None, :], self.Q[idx])
        return run <= (VIS_SURE if sure else OBS_TOL)

    def pickable(self, x, idx, sure=True):
        """Mode B's picks: visible (line of sight on) or with a free straight line
        (line of sight off); both are the same segment test, only `true` also gates
        detection."""
        return self.free(x, idx, sure) if self.nolos else self.visible(x, idx, sure)

    def visible(self, x, idx, sure=True):
        """Booleans for rewards idx: seen from x. sure=True: surely visible (run <=
        VIS_SURE, used before reporting a reward that should have been seen);
        sure=False: visible within OBS_TOL (used before reporting one that was seen)."""
        idx = np.asarray(idx, int)
        if self.obs is None or not self.los or len(idx) == 0:
            return np.ones(len(idx), bool)
        run = self.sight_run(np.asarray(x, float)[None, :], self.Q[idx])
        return run <= (VIS_SURE if sure else OBS_TOL)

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
        self._derive_passes()

    def _derive_passes(self):
        """Line of sight off (model 2a, "Without line of sight"): the rewards *passed
        by*, from the events and our own geometry. A reward is passed by (i) when a
        detect names it and its straight line from the detection point is blocked
        (Mode B then does not approach it), and (ii) at every Mode B look-again point
        (every approach that is not the first one after a detect of its own target,
        every mode_forage, and the start when Mode B does not begin at t = 0) where it
        lies within r_d and its straight line is blocked (the model says "a detected
        reward whose approach is blocked"; a blocked reward within r_d at a look-again
        is counted too: left in Mode A inside its ball, the next flight would detect
        it at once, which the model's last sentence rules out). It stays passed by
        until the path is first farther than r_d + PASS_EPS, PASS_EPS = 1e-9 (1 + r_d)
        m (the model's release radius), computed from the path like the NDF release.

        self.passes: reward -> [(event index (-1: the start), time, sure, early, late,
        where)]. sure: blocked beyond OBS_TOL and (at look-agains) within r_d - tol;
        otherwise a possible pass (the tolerance band), which only makes the reward
        ambiguous (never reported either way) until its late release. self.looks: the
        look-again points [(event index, time, position)]."""
        self.passes, self.looks, self.pass_detects = {}, [], []
        if not self.nolos:
            return
        E = len(self.e_t)
        t_d = self.tol(self.rd)
        R_rel = self.rd + self.pass_eps

        def add(r, k, t, sure, where):
            lst = self.passes.setdefault(int(r), [])
            for (k0, t0, s0, e0, l0, w0) in lst:
                # same first exit after t: an earlier pass not yet released covers it
                if (s0 or not sure) and (e0 if sure else l0) > t + self.TT:
                    return
            q = self.Q[int(r)]
            re, rl = self._release_times(q, t, R_rel)
            lst.append((k, t, bool(sure), re, rl, where))

        def look(k, t, x):
            self.looks.append((k, t, x))
            d = self.dist_to_rewards(x)
            cand = np.nonzero(d <= self.rd + t_d)[0]
            if not self.ndf and k >= 0:
                cand = cand[self.first_take_ev[cand] > k]
            if not len(cand):
                return
            run = self.line_run(x[None, :], self.Q[cand])
            for r, dr, ru in zip(cand, d[cand], run):
                if ru > OBS_TOL and dr < self.rd - t_d:
                    add(r, k, t, True, k)
                elif ru > VIS_SURE:
                    add(r, k, t, False, k)

        starts_b = any(self.e_kind[k] == "mode_collect" and self.e_t[k] == 0.0 for k in range(E))
        if not starts_b:
            look(-1, 0.0, self.P[0])
        det = None
        for k in range(E):
            kind = self.e_kind[k]
            if kind == "detect" and self.e_rew[k] >= 0:
                det = k
            elif kind in ("approach", "mode_forage"):
                if kind == "mode_forage" and _closing_mode_forage(self, k):
                    det = None
                    continue            # the run stopped in Mode B: no look-again
                if det is not None and not (kind == "approach" and self.e_rew[k] == self.e_rew[det]):
                    r = self.e_rew[det]
                    ru = float(self.line_run(self.e_p[det][None, :], self.Q[r][None, :])[0])
                    add(r, det, self.e_t[det], ru > OBS_TOL, det)
                    self.pass_detects.append(det)
                elif det is not None:
                    det = None
                    continue            # Mode B starts with the detected reward as target
                det = None
                look(k, self.e_t[k], self.e_p[k])

    def pass_state(self, r, t, ev=None):
        """Line of sight off: 'available', 'passed' (surely passed by, not yet released)
        or 'ambiguous' for reward r at time t (passes written before event ev when
        given, else passes at times <= t)."""
        st = "available"
        for (k, tp, sure, re, rl, w) in self.passes.get(int(r), ()):
            if (ev is not None and k < ev) or (ev is None and tp <= t + self.TT):
                if sure and t < re:
                    return "passed"
                if t < rl:
                    st = "ambiguous"
        return st

    def pass_of(self, r, t, ev=None):
        """The sure pass that makes reward r 'passed' at t (see pass_state), or None."""
        for p in self.passes.get(int(r), ()):
            k, tp, sure, re, rl, w = p
            if ((ev is not None and k < ev) or (ev is None and tp <= t + self.TT)) and sure and t < re:
                return p
        return None

    def _release_times(self, q, t_v, R0=None):
        """First times after t_v at which the path is farther than R0 - tol (early)
        and R0 + tol (late) from q (R0 = r_o by default). On a straight piece the
        distance is convex, so the first piece whose end is outside the ball holds the
        first exit point."""
        R0 = self.ro if R0 is None else R0
        t_o = self.tol(R0)
        out = []
        k0 = int(np.searchsorted(self.pta, t_v - self.TT, "left"))
        for R in (R0 - t_o, R0 + t_o):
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
        if e not in FLIGHT_ENDS and not (e == "obstacle" and a.obs is not None):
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
    the mode the events say the searcher was in; every Mode B episode has an approach.
    Line of sight off: an episode opened by the detect of a passed-by reward may have
    no approach, and its first approach may target another reward (check_passed_by)."""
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
            if after_detect is not None and r != after_detect and not a.nolos:
                # line of sight off: a detected reward with a blocked line is passed by
                # and another may be picked (check_passed_by)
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
            if n_approach == 0 and not (a.nolos and after_detect is not None):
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
    approaching must carry a detect for the lowest-index such reward (ties). With
    obstacles and line of sight on the passes are check_obstacle_sight's; line of sight
    off they are checked here, a passed-by reward (not yet released) unavailable."""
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
        if a.obs is not None and not a.nolos:
            ii = rr = ()      # obstacles: the passes are check_obstacle_sight's (line of sight)
        for i, r in zip(ii, rr):
            missed.append((g[i], r, dm[i, r], s_un[i, r]))
        last = a.plast[g]
        ii, rr = np.nonzero(last[:, None] & (np.abs(de - a.rd) <= t_d) & ahead)
        for i, r in zip(ii, rr):
            touches.setdefault(a.pseg[g[i]] + 1, []).append((r, de[i, r]))

    def available_on_piece(p, r):
        ta = a.pta[p]
        if a.nolos and a.pass_state(r, ta) != "available":
            return False            # passed by (line of sight off), not yet released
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
        if a.nolos and r in a.passes:
            pp = [v for v in a.passes[r] if v[1] <= a.pta[p] + a.TT]
            if pp:
                k_, tp, sure, re, rl, w_ = pp[-1]
                hid = (f"; last passed by at t = {_fmt(tp)} ({_pass_where(k_)}), path left its r_d ball at "
                       f"t = {_fmt(rl)}")
        if a.ndf and r in a.visits:
            k, tv, re, rl = [v for v in a.visits[r] if v[1] <= a.pta[p]][-1]
            hid += (f"; last visited at t = {_fmt(tv)} (events.csv line {k + 2}), "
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
              if (a.t_dead[r] > a.T[v - 1] if not a.ndf else a.ndf_state(r, a.T[v - 1]) == "available")
              and (not a.nolos or a.pass_state(r, a.T[v - 1]) == "available")]
        if a.obs is not None and av:     # line of sight: only rewards surely seen from the vertex
            vis = a.visible(a.P[v], [r for r, _ in av], sure=True)
            av = [x for x, ok in zip(av, vis) if ok]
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
    hidden) and still being approached (not a ball behind the start).
    Obstacles (line of sight): a reward may come into sight inside its ball, so the
    detect is within r_d (+tol), not at it, and the reward is visible from the event
    position (no block longer than OBS_TOL); that no earlier moment saw a reward is
    check_obstacle_sight's. Line of sight off: on the ball, as in open space (that it
    is not passed by is check_passed_by's)."""
    t_d = a.tol(a.rd)
    for k in range(len(a.e_t)):
        if a.e_kind[k] != "detect" or a.e_rew[k] < 0:
            continue
        a.count(4)
        r, t, x = a.e_rew[k], a.e_t[k], a.e_p[k]
        where = f"line {k + 2}"
        d = float(np.linalg.norm(a.mi(a.Q[r] - x)))
        if a.obs is not None and not a.nolos:
            if d > a.rd + t_d:
                a.bad("events.csv", where, f"detect of reward {r} at t = {_fmt(t)} at distance {_fmt(d)} > r_d = {_fmt(a.rd)}")
            a.count()
            run = float(a.sight_run(x[None, :], a.Q[r][None, :])[0])
            if a.los and run > OBS_TOL:
                a.bad("events.csv", where, f"detect of reward {r} at t = {_fmt(t)} from {_fmt(x.tolist())}: hidden, the line of "
                                          f"sight runs {_fmt(run)} m through {_blocker(a, x, a.Q[r])}")
        elif abs(d - a.rd) > t_d:
            # open space, and line of sight off ("detection is as in open space"): on
            # the ball (a reward is released outside its r_d, r_o >= r_d, ball)
            a.bad("events.csv", where, f"detect of reward {r} at t = {_fmt(t)} at distance {_fmt(d)} != r_d = {_fmt(a.rd)}"
                                      f"{' (line of sight off: detection as in open space)' if a.nolos else ''}")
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
    reward within r_d of the start must put the searcher in Mode B at t = 0. With
    obstacles only rewards surely visible (line of sight) count; line of sight off, only
    rewards whose straight line is surely free and that are not passed by."""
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
        bad = bad[a.pickable(a.e_p[k], bad, sure=True)]     # line of sight / free line (obstacles)
        if a.nolos:
            bad = bad[np.array([a.pass_state(r, a.e_t[k], ev=k) == "available" for r in bad], bool)]
        if len(bad):
            lst = ", ".join(f"{r} at {_fmt(float(d[r]))} m" for r in bad[:5])
            adj = (" visible" if a.los else " free (straight line), not passed by,") if a.obs is not None else ""
            a.bad("events.csv", f"line {k + 2}",
                  f"mode_forage at t = {_fmt(a.e_t[k])} with {len(bad)} available{adj} reward(s) within r_d = "
                  f"{_fmt(a.rd)}: {lst}{' ...' if len(bad) > 5 else ''}")
    a.count()
    d0 = a.dist_to_rewards(a.P[0])
    near = np.nonzero(d0 < a.rd - t_d)[0]
    near = near[a.pickable(a.P[0], near, sure=True)]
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
    (spec: "pick one uniformly at random"). Obstacles: the target is visible from the
    pick point and the approach, the line of sight to it, is not blocked (within
    OBS_TOL); the look-again candidates are the visible rewards only. Line of sight
    off: the approach's straight line is free (within OBS_TOL) and the target is not
    passed by (check_passed_by); the look-again candidates are the rewards with a free
    line that are not passed by, and the first approach after the detect of a passed-by
    reward is a look-again choice."""
    t_d, t_c = a.tol(a.rd), a.tol(a.c)
    groups, _ = _approach_groups(a)
    ranks = []
    after_detect, det = set(), None
    for k, kind in enumerate(a.e_kind):
        if kind == "detect":
            det = a.e_rew[k]
        elif kind == "approach":
            if det is not None and (not a.nolos or a.e_rew[k] == det):
                after_detect.add(k)
            det = None
        elif kind == "mode_forage":
            det = None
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
        if a.obs is not None and not a.nolos:
            a.count()
            run = float(a.sight_run(s[None, :], a.Q[q_i][None, :])[0])
            if run > OBS_TOL:
                a.bad("events.csv", where, f"approach target {q_i} picked from {_fmt(s.tolist())} is hidden: the line of "
                                          f"sight (the approach) runs {_fmt(run)} m through {_blocker(a, s, a.Q[q_i])}")
        elif a.nolos:
            a.count()
            run = float(a.line_run(s[None, :], a.Q[q_i][None, :])[0])
            if run > OBS_TOL:
                a.bad("events.csv", where, f"approach target {q_i} picked from {_fmt(s.tolist())} is blocked (line of sight "
                                          f"off): the straight approach runs {_fmt(run)} m through {_blocker(a, s, a.Q[q_i])}")
        # Look-again uniformity statistics (DF only; the first approach after a detect
        # has no choice: it targets the detected reward).
        if not a.ndf and k not in after_detect:
            cand = np.nonzero(d <= a.rd)[0]
            cand = cand[a.available_at_event(k, cand)]
            if a.obs is not None and a.los and len(cand):
                cand = cand[a.sight_run(s[None, :], a.Q[cand]) <= GRAZE]
            if a.nolos and len(cand):
                cand = cand[a.line_run(s[None, :], a.Q[cand]) <= GRAZE]
                cand = cand[np.array([a.pass_state(r, t_a, ev=k) == "available" for r in cand], bool)]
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
    all at the arrival, no other (obstacles: only rewards visible from the arrival
    point, surely visible to be required, visible within OBS_TOL to be allowed; line
    of sight off: a free straight line instead, passed-by rewards included);
    `path`: every reward is collected exactly when the
    path first comes within c of it (time band between the first time within c + tol
    and the first time within c - tol), and none is passed within c and left alive;
    among obstacles only the lower bound (never before the first time within c + tol)
    is checked here, the first moment with a free line is check_obstacle_pickups'."""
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
            need_i = np.nonzero(alive & (d <= a.c - t_c))[0]
            allow_i = np.nonzero(alive & (d <= a.c + t_c))[0]
            if a.obs is not None and not a.nolos:
                need_i = need_i[a.visible(e, need_i, sure=True)]
                allow_i = allow_i[a.visible(e, allow_i, sure=False)]
            elif a.nolos:
                # line of sight off: only rewards with a free straight line are collected
                # on arrival ("exactly as above"), passed-by ones too ("it can still be
                # collected ... on arrival once its line is free")
                need_i = need_i[a.free(e, need_i, sure=True)]
                allow_i = allow_i[a.free(e, allow_i, sure=False)]
            need = set(need_i.tolist()) | {int(q_i)}
            allow = set(allow_i.tolist()) | {int(q_i)}
            miss, extra = sorted(need - got), sorted(got - allow)
            if miss:
                a.bad("events.csv", where, f"arrival at t = {_fmt(t_b)}: alive rewards within c not collected: "
                                          + ", ".join(f"{r} at {_fmt(float(d[r]))} m" for r in miss[:5]))
            if extra:
                a.bad("events.csv", where, f"arrival at t = {_fmt(t_b)}: collected rewards not within c"
                                          f"{' or hidden' if a.obs is not None else ''}: {extra[:5]}")
        else:
            for j in takes:
                if a.e_t[j] < g["t"] - a.TT or a.e_t[j] > t_b + a.TT:
                    a.bad("events.csv", f"line {j + 2}", f"path: collect of {a.e_rew[j]} outside its approach's time span")
    if a.collect == "path":
        te, tl = _first_within(a, [a.c + t_c, a.c - t_c])
        if a.obs is not None:
            # among obstacles the first moment within c may be hidden: only the lower
            # bound (never before the path is within c + tol) holds here; the first
            # moment with a free line is check_obstacle_pickups'
            tl = np.full(a.N, np.inf)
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
    last flight, ending at the run's end; obstacle: see _check_obstacle_end."""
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
        if end == "obstacle":
            _check_obstacle_end(a, i, t1, where)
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


def _contacts(a, v):
    """Obstacles whose surface passes within OBS_TOL of point v, and the walls
    (booleans per axis, like check_flight_continuity's) within POS."""
    on = np.zeros(0, int)
    if a.obs is not None:
        on = a.obs.contacts(v, OBS_TOL)
    wall = (np.abs(v - a.lo) <= a.POS) | (np.abs(v - a.hi) <= a.POS)
    return on, wall


def _blocker(a, x, q):
    """Name of the obstacle the segment x -> q runs through longest."""
    r, j = a.obs.worst(np.asarray(x, float)[None, :], np.asarray(q, float)[None, :])
    return a.obs.name(j[0]) if j[0] >= 0 else "an obstacle"


def _flight_dir_at_end(a, t0, t1):
    """Unit direction of the last positive-length forage segment ending at time t1
    and starting no earlier than t0 (None if the flight has none)."""
    j = int(np.searchsorted(a.T, t1 + a.TT, "right")) - 2
    while j >= 0 and a.T[j] >= t0 - a.TT:
        if a.seglen[j] > 0 and not a.wrap[j] and a.segmode[j] == "forage" and abs(a.T[j + 1] - t1) <= a.TT:
            return (a.P[j + 1] - a.P[j]) / a.seglen[j]
        if a.seglen[j] > 0:
            return None
        j -= 1
    return None


def _check_obstacle_end(a, i, t1, where):
    """A flight with end `obstacle` (model 2a): obstacles exist, the arena is truncate
    or reflect; it ends on an obstacle surface (within OBS_TOL), cut short (executed <
    commanded). Truncate: it has a length (a direction ending the flight within 1e-9 m
    is drawn again), and its continuation (the next min(rest, 1 mm) along its last
    direction) runs into an obstacle: it was cut by the obstacle and not by something
    else. Reflect (wedged): the end touches at least two surfaces (obstacles or walls),
    since a searcher on one convex surface can always reflect away from it."""
    if a.obs is None:
        return      # reported as an unknown end by check_files
    a.count(3)
    if a.boundary not in ("truncate", "reflect"):
        a.bad("flights.csv", where, f"end=obstacle in a {a.boundary} arena (refused with obstacles)")
        return
    pe = a.path_at(t1)
    if pe is None:
        return
    on, wall = _contacts(a, pe)
    sdv = float(a.obs.min_sd(pe[None, :], 1.0)[0])
    if not len(on):
        a.bad("flights.csv", where, f"flight {i}: end=obstacle but it ends {_fmt(sdv) if np.isfinite(sdv) else '> 1'} m "
                                    f"from the nearest obstacle surface, at {_fmt(pe.tolist())}")
    rest = a.f_cmd[i] - a.f_exe[i]
    if rest <= REL * a.f_cmd[i] + ROUND * a.scale:
        a.bad("flights.csv", where, f"flight {i}: end=obstacle but executed_length {_fmt(a.f_exe[i])} = commanded "
                                    f"{_fmt(a.f_cmd[i])} (a completed flight)")
    if a.boundary == "truncate":
        if a.f_exe[i] < 0.5 * GRAZE:
            a.bad("flights.csv", where, f"flight {i}: end=obstacle with executed_length {_fmt(a.f_exe[i])} (truncate draws "
                                        f"again a direction that ends the flight within 1e-9 m)")
            return
        u = _flight_dir_at_end(a, a.f_t[i], t1)
        if u is not None and len(on) and rest > 0:
            cont = pe + min(rest, 1e-3) * u
            run = float(a.obs.maxrun(pe[None, :], cont[None, :])[0])
            if run <= VIS_SURE:
                a.bad("flights.csv", where, f"flight {i}: end=obstacle at {_fmt(pe.tolist())}, but its continuation along "
                                            f"{_fmt(u.tolist())} is not blocked (run {_fmt(run)} m): not cut by the obstacle")
    else:
        nsurf = len(on) + int(wall.sum())
        if len(on) and nsurf < 2:
            a.bad("flights.csv", where, f"flight {i}: end=obstacle (wedged) at {_fmt(pe.tolist())} on a single surface "
                                        f"({a.obs.name(on[0])}): one convex surface cannot wedge a reflecting searcher")


def check_flight_continuity(a):
    """Within one flight: truncate ends the flight at the wall (no forage continues from
    a wall vertex inside a flight); reflect mirrors the direction on the wall (the normal
    components flip, the others stay); periodic wraps keep the direction; elsewhere the
    direction does not change inside a flight. Obstacles: truncate never changes the
    direction at an obstacle surface inside a flight (the flight ends there); reflect,
    at a vertex on one obstacle face (not on an edge or corner, a second obstacle or a
    wall, where the normal is not unique: skipped), mirrors the direction on the outward
    normal, d' = d - 2 (d.n) n, when it heads into the obstacle."""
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
        tolu = REL + 4 * ROUND * a.scale / min(a.seglen[j1], a.seglen[j2])
        on = _contacts(a, v)[0] if a.obs is not None else ()
        if len(on):
            if a.boundary == "reflect" and (wall.any() or len(on) > 1):
                continue        # a corner of several surfaces: the normal is not unique
            n = a.obs.normal(v, int(on[0]), OBS_TOL) if a.boundary == "reflect" else None
            if a.boundary == "reflect" and n is None:
                continue        # an edge or a corner of the obstacle
            if n is not None and np.dot(u1, n) < 0:
                exp = u1 - 2 * np.dot(u1, n) * n
            if np.linalg.norm(u2 - exp) > tolu:
                nbad += 1
                if nbad <= 20:
                    if a.boundary == "truncate":
                        msg = (f"truncate: flight {f} changes direction at {a.obs.name(on[0])}'s surface at t = "
                               f"{_fmt(tj)} ({u1.tolist()} -> {u2.tolist()}): it should end there")
                    else:
                        msg = (f"flight {f}: direction {u2.tolist()} after the reflection on {a.obs.name(on[0])} at "
                               f"t = {_fmt(tj)} should be {exp.tolist()} (mirror on the normal {n.tolist()})")
                    a.bad("trajectory.csv", f"line {j2 + 3}", msg)
            continue
        if wall.any() and not wrapped:
            if a.boundary == "truncate":
                nbad += 1
                if nbad <= 20:
                    a.bad("trajectory.csv", f"line {j1 + 3}", f"truncate: flight {f} continues after reaching the wall at {v.tolist()}")
                continue
            if a.boundary == "reflect":
                exp[wall] = -exp[wall]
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
    first_detection_distance = path length then (obstacles: one of them in sight from
    there); first_collection_time/distance (when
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
    reg_times = sorted(a.e_t[k] for k in range(len(a.e_t)) if a.e_kind[k] in reg_kinds)
    if a.nolos:
        # line of sight off: rewards within r_d of the start are sensed at t = 0 (as in
        # open space) even when none has a free line and Mode B does not begin (levysim
        # then writes cluster_found at t = 0 and no mode_collect; the model's text names
        # only detections and look-agains: see the module notes)
        reg_times = [0.0] + reg_times
    reg_times = np.array(reg_times)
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
            elif a.obs is not None and a.los:
                near = members[dm <= a.rd + t_d]
                if not a.visible(a.e_p[k], near, sure=False).any():
                    a.bad("events.csv", f"line {k + 2}", f"cluster {i} found with its {len(near)} reward(s) within r_d "
                                                        f"all hidden by obstacles (line of sight)")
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


# ----------------------------------------------------------------------------- obstacle checks

def check_obstacle_world(a):
    """Obstacles (model 2a): the world is one levysim accepts with obstacles (not
    periodic, no obstacle wholly outside the arena, no lawnmower; collect: path is
    accepted, check_obstacle_pickups; this audit checks the idealized searcher's
    folders); the start and
    every reward (rewards.csv) lie outside every obstacle (closed sets: a point deeper
    inside than POS is reported; on a surface is within tolerance)."""
    if a.obs is None:
        return
    o = a.obs
    a.count(3)
    if a.periodic:
        a.bad("summary.json", "world", "obstacles in a periodic arena (refused by the model)")
    agent = (a.summary["world"].get("agent") or {}).get("type", "kinematic")
    if agent != "kinematic":
        a.bad("summary.json", "world.agent.type", f"{agent}: this audit checks the idealized searcher only")
    for key, val, refused in (("search.policy", a.policy, "lawnmower"),):
        a.count()
        if val == refused:
            a.bad("summary.json", f"world.{key}", f"{refused} with obstacles (refused by the model)")
    for j in np.nonzero(~o.inside_arena)[0][:20]:
        a.bad("summary.json", f"world.obstacles[{j}]", "lies wholly outside the arena (refused by the model)")
    s0 = float(o.min_sd(a.start[None, :], terrain=False)[0])
    if s0 < -a.POS:
        a.bad("summary.json", "world.start", f"start {a.start.tolist()} is {_fmt(-s0)} m inside an obstacle")
    a.count(a.N)
    sd = o.min_sd(a.Q, terrain=False)
    for r in np.nonzero(sd < -a.POS)[0][:20]:
        I, J, s = o.near(a.Q[r][None, :], 0.0, terrain=False)
        j = int(J[np.argmin(s)])
        a.bad("rewards.csv", f"line {r + 2}", f"reward {r} at {a.Q[r].tolist()} lies inside obstacle {j} "
                                             f"({_fmt(float(-sd[r]))} m deep)")
    te = o.terrain
    if te is None:
        return
    # Terrain: the last item of obstacles, its footprint meets the arena, not wholly
    # above the ceiling; the start and every reward above the ground (vertical depth,
    # the prism under it; at the footprint's edge its vertical side is surface: a point
    # is reported when surely deeper than the tolerance, Terrain.inside)
    a.count(4)
    nob = len(a.summary["world"]["obstacles"])
    if o.terrain_pos != [nob - 1]:
        a.bad("summary.json", f"world.obstacles[{o.terrain_pos[0]}]", f"terrain is not the last of the {nob} obstacles")
    if np.any(te.fp_hi <= a.lo[:2]) or np.any(te.fp_lo >= a.hi[:2]):
        a.bad("summary.json", "world.obstacles.terrain", f"footprint {te.fp_lo.tolist()}..{te.fp_hi.tolist()} misses the "
                                                        f"arena (refused by the model)")
    if float(te.H.min()) >= a.hi[2]:
        a.bad("summary.json", "world.obstacles.terrain", f"lies wholly above the ceiling z = {_fmt(float(a.hi[2]))} "
                                                        f"(refused by the model)")
    lb, dep, k = te.inside(a.start[None, :])
    if lb[0] > a.POS:
        a.bad("summary.json", "world.start", f"start {a.start.tolist()} is {_fmt(float(dep[0]))} m below the ground "
                                            f"({te.name(k[0])})")
    lb, dep, k = te.inside(a.Q)
    bad = np.nonzero(lb > a.POS)[0]
    for r in bad[:20]:
        a.bad("rewards.csv", f"line {r + 2}", f"reward {r} at {a.Q[r].tolist()} lies {_fmt(float(dep[r]))} m below the "
                                             f"ground ({te.name(k[r])})")
    if len(bad) > 20:
        a.bad("rewards.csv", "rewards", f"... {len(bad)} rewards below the ground in all")


def check_obstacle_segments(a):
    """Every trajectory segment (consecutive rows, both modes) is free: it runs through
    no obstacle for more than OBS_TOL (flights and approaches end at the hit; an
    approach is a line of sight)."""
    if a.obs is None or len(a.T) < 2:
        return
    j = np.nonzero(a.seglen > 0)[0]
    a.count(len(j))
    run, arg = a.obs.worst(a.P[j], a.P[j + 1])
    bad = np.nonzero(run > OBS_TOL)[0]
    for b in bad[:50]:
        k = j[b]
        a.bad("trajectory.csv", f"lines {k + 2}-{k + 3}",
              f"{a.segmode[k]} segment t = {_fmt(a.T[k])}..{_fmt(a.T[k + 1])} runs {_fmt(float(run[b]))} m through "
              f"{a.obs.name(arg[b])}")
    if len(bad) > 50:
        a.bad("trajectory.csv", "segments", f"... {len(bad)} segments run through obstacles in all")
    te = a.obs.terrain
    if te is not None:
        # every row on or above the ground (surely deeper than OBS_TOL: Terrain.inside)
        a.count(len(a.P))
        lb, dep, k = te.inside(a.P)
        badv = np.nonzero(lb > OBS_TOL)[0]
        for v in badv[:50]:
            a.bad("trajectory.csv", f"line {v + 2}", f"{a.mode[v]} vertex at t = {_fmt(a.T[v])}, {_fmt(a.P[v].tolist())}, "
                                                   f"lies {_fmt(float(dep[v]))} m below the ground ({te.name(k[v])})")
        if len(badv) > 50:
            a.bad("trajectory.csv", "vertices", f"... {len(badv)} vertices below the ground in all")


def _chord_geometry(a, g, R1):
    """Pieces g against every reward: each piece's length and duration, and per (piece,
    reward) the distance along the piece to the reward's foot, the squared distance of
    the reward from the piece's line and the half chord of its R1 ball (0 if missed)."""
    A, B = a.pA[g], a.pB[g]
    ell = np.sqrt(((B - A) ** 2).sum(1))
    u = (B - A) / ell[:, None]
    W = a.Q[None, :, :] - A[:, None, :]
    along = np.einsum("mnd,md->mn", W, u)
    h2 = np.einsum("mnd,mnd->mn", W, W) - along * along
    half = np.sqrt(np.maximum(R1 * R1 - h2, 0.0))
    return ell, along, h2, half, a.ptb[g] - a.pta[g]

def check_obstacle_sight(a):
    """THE KEY RULE with obstacles (line of sight replaces check_forage_no_missed_
    detection's passes). Along each Mode A piece, by brute force: every available
    reward whose r_d - tol ball the piece enters (the chord, from the piece start when
    it starts inside, NDF: from the reward's release) is tested for sight at points every
    h = min(0.05 m, r_d / 200) of the chord, at its exact entry point, at its end and
    1e-5 .. 1e-2 m before its end. A
    point at which the reward is surely visible (no run through an obstacle above
    VIS_SURE) is a moment the model detects it: it must not precede the detect event that
    ends this Mode A stretch (the first detect at or after the piece's end) by more than
    SIGHT_MARGIN m of flight, nor, without one, the end of the run. One-sided: a
    visible window shorter than h can be missed, never invented."""
    if a.obs is None or not a.los or a.N == 0 or len(a.pta) == 0:
        return
    t_d = a.tol(a.rd)
    R1 = a.rd - t_d
    h = min(0.05, a.rd / 200.0)
    det_t = np.array(sorted(a.e_t[k] for k in range(len(a.e_t)) if a.e_kind[k] == "detect"))
    mt = SIGHT_MARGIN / a.speed + a.TT
    fidx = np.nonzero(a.pforage & (a.ptb - a.pta > 2 * a.TT))[0]
    if not len(fidx):
        return
    # the time limit of each piece: the detect ending its stretch (or the run's end)
    nd = np.searchsorted(det_t, a.ptb[fidx] - a.TT, "left")
    t_lim = np.where(nd < len(det_t), det_t[np.minimum(nd, max(len(det_t) - 1, 0))] if len(det_t) else np.inf,
                     a.T_end) - mt
    # NDF: per reward, its visits (time, late release time) in time order
    rel = {}
    if a.ndf:
        for r, lst in a.visits.items():
            rel[r] = (np.array([v[1] for v in lst]), np.array([v[3] for v in lst]))
    m = max(1, CHUNK // max(a.N, 1))
    P_p, P_r, P_u0, P_u1 = [], [], [], []
    for c0 in range(0, len(fidx), m):
        g = fidx[c0:c0 + m]
        ell, along, h2, half, dur = _chord_geometry(a, g, R1)
        ulim = np.minimum(ell, (t_lim[c0:c0 + m] - a.pta[g]) / dur * ell)
        u0 = np.maximum(along - half, 0.0)
        u1 = np.minimum(along + half, ulim[:, None])
        ok = (h2 < R1 * R1) & (u1 >= u0)
        if not a.ndf:
            ok &= a.t_dead[None, :] > a.pta[g][:, None]
        ii, rr = np.nonzero(ok)
        a.count(ok.size)
        if not len(ii):
            continue
        uu0, uu1 = u0[ii, rr], u1[ii, rr]
        if a.ndf:
            keep = np.ones(len(ii), bool)
            for n_, (i, r) in enumerate(zip(ii, rr)):
                if r not in rel:
                    continue
                tv, rl = rel[r]
                k = int(np.searchsorted(tv, a.pta[g[i]], "right")) - 1
                if k < 0:
                    continue
                if rl[k] >= a.ptb[g[i]]:
                    keep[n_] = False
                elif rl[k] > a.pta[g[i]]:       # released on this piece: from then on
                    uu0[n_] = max(uu0[n_], (rl[k] - a.pta[g[i]]) / dur[i] * ell[i])
                    keep[n_] = uu0[n_] <= uu1[n_]
            ii, rr, uu0, uu1 = ii[keep], rr[keep], uu0[keep], uu1[keep]
        P_p.append(g[ii])
        P_r.append(rr)
        P_u0.append(uu0)
        P_u1.append(uu1)
    if not P_p:
        return
    pp, pr, pu0, pu1 = (np.concatenate(x) for x in (P_p, P_r, P_u0, P_u1))
    # samples: u0, the h-grid strictly inside (u0, u1), u1, and u1 - FINE (u1 is the
    # detection moment less SIGHT_MARGIN when the chord reaches it: a detection late by
    # less than h is caught there)
    FINE = np.array([1e-5, 1e-4, 1e-3, 1e-2])
    nin = np.maximum(np.ceil(pu1 / h) - np.floor(pu0 / h) - 1, 0).astype(int)
    ns = nin + 2 + len(FINE)
    first = np.full(len(pp), np.inf)          # first surely visible u per pair
    starts = np.concatenate([[0], np.cumsum(ns)])
    npairs = len(pp)
    a.count(int(starts[-1]))
    c0 = 0
    CH = 250_000
    while c0 < npairs:
        c1 = int(np.searchsorted(starts, starts[c0] + CH, "right")) - 1
        c1 = max(c1, c0 + 1)
        sl = slice(c0, c1)
        cnt = ns[sl]
        pid = np.repeat(np.arange(c0, c1), cnt)
        k = np.arange(len(pid)) - np.repeat(starts[c0:c1] - starts[c0], cnt)
        base = np.floor(pu0[pid] / h)
        kf = k - (cnt.repeat(cnt) - len(FINE))          # >= 0: a FINE sample
        us = np.where(k == 0, pu0[pid], (base + k) * h)
        us = np.where(kf == -1, pu1[pid], us)
        us = np.where(kf >= 0, pu1[pid] - FINE[np.clip(kf, 0, len(FINE) - 1)], us)
        us = np.minimum(np.maximum(us, pu0[pid]), pu1[pid])
        p = pp[pid]
        ell = np.sqrt(((a.pB[p] - a.pA[p]) ** 2).sum(1))
        X = a.pA[p] + (us / ell)[:, None] * (a.pB[p] - a.pA[p])
        run = a.obs.maxrun(X, a.Q[pr[pid]])
        vis = run <= VIS_SURE
        if vis.any():
            np.minimum.at(first, pid[vis], us[vis])
        c0 = c1
    bad = np.nonzero(np.isfinite(first))[0]
    if not len(bad):
        return
    # one report per piece: its earliest visible moment
    tb = a.pta[pp[bad]] + first[bad] / np.sqrt(((a.pB[pp[bad]] - a.pA[pp[bad]]) ** 2).sum(1)) * (a.ptb[pp[bad]] - a.pta[pp[bad]])
    order = np.lexsort((pr[bad], tb))
    seen = set()
    nrep = 0
    for o in order:
        b = bad[o]
        p, r = int(pp[b]), int(pr[b])
        if p in seen:
            continue
        seen.add(p)
        nrep += 1
        if nrep > 20:
            continue
        X = a.pA[p] + first[b] / np.linalg.norm(a.pB[p] - a.pA[p]) * (a.pB[p] - a.pA[p])
        d = float(np.linalg.norm(a.Q[r] - X))
        nd_ = int(np.searchsorted(det_t, a.ptb[p] - a.TT, "left"))
        nxt = (f"the stretch's detect is at t = {_fmt(float(det_t[nd_]))}" if nd_ < len(det_t)
               else "no detect follows")
        j = a.pseg[p]
        a.bad("trajectory.csv", f"lines {j + 2}-{j + 3}",
              f"Mode A: available reward {r} is within r_d ({_fmt(d)} m) and in sight at t = {_fmt(float(tb[o]))} "
              f"from {_fmt(X.tolist())} without a detection ({nxt})")
    if nrep > 20:
        a.bad("trajectory.csv", "Mode A", f"... {nrep} pieces in all miss a reward in sight")


def _pass_where(k):
    """Where a pass was recorded: the start, or its events.csv line."""
    return "at the start" if k < 0 else f"events.csv line {k + 2}"


def check_passed_by(a):
    """Line of sight off (model 2a, "Without line of sight"), by brute force on our own
    geometry (the passes are derived in Auditor._derive_passes):
    * A detect whose reward's straight line from the detection point is surely free
      (run <= VIS_SURE) starts Mode B with that reward as target: mode_collect, then
      the approach of it. One surely blocked (run > OBS_TOL) is passed by: after its
      mode_collect the next Mode B event is, at the detection's time and point (no
      movement), either the approach of another reward (within r_d, with a free line,
      not passed by: check_approach_targets) or mode_forage (with no such reward left:
      check_mode_forage); never the approach of the blocked reward.
    * A reward passed by (such a detection, or within r_d - tol with a surely blocked
      line at a Mode B look-again point: every approach that is not the first one after
      a detect of its target, every mode_forage, and the start when Mode B does not
      begin at t = 0) is neither detected nor approached before the path has first been
      farther than r_d + PASS_EPS (1e-9 (1 + r_d) m, the model's release radius) from
      it, less tol (its early release).
    * Every Mode A flight that begins after a pass-by detection begins at its point.
    * Registration: at every look (the start, every look-again) and every detect, each
      cluster with an available reward (alive, not hidden, not passed by) within r_d -
      tol has been found (cluster_found at or before that time)."""
    if not a.nolos:
        return
    E = len(a.e_t)
    ncl = len(a.summary["clusters"])
    if ncl:
        t_d = a.tol(a.rd)
        t_found = np.full(ncl, np.inf)
        for k in range(E):
            if a.e_kind[k] == "cluster_found" and 0 <= a.e_cl[k] < ncl:
                t_found[a.e_cl[k]] = min(t_found[a.e_cl[k]], a.e_t[k])
        pts = list(a.looks) + [(k, a.e_t[k], a.e_p[k]) for k in range(E) if a.e_kind[k] == "detect"]
        nrep = 0
        for (k, t, x) in pts:
            a.count()
            d = a.dist_to_rewards(x)
            near = np.nonzero((d < a.rd - t_d) & (a.r_cl >= 0))[0]
            near = near[t_found[a.r_cl[near]] > t + a.TT]
            if not len(near):
                continue
            if k >= 0:
                near = near[a.available_at_event(k, near)]
            # passes written before this look (those at it come after its registration)
            near = near[np.array([a.pass_state(r, t, ev=k) == "available" for r in near], bool)]
            for c in sorted(set(a.r_cl[near].tolist())):
                nrep += 1
                if nrep <= 20:
                    r = int(near[a.r_cl[near] == c][0])
                    a.bad("events.csv", f"line {k + 2}" if k >= 0 else "t = 0",
                          f"cluster {c} not registered at the {a.e_kind[k] if k >= 0 else 'start'} at t = {_fmt(t)} "
                          f"although its reward {r} is within r_d ({_fmt(float(d[r]))} m) (first cluster_found at "
                          f"t = {_fmt(float(t_found[c]))})")
        if nrep > 20:
            a.bad("events.csv", "cluster_found", f"... {nrep} unregistered clusters at looks in all")
    for k in a.pass_detects:
        r, t, x = a.e_rew[k], a.e_t[k], a.e_p[k]
        where = f"line {k + 2}"
        a.count(3)
        run = float(a.line_run(x[None, :], a.Q[r][None, :])[0])
        j = k + 1
        while j < E and a.e_kind[j] in ("cluster_found", "mode_collect"):
            j += 1
        nxt = a.e_kind[j] if j < E else None
        if run <= VIS_SURE:
            what = (f"{nxt}{f' of {a.e_rew[j]}' if a.e_rew[j] >= 0 else ''} at line {j + 2}" if j < E
                    else "none")
            a.bad("events.csv", where, f"detect of reward {r} at t = {_fmt(t)}: its straight line from {_fmt(x.tolist())} "
                                      f"is free, but Mode B does not approach it (next Mode B event: {what})")
        if not any(a.e_kind[i] == "mode_collect" for i in range(k + 1, j)):
            a.bad("events.csv", where, f"detect of reward {r} at t = {_fmt(t)} (passed by) is not followed by mode_collect")
        if run <= OBS_TOL or j >= E:
            continue
        if nxt == "end" and _closing_mode_forage(a, j - 1):
            continue
        moved = float(np.linalg.norm(a.mi(a.e_p[j] - x)))
        if nxt not in ("approach", "mode_forage"):
            a.bad("events.csv", f"line {j + 2}", f"after the detect of reward {r} (line {k + 2}), whose straight line is "
                                                f"blocked ({_fmt(run)} m through {_blocker(a, x, a.Q[r])}): {nxt} "
                                                f"(expected mode_collect, then an approach of another reward or "
                                                f"mode_forage)")
        elif abs(a.e_t[j] - t) > a.TT or moved > a.POS:
            a.bad("events.csv", f"line {j + 2}", f"after passing by reward {r} (detect at line {k + 2}, t = {_fmt(t)}): "
                                                f"{nxt} at t = {_fmt(a.e_t[j])}, {_fmt(moved)} m from the detection point "
                                                f"(Mode B looks again where the detection stopped the searcher)")
        if nxt == "mode_forage":
            a.count()
            tf = a.e_t[j]
            i = int(np.searchsorted(a.f_t, tf - a.TT, "left"))
            if i < len(a.f_t) and abs(a.f_t[i] - tf) <= a.TT:
                dd = float(np.linalg.norm(a.mi(a.f_p[i] - x)))
                if dd > a.POS:
                    a.bad("flights.csv", f"line {i + 2}", f"flight {i} after passing by reward {r} (events.csv line "
                                                         f"{k + 2}) starts {_fmt(dd)} m from the detection point")
    # Passed-by rewards are neither detected nor approached before their release.
    nrep = 0
    for k in range(E):
        if a.e_kind[k] not in ("detect", "approach") or a.e_rew[k] < 0:
            continue
        r = a.e_rew[k]
        a.count()
        p = a.pass_of(r, a.e_t[k], ev=k)
        if p is None:
            continue
        nrep += 1
        if nrep > 50:
            continue
        kp, tp, sure, re, rl, w = p
        d = float(np.linalg.norm(a.mi(a.Q[r] - a.e_p[k])))
        how = "detected" if kp in a.pass_detects and a.e_kind[kp] == "detect" and a.e_rew[kp] == r else "within r_d, blocked,"
        a.bad("events.csv", f"line {k + 2}",
              f"{a.e_kind[k]} of reward {r} at t = {_fmt(a.e_t[k])} ({_fmt(d)} m from it): it was passed by at t = "
              f"{_fmt(tp)} ({how} {_pass_where(kp)}) and the path has not yet been farther than r_d + "
              f"{_fmt(a.pass_eps)} m from it (first at t = {_fmt(re)})")
    if nrep > 50:
        a.bad("events.csv", "passed by", f"... {nrep} detects/approaches of passed-by rewards in all")


# ----------------------------------------------------------------------------- pick-ups among obstacles

PICK_FINE = np.array([1e-5, 1e-4, 1e-3, 1e-2])   # m of path before a chord's (clipped) end


def _free_samples(a, pidx, R1, tlim, h):
    """Brute force over pieces pidx (all modes) x rewards: the chord of each piece
    through each reward's R1 ball, clipped to the piece and to the reward's time limit
    tlim[r], sampled at its entry, every h m strictly inside, its end and PICK_FINE m
    before its end; at every sample the straight line to the reward is tested against
    every obstacle near it (Obstacles.maxrun, whatever line_of_sight says).
    Returns, per (piece, reward) pair whose chord is not empty, the piece, the reward
    and the first sampled u (m along the piece) with a surely free line (run <=
    VIS_SURE; inf if none), and the total number of samples."""
    m = max(1, CHUNK // max(a.N, 1))
    P_p, P_r, P_u0, P_u1 = [], [], [], []
    for c0 in range(0, len(pidx), m):
        g = pidx[c0:c0 + m]
        ell, along, h2, half, dur = _chord_geometry(a, g, R1)
        ulim = np.minimum(ell[:, None], (tlim[None, :] - a.pta[g][:, None]) / dur[:, None] * ell[:, None])
        u0 = np.maximum(along - half, 0.0)
        u1 = np.minimum(along + half, ulim)
        ok = (h2 < R1 * R1) & (u1 >= u0)
        a.count(ok.size)
        ii, rr = np.nonzero(ok)
        if len(ii):
            P_p.append(g[ii])
            P_r.append(rr)
            P_u0.append(u0[ii, rr])
            P_u1.append(u1[ii, rr])
    if not P_p:
        return np.zeros(0, int), np.zeros(0, int), np.zeros(0), 0
    pp, pr, pu0, pu1 = (np.concatenate(x) for x in (P_p, P_r, P_u0, P_u1))
    nin = np.maximum(np.ceil(pu1 / h) - np.floor(pu0 / h) - 1, 0).astype(int)
    ns = nin + 2 + len(PICK_FINE)
    first = np.full(len(pp), np.inf)
    starts = np.concatenate([[0], np.cumsum(ns)])
    nsamp = int(starts[-1])
    a.count(nsamp)
    c0, CH = 0, 250_000
    while c0 < len(pp):
        c1 = max(int(np.searchsorted(starts, starts[c0] + CH, "right")) - 1, c0 + 1)
        cnt = ns[c0:c1]
        pid = np.repeat(np.arange(c0, c1), cnt)
        k = np.arange(len(pid)) - np.repeat(starts[c0:c1] - starts[c0], cnt)
        kf = k - (cnt.repeat(cnt) - len(PICK_FINE))          # >= 0: a fine sample
        us = np.where(k == 0, pu0[pid], (np.floor(pu0[pid] / h) + k) * h)
        us = np.where(kf == -1, pu1[pid], us)
        us = np.where(kf >= 0, pu1[pid] - PICK_FINE[np.clip(kf, 0, len(PICK_FINE) - 1)], us)
        us = np.minimum(np.maximum(us, pu0[pid]), pu1[pid])
        p = pp[pid]
        ell = np.sqrt(((a.pB[p] - a.pA[p]) ** 2).sum(1))
        X = a.pA[p] + (us / ell)[:, None] * (a.pB[p] - a.pA[p])
        free = a.obs.maxrun(X, a.Q[pr[pid]]) <= VIS_SURE
        if free.any():
            np.minimum.at(first, pid[free], us[free])
        c0 = c1
    return pp, pr, first, nsamp


def check_obstacle_pickups(a):
    """collect: path among obstacles (model 2a, "Pick-ups on the way"; section 5), DF,
    both line-of-sight settings, by brute force over every trajectory piece (both
    modes), every reward and every obstacle near each line:
    * Every collect event's straight line from the searcher's position to its reward is
      free (runs through no obstacle for more than OBS_TOL), whatever line_of_sight
      says ("a robot cannot grab through a wall").
    * The collection is the first moment of the path at which the reward is alive,
      within c and its line free: each piece's chord through the reward's c - tol ball,
      up to the collection less SIGHT_MARGIN m of path (never collected: up to the
      run's end less it), is sampled at its entry, every h = min(0.05 m, c / 100)
      inside, at its end and 1e-5 .. 1e-2 m before its end; a sample whose line is
      surely free (run <= VIS_SURE) is a moment the model picks the reward up, so the
      collection came late (`picked up there first`) or never (`never collected`).
      The samples just before the collection catch one late by more than SIGHT_MARGIN
      (the model bisects the free moment to 1e-9 m); the collect's own line being
      free (above) catches one too early. One-sided: a free window shorter than h can
      be missed, never invented.
    * Cluster registration (model 10: "a reward hidden from every look can still be
      collected ... its cluster is then registered at that collection"): a
      cluster_found at no detect or look time (the start, approach, mode_forage,
      mode_collect) is at a collect of one of the cluster's own rewards, at its point;
      and at every look (the start, every approach but the first of its Mode B episode,
      every mode_forage) each cluster with an alive reward within r_d - tol, surely in
      sight (line of sight on; off: in range, not passed by), is registered by then, so
      a cluster first registered at a collection was hidden from every earlier look.
      (A collect of a reward whose cluster is not yet found: check_clusters.)
    Measurements are kept in a.pick_stats."""
    if a.obs is None or a.ndf or a.collect != "path":
        return
    E = len(a.e_t)
    t_c, t_d = a.tol(a.c), a.tol(a.rd)
    st = a.pick_stats = {"collects": 0, "inside_c": 0, "hidden_before": 0, "samples": 0,
                         "max_run_at_collect": 0.0, "min_run_before": np.inf, "registered_at_collect": 0}
    # --- every collect's line is free
    nrep = 0
    for k in a.take_events:
        r, x = a.e_rew[k], a.e_p[k]
        a.count()
        st["collects"] += 1
        run = float(a.line_run(x[None, :], a.Q[r][None, :])[0])
        st["max_run_at_collect"] = max(st["max_run_at_collect"], run)
        dq = float(np.linalg.norm(a.Q[r] - x))
        if dq < a.c - 1e-6:
            # picked up inside the ball (its line cleared there): the line 1e-6 m of
            # path earlier, blocked for the model, measured
            st["inside_c"] += 1
            y = a.path_at(a.e_t[k] - SIGHT_MARGIN / a.speed)
            if y is not None and np.linalg.norm(a.Q[r] - y) < a.c:
                st["min_run_before"] = min(st["min_run_before"], float(a.line_run(y[None, :], a.Q[r][None, :])[0]))
        if run > OBS_TOL:
            nrep += 1
            if nrep <= 20:
                a.bad("events.csv", f"line {k + 2}",
                      f"path: collect of reward {r} at t = {_fmt(a.e_t[k])} from {_fmt(x.tolist())} ({_fmt(dq)} m): "
                      f"the line to it runs {_fmt(run)} m through {_blocker(a, x, a.Q[r])} (a pick-up needs a "
                      f"free line)")
    if nrep > 20:
        a.bad("events.csv", "collect", f"... {nrep} collects through obstacles in all")
    # --- the first moment: no earlier sampled moment within c with a free line
    R1 = a.c - t_c
    if a.N and len(a.pta) and R1 > 0:
        mt = SIGHT_MARGIN / a.speed + a.TT
        tlim = np.where(np.isfinite(a.first_take_t), a.first_take_t, a.T_end) - mt
        plen = np.sqrt(((a.pB - a.pA) ** 2).sum(1))
        pidx = np.nonzero((a.ptb - a.pta > 2 * a.TT) & (plen > 0) & (a.pta < tlim.max()))[0]
        pp, pr, first, st["samples"] = _free_samples(a, pidx, R1, tlim, min(0.05, a.c / 100.0))
        st["hidden_before"] = int(len(np.unique(pr[np.isfinite(a.first_take_t[pr]) & ~np.isfinite(first)])))
        ok = np.nonzero(np.isfinite(first))[0]
        ell = np.sqrt(((a.pB[pp] - a.pA[pp]) ** 2).sum(1))
        tb = a.pta[pp] + first / np.where(ell > 0, ell, 1.0) * (a.ptb[pp] - a.pta[pp])
        best = {}
        for i in ok:
            r = int(pr[i])
            if r not in best or tb[i] < tb[best[r]]:
                best[r] = i
        nrep = 0
        for r in sorted(best, key=lambda r: tb[best[r]]):
            i = best[r]
            nrep += 1
            if nrep > 20:
                continue
            p = int(pp[i])
            X = a.pA[p] + first[i] / ell[i] * (a.pB[p] - a.pA[p])
            d = float(np.linalg.norm(a.Q[r] - X))
            j = a.pseg[p]
            on = f"trajectory.csv lines {j + 2}-{j + 3}, {a.segmode[j]}"
            if np.isfinite(a.first_take_t[r]):
                a.bad("events.csv", f"line {a.first_take_ev[r] + 2}",
                      f"path: reward {r} collected at t = {_fmt(float(a.first_take_t[r]))}, but at t = "
                      f"{_fmt(float(tb[i]))} ({on}) it is within c ({_fmt(d)} m) of {_fmt(X.tolist())} with a free "
                      f"line: picked up there first")
            else:
                a.bad("rewards.csv", f"line {r + 2}",
                      f"path: reward {r} within c ({_fmt(d)} m) of {_fmt(X.tolist())} with a free line at t = "
                      f"{_fmt(float(tb[i]))} ({on}) and never collected")
        if nrep > 20:
            a.bad("events.csv", "collect", f"... {nrep} rewards in all within c with a free line before their collection")
    # --- cluster registration
    ncl = len(a.summary["clusters"])
    if not ncl:
        return
    look_t = np.array([0.0] + [a.e_t[k] for k in range(E)
                               if a.e_kind[k] in ("detect", "approach", "mode_forage", "mode_collect")])
    t_found = np.full(ncl, np.inf)
    for k in range(E):
        c = a.e_cl[k]
        if a.e_kind[k] != "cluster_found" or not 0 <= c < ncl or a.e_t[k] >= t_found[c]:
            continue
        t_found[c] = tf = a.e_t[k]
        a.count()
        if np.min(np.abs(look_t - tf)) <= a.TT:
            continue
        own = [j for j in a.take_events if abs(a.e_t[j] - tf) <= a.TT and a.r_cl[a.e_rew[j]] == c
               and float(np.linalg.norm(a.e_p[j] - a.e_p[k])) <= a.POS]
        if own:
            st["registered_at_collect"] += 1
        else:
            others = [int(a.e_rew[j]) for j in a.take_events if abs(a.e_t[j] - tf) <= a.TT]
            a.bad("events.csv", f"line {k + 2}",
                  f"cluster {c} found at t = {_fmt(tf)} neither at a detection or look nor at a collection of one "
                  f"of its rewards (collects then: {others[:5]})")
    looks = [(-1, 0.0, a.P[0])]
    first_of_episode = True
    for k in range(E):
        kind = a.e_kind[k]
        if kind == "mode_collect":
            first_of_episode = True
        elif kind == "approach":
            if not first_of_episode:
                looks.append((k, a.e_t[k], a.e_p[k]))
            first_of_episode = False
        elif kind == "mode_forage" and not _closing_mode_forage(a, k):
            looks.append((k, a.e_t[k], a.e_p[k]))
    nrep = 0
    for (k, t, x) in looks:
        a.count()
        d = a.dist_to_rewards(x)
        near = np.nonzero((d < a.rd - t_d) & (a.r_cl >= 0))[0]
        near = near[t_found[a.r_cl[near]] > t + a.TT]
        near = near[a.first_take_ev[near] > k] if k >= 0 else near[a.first_take_t[near] > a.TT]
        if a.los and len(near):
            near = near[a.visible(x, near, sure=True)]
        if a.nolos and len(near):
            near = near[np.array([a.pass_state(r, t, ev=k if k >= 0 else None) == "available" for r in near], bool)]
        for c in sorted(set(a.r_cl[near].tolist())):
            nrep += 1
            if nrep <= 20:
                r = int(near[a.r_cl[near] == c][0])
                a.bad("events.csv", f"line {k + 2}" if k >= 0 else "t = 0",
                      f"cluster {c} not registered at the {a.e_kind[k] if k >= 0 else 'start'} at t = {_fmt(t)} "
                      f"although its reward {r} is within r_d ({_fmt(float(d[r]))} m){' in sight' if a.los else ''} "
                      f"(first cluster_found at t = {_fmt(float(t_found[c]))})")
    if nrep > 20:
        a.bad("events.csv", "cluster_found", f"... {nrep} unregistered clusters at looks in all")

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
    check_obstacle_world,
    check_obstacle_segments,
    check_obstacle_sight,
    check_passed_by,
    check_obstacle_pickups,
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
