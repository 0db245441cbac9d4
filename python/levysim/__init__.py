"""levysim from Python: memoryless Lévy-walk search for sparse clustered rewards.

The same simulator as the ``levysim`` command line, with results as dicts and pandas
DataFrames::

    import levysim
    world = levysim.load_world("worlds/paper_two_clusters.yaml", {"search.mu": 1.5})
    run = levysim.run(world, seed=3)
    run.summary["time"], run.trajectory.head()
    run.save("runs/x")        # the CLI's files, byte for byte
    run.render("renders/x")   # the CLI's PNGs
    df = levysim.sweep(world, grid={"search.mu": [1.5, 2.0, 2.5]}, trials=20)
    levysim.summarize(df)     # summary.csv's table

Bad input raises :class:`WorldError` (a ``ValueError``) with the CLI's message, naming the
file, line and key. The model is documented in docs/model.md of the source tree.
"""

from __future__ import annotations

import io as _io
import json as _json
import math as _math
import numbers as _numbers
import os as _os
import pathlib as _pathlib
import re as _re
import shutil as _shutil
import tempfile as _tempfile
from typing import Any, Callable, Mapping, Optional, Sequence, Union

import numpy as _np
import pandas as _pd

from . import _levysim as _c

__all__ = [
    "__version__",
    "build_version",
    "LogLimitError",
    "World",
    "WorldError",
    "Run",
    "Rng",
    "load_world",
    "validate",
    "run",
    "sweep",
    "summarize",
    "data_dir",
]

#: The release (PEP 440), as the package metadata has it.
__version__: str = _c.__version__.split(" ")[0]
#: What ``levysim --version`` prints for the same build: the release and ``git describe``.
build_version: str = _c.__version__

WorldError = _c.WorldError
WorldError.__doc__ = (
    "A world that cannot be loaded (a ValueError). str(e) is the CLI's message: one line "
    "per problem, FILE:LINE:COLUMN: KEY: message."
)
Rng = _c.Rng

_DATA = _pathlib.Path(__file__).resolve().parent / "data"
if (_DATA / "worlds").is_dir():
    # Vehicle presets by name (vehicle: crazyflie) come from the package's own copy.
    _c.set_data_dir(str(_DATA))


def data_dir() -> _pathlib.Path:
    """The folder holding the shipped worlds (``data_dir() / "worlds"``) and presets."""
    return _DATA


_UINT64_MAX = 2**64 - 1
_COUNTS = {"rewards_collected", "rewards_total", "visits", "flights"}

# The categories of the logs' text columns, from the C++ names, fixed so that dtypes do not
# depend on the run.
_MODES = list(_c.MODES)
_ENDS = list(_c.ENDS)
_KINDS = list(_c.KINDS)


class LogLimitError(RuntimeError):
    """A run whose full logs reached their row limit (20 million) and stopped there, as the
    CLI's exit 1: a partial result. ``e.run`` holds it; use ``logs="summary"`` for a run this
    long."""

    def __init__(self, message, run):
        super().__init__(message)
        self.run = run


# YAML's flow syntax for values (what the CLI's --set takes): inf and nan as YAML writes
# them, strings double-quoted (JSON's escapes are YAML's), numpy values as Python's.
_PLAIN_KEY = _re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def _yaml_key(k) -> str:
    if not isinstance(k, str) or not k:
        raise TypeError(f"world keys are non-empty strings, got {k!r}")
    return k if _PLAIN_KEY.match(k) else _json.dumps(k)


def _yaml_value(v) -> str:
    if isinstance(v, _np.ndarray):
        v = v.tolist()
    if isinstance(v, _np.generic):
        v = v.item()
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, _numbers.Integral):
        return str(int(v))
    if isinstance(v, _numbers.Real):
        v = float(v)
        if _math.isnan(v):
            return ".nan"
        if _math.isinf(v):
            return ".inf" if v > 0 else "-.inf"
        return repr(v)
    if isinstance(v, str):
        return _json.dumps(v)
    if isinstance(v, Mapping):
        return "{" + ", ".join(f"{_yaml_key(k)}: {_yaml_value(x)}" for k, x in v.items()) + "}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_yaml_value(x) for x in v) + "]"
    raise TypeError(f"{v!r}: a world value is a number, string, boolean, list or dict")


def _yaml_block(d: Mapping, indent: int = 0) -> list:
    lines = []
    for k, v in d.items():
        key = " " * indent + _yaml_key(k) + ":"
        if isinstance(v, Mapping) and v:
            lines.append(key)
            lines += _yaml_block(v, indent + 2)
        else:
            lines.append(f"{key} {_yaml_value(v)}")
    return lines


class World:
    """A validated world (load it with :func:`load_world`).

    Attributes ``name``, ``seed`` and ``dimensions``; :meth:`to_dict` gives every key, with
    defaults resolved, in the world file's layout (``load_world(w.to_dict())`` gives the
    same world back).
    """

    def __init__(self, cxx):
        self._w = cxx

    @property
    def name(self) -> str:
        return self._w.name

    @property
    def seed(self) -> int:
        return self._w.seed

    @property
    def dimensions(self) -> int:
        return self._w.dimensions

    def to_dict(self) -> dict:
        """Every key of the resolved world, as summary.json's ``world``."""
        return _json.loads(self._w.to_json())

    def __repr__(self) -> str:
        return f"<levysim.World {self.name!r}, {self.dimensions}D, seed {self.seed}>"


def _override_strings(overrides: Optional[Mapping[str, Any]], prefix: str = "") -> list:
    if overrides is None:
        return []
    if not isinstance(overrides, Mapping):
        raise TypeError("overrides: a dict of key paths, e.g. {'search.mu': 1.5}")
    out = []
    for key, value in overrides.items():
        if not isinstance(key, str) or not key:
            raise TypeError(f"overrides: keys are key paths such as 'search.mu', got {key!r}")
        path = prefix + key
        if isinstance(value, Mapping):
            # {"search": {"mu": 1.5}} sets search.mu only: a whole section given as a value
            # would silently put every other key of it back to its default.
            if not value:
                raise ValueError(f"overrides: {path}: an empty dict sets nothing")
            out += _override_strings(value, path + ".")
        else:
            out.append(f"{path}={_yaml_value(value)}")
    return out


def load_world(source: Union[str, _os.PathLike, Mapping[str, Any], World],
               overrides: Optional[Mapping[str, Any]] = None) -> World:
    """Loads and validates a world.

    ``source`` is a path to a world file (YAML), a dict with the same keys (a vehicle
    preset named there is looked for in :func:`data_dir`), or a :class:`World` (to derive
    one with other overrides). Values may be numbers (``math.inf`` too), strings,
    booleans, lists and numpy values. ``overrides`` maps key paths to
    values, as the CLI's ``--set``: ``{"search.mu": 1.5, "rewards.clusters[1].count": 200}``;
    a nested dict ``{"search": {"mu": 1.5}}`` sets ``search.mu`` alone (never the whole
    section).
    Raises :class:`WorldError` with the CLI's message on any invalid key or value.
    """
    sets = _override_strings(overrides)
    if isinstance(source, World):
        # Its resolved keys (JSON is YAML), with the new overrides on top.
        return World(_c.load_world_text(source._w.to_json(), f"<world {source.name}>", sets))
    if isinstance(source, (str, _os.PathLike)):
        return World(_c.load_world(_os.fspath(source), sets))
    if isinstance(source, Mapping):
        # As a YAML file: error messages give the line of the offending key in this text.
        text = "\n".join(_yaml_block(source)) + "\n"
        return World(_c.load_world_text(text, "<dict>", sets))
    raise TypeError(f"load_world: a path or a dict, got {type(source).__name__}")


def _world(world) -> World:
    return world if isinstance(world, World) else load_world(world)


def validate(world) -> dict:
    """The world's derived quantities, as ``levysim validate`` prints them: arena measure,
    reward counts and cluster densities, mean density, the mean free path lambda and
    lambda/r_d, the Lévy law's mean flight, and the search and stop settings."""
    return _c.validate(_world(world)._w)


def _read_csv(text: bytes, dtypes: dict, categories: dict) -> _pd.DataFrame:
    # round_trip: pandas' default float parser is not correctly rounded; levysim writes
    # each double as the shortest text that reads back to it, so this gives it exactly.
    df = _pd.read_csv(_io.BytesIO(text), dtype=dtypes, keep_default_na=False,
                      na_values={k: [""] for k in dtypes if dtypes[k] in ("Int64", "float64")},
                      float_precision="round_trip")
    for col, cats in categories.items():
        unknown = set(df[col].unique()) - set(cats)
        if unknown:  # never silently NaN
            raise RuntimeError(f"{col}: unexpected values {sorted(unknown)}")
        df[col] = _pd.Categorical(df[col], categories=cats)
    return df


class Run:
    """One finished trial (from :func:`run`).

    ``summary`` is summary.json's content as a dict; ``status`` its status. With
    ``logs="full"``, ``trajectory``, ``flights``, ``events`` and ``rewards`` are DataFrames
    with the CSV files' columns: integers as integers, missing values as NA, ``mode``,
    ``end`` and ``kind`` as categoricals. :meth:`save` writes the CLI's run folder and
    :meth:`render` its PNGs.
    """

    def __init__(self, cxx, world: World):
        self._r = cxx
        self.world = world
        self._summary = None
        self._frames = {}

    @property
    def summary(self) -> dict:
        if self._summary is None:
            self._summary = _json.loads(self._r.summary_json)
        return self._summary

    @property
    def status(self) -> str:
        return self._r.status

    def _frame(self, log: str) -> _pd.DataFrame:
        if log not in self._frames:
            text = self._r.log_csv(log)
            header = text.split(b"\n", 1)[0].decode().split(",")
            if log == "trajectory":
                dtypes = {c: "float64" for c in header if c != "mode"}
                dtypes["mode"] = "str"
                cats = {"mode": _MODES}
            elif log == "flights":
                dtypes = {c: "float64" for c in header if c not in ("index", "end")}
                dtypes.update({"index": "int64", "end": "str"})
                cats = {"end": _ENDS}
            elif log == "events":
                dtypes = {"t": "float64", "kind": "str", "reward": "Int64", "cluster": "Int64",
                          "x": "float64", "y": "float64", "z": "float64"}
                cats = {"kind": _KINDS}
            else:
                dtypes = {"index": "int64", "cluster": "Int64", "x": "float64", "y": "float64",
                          "z": "float64", "collected_time": "float64"}
                cats = {}
            self._frames[log] = _read_csv(text, dtypes, cats)
        return self._frames[log]

    @property
    def trajectory(self) -> _pd.DataFrame:
        """trajectory.csv: t, x, y, z, mode (and the quadrotor's vehicle columns), agent."""
        return self._frame("trajectory")

    @property
    def flights(self) -> _pd.DataFrame:
        """flights.csv: one row per Mode A flight."""
        return self._frame("flights")

    @property
    def events(self) -> _pd.DataFrame:
        """events.csv: detections, approaches, collections, cluster arrivals."""
        return self._frame("events")

    @property
    def rewards(self) -> _pd.DataFrame:
        """rewards.csv: every reward's position, cluster and first collection time."""
        return self._frame("rewards")

    def save(self, directory: Union[str, _os.PathLike], force: bool = False) -> _pathlib.Path:
        """Writes the run folder the CLI writes (summary.json, and with full logs the four
        CSV files), byte for byte, each file atomically. Returns the folder.

        A folder that already holds a run is refused (``FileExistsError``) unless ``force``,
        which first removes the old run's files, as ``levysim run --force`` does."""
        directory = _pathlib.Path(directory)
        if (directory / "summary.json").exists():
            if not force:
                raise FileExistsError(f"{directory} already holds a run; pass force=True to "
                                      "overwrite it")
            for f in ("summary.json", "trajectory.csv", "flights.csv", "events.csv",
                      "rewards.csv", "run.log"):
                (directory / f).unlink(missing_ok=True)
        self._r.save(str(directory))
        return directory

    def render(self, directory: Union[str, _os.PathLike], *, size: tuple = (1600, 1200),
               theme: str = "light", color_by: str = "mode", view3d: bool = False,
               antialias: bool = True, camera: Optional[Sequence[float]] = None,
               figsize: str = "7x5.25in", dpi: float = 300, formats: Sequence[str] = ("png",),
               title: bool = True) -> list:
        """Renders the run as ``levysim render`` does (top and charts, and view3d.png for 3D
        worlds or with ``view3d``) into ``directory``; returns the paths written.

        The top view and the charts are figures: ``figsize`` ("7x5.25in", "89x66mm"),
        ``dpi`` for their PNG, ``formats`` any of png, svg, pdf, ``title`` False for none.
        ``size`` is the 3D view's (width, height) in pixels, ``theme`` light or dark (every
        picture), ``color_by`` mode or time, ``camera`` (azimuth, elevation[, distance]) in
        degrees and m.
        """
        o = _c.RenderOptions()
        o.width, o.height = int(size[0]), int(size[1])
        o.figsize, o.dpi, o.formats, o.title = figsize, float(dpi), list(formats), bool(title)
        o.theme, o.color_by, o.view3d, o.antialias = theme, color_by, bool(view3d), bool(antialias)
        if camera is not None:
            o.camera = [float(c) for c in camera]
        if not self._r.full_logs:
            raise ValueError("render needs logs='full' (it draws the logs)")
        # Drawn from the saved files, as `levysim render` draws them (the quadrotor's vehicle
        # columns are rounded in the CSV), so the PNGs are the CLI's byte for byte.
        with _tempfile.TemporaryDirectory(prefix="levysim_render_") as tmp:
            self._r.save(tmp)
            return _c.render_folder(tmp, _os.fspath(directory), o)

    def animate(self, path: Union[str, _os.PathLike], *, duration: float = 20,
                speedup: Optional[float] = None, fps: Optional[float] = None,
                size: Optional[tuple] = None, view: str = "top", orbit: float = 0,
                theme: str = "light", color_by: str = "mode",
                camera: Optional[Sequence[float]] = None) -> dict:
        """Writes the search in motion to ``path`` (.mp4, H.264; or .gif), as ``levysim
        render --animate`` does; returns ``{"frames", "duration", "speedup", "encoder"}``.

        ``duration`` s of video, or ``speedup`` simulated s per s of video instead; ``fps``
        (default 30 for MP4, 15 for GIF, at most 50 for GIF); ``size`` (width, height) px
        (default (1920, 1080) for MP4, (800, 450) for GIF; even for MP4); ``view`` "top"
        or "3d"; ``orbit`` degrees the 3D camera turns over the video.
        """
        if fps is not None and not fps > 0:
            raise ValueError(f"fps: must be > 0, got {fps!r}")
        if size is not None and not (len(size) == 2 and size[0] > 0 and size[1] > 0):
            raise ValueError(f"size: (width, height) in px, got {size!r}")
        w, h = size if size is not None else (0, 0)  # 0: the format's defaults, as the CLI's
        if view not in ("top", "3d"):
            raise ValueError(f"view: must be top or 3d, got {view!r}")
        if orbit and view != "3d":
            raise ValueError("orbit turns the 3D camera: pass view='3d'")
        if speedup is not None and not speedup > 0:
            raise ValueError(f"speedup: must be > 0, got {speedup!r}")
        if not duration > 0:
            raise ValueError(f"duration: must be > 0, got {duration!r}")
        if not self._r.full_logs:
            raise ValueError("animate needs logs='full' (it draws the logs)")
        o = _c.RenderOptions()
        o.theme, o.color_by = theme, color_by
        if camera is not None:
            o.camera = [float(c) for c in camera]
        with _tempfile.TemporaryDirectory(prefix="levysim_animate_") as tmp:
            self._r.save(tmp)
            frames, dur, sp, enc = _c.animate_folder(
                tmp, o, _os.fspath(path), float(duration), float(speedup or 0), float(fps or 0), int(w),
                int(h), view == "3d", float(orbit))
        return {"frames": frames, "duration": dur, "speedup": sp, "encoder": enc}

    def __repr__(self) -> str:
        s = self.summary
        return (f"<levysim.Run {self.world.name!r} seed {s['seed']}: {s['status']}, "
                f"{s['rewards_collected']}/{s['rewards_total']} rewards, t = {s['time']:.1f} s>")


def _seed(seed, default: int) -> int:
    if seed is None:
        return default
    if isinstance(seed, bool) or not isinstance(seed, (int, _np.integer)):
        raise TypeError(f"seed: a whole number from 0 to {_UINT64_MAX}, got {seed!r}")
    seed = int(seed)
    if not 0 <= seed <= _UINT64_MAX:
        raise ValueError(f"seed {seed}: must be a whole number from 0 to {_UINT64_MAX}")
    return seed


def run(world, seed: Optional[int] = None, logs: str = "full",
        policy: Optional[Callable] = None, interrupt: str = "raise") -> Run:
    """Runs one trial and returns a :class:`Run`.

    ``world`` is a :class:`World` (or anything :func:`load_world` takes); ``seed`` defaults
    to the world's. ``logs="full"`` keeps the trajectory, flights, events and rewards;
    ``"summary"`` only the summary (for long runs).

    A run whose full logs reach their 20-million-row limit raises :class:`LogLimitError`
    (the CLI's exit 1), with the partial run in ``e.run``.

    ``policy``: a custom Mode A policy ``f(position, rng) -> (direction, length)``, called
    before each flight with the searcher's position (a numpy array of ``dimensions``
    numbers, m) and the trial's own seeded stream ``rng`` (``rng.uniform()``,
    ``rng.normal()``, ``rng.exponential(mean)``; Mode B's picks draw from the same stream),
    so a Python policy is as reproducible as a built-in one. It returns a unit direction
    (an array of ``dimensions`` numbers) and a length in m (> 0, or ``math.inf``);
    anything else raises ``ValueError``. Detection, Mode B, walls, metrics and logs stay
    levysim's; the world's ``search.policy`` is ignored. In a team it flies every member:
    each call gets that member's position and that member's own stream, so the built-in
    policies and their Python copies give the same team runs.

    summary.json then names it in ``custom_policy`` and omits the Lévy ``mu_estimate``.

    The trial runs with the GIL released. Ctrl-C stops it within moments: with
    ``interrupt="raise"`` (the default) ``KeyboardInterrupt`` propagates; with
    ``interrupt="return"`` the run flown so far is returned with status ``interrupted``
    (but a Ctrl-C that lands inside a Python policy's own code raises: the flight it was
    drawing does not exist).
    """
    w = _world(world)
    if logs not in ("full", "summary"):
        raise ValueError(f"logs: must be 'full' or 'summary', got {logs!r}")
    if interrupt not in ("raise", "return"):
        raise ValueError(f"interrupt: must be 'raise' or 'return', got {interrupt!r}")
    if policy is not None and not callable(policy):
        raise TypeError("policy: a function f(position, rng) -> (direction, length)")
    name = ""
    if policy is not None:
        name = "python: " + getattr(policy, "__module__", "?") + "." + \
            getattr(policy, "__qualname__", type(policy).__qualname__)
    r = Run(_c.run(w._w, _seed(seed, w.seed), logs == "full", policy, name, interrupt), w)
    if r.status == "log_limit":
        raise LogLimitError(f"run: the full logs reached their row limit at t = "
                            f"{r.summary['time']:.1f} s and the run stopped there (status "
                            "log_limit); use logs='summary' for a run this long", r)
    return r


def _axis(key: str, values) -> str:
    if isinstance(values, (str, bytes)) or not isinstance(values, (Sequence, _np.ndarray)):
        raise TypeError(f"grid[{key!r}]: a list of values, got {values!r}")
    if len(values) == 0:
        raise ValueError(f"grid[{key!r}]: needs at least one value")
    texts = []
    for v in values:
        if isinstance(v, _np.generic):
            v = v.item()
        if isinstance(v, bool):
            texts.append("true" if v else "false")
        elif isinstance(v, _numbers.Integral):
            texts.append(str(int(v)))
        elif isinstance(v, _numbers.Real) and _math.isfinite(v):
            texts.append(repr(float(v)))
        elif isinstance(v, str) and _re.fullmatch(r"[A-Za-z_][A-Za-z0-9_\-]*", v) and \
                v.lower() not in ("null", "true", "false", "yes", "no", "on", "off", "inf",
                                  "nan"):
            texts.append(v)  # a word: the same text in YAML and in trials.csv
        else:
            raise ValueError(f"grid[{key!r}]: {v!r}: an axis takes numbers, booleans or plain "
                             "words (a name such as 'ballistic'; lists, ':' and ',' are not "
                             "axis values)")
    return f"{key}={','.join(texts)}"


def sweep(world, grid: Optional[Mapping[str, Sequence]] = None, trials: int = 10,
          threads: int = 0, out: Optional[Union[str, _os.PathLike]] = None,
          resume: bool = False, force: bool = False, curves: Optional[int] = None,
          curves_until: Optional[float] = None) -> _pd.DataFrame:
    """Runs ``trials`` trials at every point of ``grid`` (the product of its axes, the first
    slowest) and returns trials.csv as a DataFrame: ``point``, ``trial``, ``seed`` (uint64;
    ``run(world with the point's values, seed=row.seed)`` gives the row again), the axis
    values, ``status`` and the metrics.

    ``grid`` maps key paths to value lists, as ``--grid``: ``{"search.mu": [1.5, 2.0]}``.
    ``threads=0`` uses every core; the rows do not depend on it. With ``out`` the sweep's
    folder (sweep.db, trials.csv, summary.csv) stays there and ``resume=True`` continues
    it; without, it lives in a temporary folder removed afterwards. Ctrl-C raises
    ``KeyboardInterrupt`` (with ``out``, the finished trials are kept for ``resume``).

    ``curves=N`` keeps each trial's rewards collected at N times from 0 to
    ``curves_until`` s (default: the grid's largest stop.max_time), as ``--curves``: it
    needs ``out``, where curves.csv is written (read it with pandas; ``levysim chart``
    draws the ensemble figures from the folder).
    """
    w = _world(world)
    if isinstance(trials, bool) or not isinstance(trials, _numbers.Integral) or trials < 1:
        raise ValueError(f"trials: a whole number >= 1, got {trials!r}")
    if isinstance(threads, bool) or not isinstance(threads, _numbers.Integral) or threads < 0:
        raise ValueError(f"threads: a whole number >= 0 (0: every core), got {threads!r}")
    axes = [_axis(k, v) for k, v in (grid or {}).items()]
    if curves is not None:
        if isinstance(curves, bool) or not isinstance(curves, _numbers.Integral) or not 2 <= curves <= 1000:
            raise ValueError(f"curves: a whole number from 2 to 1000, got {curves!r}")
        if out is None:
            raise ValueError("curves: pass out= (curves.csv is written into the sweep's folder)")
    if curves_until is not None:
        if curves is None:
            raise ValueError("curves_until is the curves' end: it needs curves=N")
        if not (isinstance(curves_until, _numbers.Real) and 0 < curves_until < _math.inf):
            raise ValueError(f"curves_until: a time > 0 s, got {curves_until!r}")
    with _tempfile.TemporaryDirectory(prefix="levysim_sweep_") as tmp:
        # The world as it was loaded (resolved, every key, presets included), never the
        # file or dict again: both may have changed since, and the sweep must be the run's.
        path = _os.path.join(tmp, "world.yaml")
        with open(path, "w") as f:
            f.write(w._w.to_json())
        folder = _os.fspath(out) if out is not None else _os.path.join(tmp, "sweep")
        _c.sweep(path, [], axes, int(trials), int(threads), folder, bool(resume), bool(force),
                 int(curves or 0), float(curves_until or 0))
        return _read_trials(_os.path.join(folder, "trials.csv"))


def _read_trials(path: str) -> _pd.DataFrame:
    with open(path, "rb") as f:
        header = f.readline().decode().rstrip("\n").split(",")
    status = header.index("status")
    dtypes = {"point": "int64", "trial": "int64", "seed": "uint64", "status": "str"}
    for c in header[status + 1:]:
        # Counts as integers (NA where a trial failed before counting); the rest as floats.
        dtypes[c] = "Int64" if c in _COUNTS else "float64"
    df = _pd.read_csv(path, dtype=dtypes, keep_default_na=False,
                      na_values={c: [""] for c in header[status + 1:]},
                      float_precision="round_trip")
    df["status"] = _pd.Categorical(df["status"], categories=list(_c.STATUSES))
    df.attrs["axes"] = header[3:status]
    return df


def summarize(trials: _pd.DataFrame) -> _pd.DataFrame:
    """summary.csv's table from a :func:`sweep` DataFrame: per grid point, ``n``, each
    metric's mean, sample standard deviation and 95% interval half-width (Student's t,
    over the trials where it is defined), and the count of each status."""
    cols = list(trials.columns)
    status = cols.index("status")
    axes = cols[3:status]
    rows = []
    for point, g in trials.groupby("point", sort=True):
        row = {"point": point}
        for a in axes:
            row[a] = g[a].iloc[0]
        row["n"] = len(g)
        for m in _c.METRICS:
            x = g[m].astype("float64").to_numpy()
            mean, sd, ci, _ = _c.describe([v for v in x if _math.isfinite(v)])
            row[f"{m}_mean"], row[f"{m}_sd"], row[f"{m}_ci95"] = mean, sd, ci
        for s in _c.STATUSES:
            row[f"n_{s}"] = int((g["status"] == s).sum())
        rows.append(row)
    return _pd.DataFrame(rows)
