"""The Python package against the CLI of the same build: same world and seed, same
results (summary fields, files byte for byte), DataFrame dtypes, errors, policies that
reproduce the built-in ones exactly, and interrupts."""

import json
import math
import os
import signal
import threading

import numpy as np
import pandas as pd
import pytest

import levysim

LOGS = ["trajectory", "flights", "events", "rewards"]


def without_timing(summary):
    # The timing fields: wall_time, and the quadrotor's real_time_factor (time / wall_time).
    s = dict(summary)
    s.pop("wall_time")
    s.pop("real_time_factor", None)
    return s


def test_version_is_the_clis(cli):
    assert cli("--version").stdout.strip() == f"levysim {levysim.build_version}"
    assert levysim.build_version.startswith(levysim.__version__ + " ")
    from importlib.metadata import version
    assert version("levysim") == levysim.__version__


def test_load_world_from_path_dict_and_overrides(worlds):
    w = levysim.load_world(worlds / "paper_two_clusters.yaml",
                           {"search.mu": 1.5, "rewards.clusters[1].count": 200})
    d = w.to_dict()
    assert d["search"]["mu"] == 1.5 and d["rewards"]["clusters"][1]["count"] == 200
    # to_dict round-trips: the dict loads to the same world.
    again = levysim.load_world(d)
    assert again.to_dict() == d
    assert (w.name, w.seed, w.dimensions) == ("paper_two_clusters", 1, 2)
    # numpy scalars and arrays are accepted as override values.
    w2 = levysim.load_world(worlds / "paper_two_clusters.yaml",
                            {"search.mu": np.float64(2.5), "start": np.array([0.0, 0.0])})
    assert w2.to_dict()["search"]["mu"] == 2.5 and w2.to_dict()["start"] == [0, 0]


def test_bad_input_raises_world_error_with_the_clis_message(cli, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nsearch:\n  mu: 0.5\n")
    with pytest.raises(levysim.WorldError) as e:
        levysim.load_world(bad)
    assert isinstance(e.value, ValueError)
    out = cli("validate", bad, check=False)
    assert out.returncode == 2
    assert str(e.value) == out.stderr.strip()
    with pytest.raises(levysim.WorldError, match="search.muu: unknown key; did you mean 'mu'"):
        levysim.load_world(bad, {"search.muu": 2})
    with pytest.raises(levysim.WorldError, match=r"<dict>:\d+:\d+: search.mu: must be in"):
        levysim.load_world({"search": {"mu": 7}})
    with pytest.raises(TypeError):
        levysim.load_world(42)


def test_override_values_keep_their_meaning(worlds):
    base = worlds / "viswanathan_destructive.yaml"
    plain = levysim.load_world(base).to_dict()
    # A nested dict sets only the keys it names; the rest of the section stays.
    nested = levysim.load_world(base, {"search": {"mu": 1.5}}).to_dict()
    expected = dict(plain["search"], mu=1.5)
    assert nested["search"] == expected
    with pytest.raises(ValueError, match="empty dict"):
        levysim.load_world(base, {"search": {}})
    # inf, booleans, strings and numpy values as YAML reads them.
    w = levysim.load_world(base, {"search.max_flight": math.inf, "search.policy": "ballistic"})
    assert w.to_dict()["search"]["policy"] == "ballistic"
    assert levysim.validate(w)["policy"] == "ballistic"
    w = levysim.load_world(base, {"search.max_flight": np.float64(500.0)})
    assert w.to_dict()["search"]["max_flight"] == 500.0
    # A dict world may hold inf too, and nested numpy values.
    d = levysim.load_world(base).to_dict()
    d["search"]["max_flight"] = math.inf
    d["start"] = np.array([1.0, 2.0])
    assert levysim.load_world(d).to_dict()["start"] == [1, 2]


def test_a_dict_world_sweeps_as_it_runs(worlds):
    d = levysim.load_world(worlds / "paper_single_cluster.yaml",
                           {"stop.max_flights": 200}).to_dict()
    w = levysim.load_world(d)
    d["search"]["mu"] = 2.9  # changing the dict afterwards changes nothing
    df = levysim.sweep(w, trials=3)
    for _, row in df.iterrows():
        r = levysim.run(w, seed=int(row["seed"]), logs="summary")
        assert r.summary["time"] == row["time"]
    assert w.to_dict()["search"]["mu"] != 2.9
    # Deriving a world from a World keeps its keys and adds the overrides.
    w2 = levysim.load_world(w, {"search.mu": 1.7})
    assert w2.to_dict()["search"]["mu"] == 1.7
    assert w2.to_dict()["stop"]["max_flights"] == 200


def test_validate_gives_the_derived_quantities(cli, worlds):
    v = levysim.validate(worlds / "paper_two_clusters.yaml")
    text = cli("validate", worlds / "paper_two_clusters.yaml").stdout
    assert f"lambda/r_d {v['lambda_over_rd']:.4g}" in text
    assert v["rewards"] == 1500 and len(v["clusters"]) == 2
    assert v["mean_flight"] > v["min_flight"]


@pytest.mark.parametrize("name,seed", [("paper_two_clusters", 3), ("viswanathan_nondestructive", 5),
                                       ("paper_four_clusters_3d", 2),
                                       ("quadrotor_two_clusters", 1), ("urban_blocks", 2)])
def test_run_equals_the_cli_byte_for_byte(cli, worlds, tmp_path, name, seed):
    sets = {"stop.max_time": 400.0} if name.startswith("quadrotor") else {"stop.max_flights": 400}
    w = levysim.load_world(worlds / f"{name}.yaml", sets)
    r = levysim.run(w, seed=seed)
    args = [f"--set={k}={v}" for k, v in sets.items()]
    cli("run", worlds / f"{name}.yaml", "--seed", seed, "--out", tmp_path / "cli", "-q", *args)
    r.save(tmp_path / "py")
    for log in LOGS:
        assert (tmp_path / "py" / f"{log}.csv").read_bytes() == \
            (tmp_path / "cli" / f"{log}.csv").read_bytes(), log
    if name == "urban_blocks":  # among obstacles: flights cut by buildings, in the category
        assert (r.flights["end"] == "obstacle").sum() > 10
        assert len(r.summary["world"]["obstacles"]) == 256
    on_disk = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert without_timing(r.summary) == without_timing(on_disk)
    assert r.summary == json.loads((tmp_path / "py" / "summary.json").read_text())
    # The DataFrames hold exactly what the files hold.
    for log in LOGS:
        frame = getattr(r, log)
        disk = pd.read_csv(tmp_path / "cli" / f"{log}.csv", keep_default_na=False,
                           na_values=[""], float_precision="round_trip")
        assert list(frame.columns) == list(disk.columns)
        for c in frame.columns:
            a, b = frame[c], disk[c]
            if isinstance(a.dtype, pd.CategoricalDtype):
                assert list(a.astype(str)) == list(b.astype(str)), (log, c)
            else:
                np.testing.assert_array_equal(a.astype("float64").to_numpy(),
                                              b.astype("float64").to_numpy(), err_msg=f"{log}.{c}")


def test_dataframe_dtypes(worlds):
    r = levysim.run(levysim.load_world(worlds / "paper_two_clusters.yaml",
                                       {"stop.max_flights": 100}))
    assert r.trajectory["mode"].dtype == pd.CategoricalDtype(["forage", "collect"])
    assert r.flights["index"].dtype == np.int64
    assert isinstance(r.flights["end"].dtype, pd.CategoricalDtype)
    assert r.events["reward"].dtype == pd.Int64Dtype()
    assert r.events["kind"].dtype.categories[0] == "detect"
    # The End event has no reward: NA, not a sentinel.
    assert r.events["reward"].isna().iloc[-1]
    assert r.rewards["cluster"].dtype == pd.Int64Dtype()
    # Rewards never collected: NaN.
    assert r.rewards["collected_time"].isna().sum() == \
        r.summary["rewards_total"] - r.summary["rewards_collected"]
    lean = levysim.run(levysim.load_world(worlds / "paper_two_clusters.yaml"), logs="summary")
    with pytest.raises(ValueError, match="summary logs only"):
        lean.trajectory


@pytest.mark.parametrize("name", ["paper_single_cluster", "quadrotor_two_clusters"])
def test_render_writes_the_clis_pngs(cli, worlds, tmp_path, name):
    w = levysim.load_world(worlds / f"{name}.yaml", {"stop.max_time": 600.0})
    r = levysim.run(w)
    r.save(tmp_path / "run")
    paths = r.render(tmp_path / "py", size=(640, 480), theme="dark", figsize="5x4in", dpi=150,
                     formats=("png", "svg"))
    cli("render", tmp_path / "run", "--out", tmp_path / "cli", "--size", "640x480",
        "--theme", "dark", "--figsize", "5x4in", "--dpi", "150", "--format", "png,svg")
    assert {"charts.png", "top.png", "charts.svg", "top.svg"} <= {os.path.basename(p) for p in paths}
    for p in paths:
        assert (tmp_path / "cli" / os.path.basename(p)).read_bytes() == open(p, "rb").read()
    with pytest.raises(ValueError, match="theme"):
        r.render(tmp_path / "x", theme="sepia")
    with pytest.raises(ValueError, match="figsize"):
        r.render(tmp_path / "x", figsize="3.5x2")
    with pytest.raises(ValueError, match="formats"):
        r.render(tmp_path / "x", formats=("gif",))
    # save() guards a folder that holds a run, as the CLI does.
    with pytest.raises(FileExistsError):
        r.save(tmp_path / "run")
    lean = levysim.run(w, logs="summary")
    lean.save(tmp_path / "run", force=True)
    assert not (tmp_path / "run" / "trajectory.csv").exists()
    with pytest.raises(ValueError, match="logs='full'"):
        lean.render(tmp_path / "lean_png")


def test_animate_writes_the_clis_video(cli, worlds, tmp_path):
    w = levysim.load_world(worlds / "paper_two_clusters.yaml", {"stop.max_time": 600.0})
    r = levysim.run(w)
    r.save(tmp_path / "run")
    got = r.animate(tmp_path / "py.mp4", duration=1, size=(320, 180))
    assert got["frames"] == 30 and got["duration"] == 1
    # Frame i shows t_end i / 29 and is shown at i / 30 s.
    t_end = float(r.trajectory["t"].iloc[-1])
    assert abs(got["speedup"] - t_end * 30 / 29) < 1e-9 * t_end
    cli("render", tmp_path / "run", "--animate", tmp_path / "cli.mp4", "--duration", "1",
        "--video-size", "320x180")
    assert (tmp_path / "py.mp4").read_bytes() == (tmp_path / "cli.mp4").read_bytes()
    # 15 frame periods of 40 s at 15 fps: 16 frames.
    assert r.animate(tmp_path / "a.gif", speedup=600)["frames"] == round(t_end * 15 / 600) + 1
    with pytest.raises(ValueError, match="orbit"):
        r.animate(tmp_path / "x.mp4", orbit=90)
    with pytest.raises(ValueError, match="neither"):
        r.animate(tmp_path / "x.avi")
    assert not (tmp_path / "x.mp4").exists() and not (tmp_path / "x.avi").exists()


def test_sweep_equals_trials_csv_and_rows_rerun(cli, worlds, tmp_path):
    path = worlds / "paper_single_cluster.yaml"
    df = levysim.sweep(path, grid={"search.mu": [1.5, 2.5]}, trials=4, out=tmp_path / "py")
    cli("sweep", path, "--grid", "search.mu=1.5,2.5", "--trials", 4, "--out", tmp_path / "cli",
        "-q", "--no-charts")
    assert (tmp_path / "py" / "trials.csv").read_bytes() == \
        (tmp_path / "cli" / "trials.csv").read_bytes()
    disk = pd.read_csv(tmp_path / "cli" / "trials.csv", float_precision="round_trip")
    assert list(df.columns) == list(disk.columns) and len(df) == 8
    assert df["seed"].dtype == np.uint64
    assert df["flights"].dtype == pd.Int64Dtype()
    np.testing.assert_array_equal(df["time"].to_numpy(), disk["time"].to_numpy())
    # Any row is one levysim.run away.
    row = df.iloc[5]
    again = levysim.run(levysim.load_world(path, {"search.mu": float(row["search.mu"])}),
                        seed=int(row["seed"]), logs="summary")
    assert again.summary["time"] == row["time"]
    # summarize gives summary.csv, number for number.
    summary = pd.read_csv(tmp_path / "cli" / "summary.csv", float_precision="round_trip")
    mine = levysim.summarize(df)
    assert list(mine.columns) == list(summary.columns)
    pd.testing.assert_frame_equal(mine.astype("float64"), summary.astype("float64"),
                                  check_exact=True)
    # Without out, the DataFrame is all that remains; the rows do not depend on threads.
    df1 = levysim.sweep(path, grid={"search.mu": [1.5, 2.5]}, trials=4, threads=1)
    pd.testing.assert_frame_equal(df1, df)
    with pytest.raises(levysim.WorldError, match="search.mu"):
        levysim.sweep(path, grid={"search.mu": [0.5]}, trials=1)
    with pytest.raises(ValueError, match="trials"):
        levysim.sweep(path, trials=0)
    # Grid values keep their meaning: words, booleans and integers; nothing YAML would
    # read as something else.
    df = levysim.sweep(path, grid={"search.policy": ["levy", "ballistic"],
                                   "stop.max_flights": [np.int64(50)]}, trials=1)
    assert list(df["search.policy"]) == ["levy", "ballistic"]
    for bad in (["null"], ["1:2"], ["a,b"], [[1, 2]], [math.inf]):
        with pytest.raises(ValueError, match="axis"):
            levysim.sweep(path, grid={"search.policy": bad}, trials=1)


def levy_like_builtin(world):
    """The built-in Lévy policy, written from docs/model.md: length by inverse transform,
    then a direction by rejection from the square (periodic arena: no redraw at walls)."""
    s = world.to_dict()["search"]
    mu, lmin, lmax = s["mu"], s["min_flight"], s["max_flight"]
    a = lmin ** (1 - mu)
    lmax = math.inf if lmax is None else lmax  # to_dict writes inf as null (JSON)
    b = 0.0 if math.isinf(lmax) else lmax ** (1 - mu)
    inv = 1.0 / (1.0 - mu)

    def policy(position, rng):
        x = a - rng.uniform() * (a - b)
        length = 1.0 / x if inv == -1.0 else x ** inv
        while True:
            u, v = 2.0 * rng.uniform() - 1.0, 2.0 * rng.uniform() - 1.0
            q = u * u + v * v
            if 1e-300 < q <= 1.0:
                k = 1.0 / math.sqrt(q)
                return np.array([u * k, v * k]), length

    return policy


@pytest.mark.parametrize("mu", [2.0, 1.6])
def test_a_python_policy_drawing_as_the_builtin_reproduces_its_run(worlds, mu):
    w = levysim.load_world(worlds / "viswanathan_nondestructive.yaml",
                           {"search.mu": mu, "stop.max_flights": 3000})
    builtin = levysim.run(w, seed=9)
    mine = levysim.run(w, seed=9, policy=levy_like_builtin(w))
    # The same run, except that it says who drew the flights (and fits no mu to them).
    assert mine.summary.pop("custom_policy").startswith("python: ")
    assert "mu_estimate" not in mine.summary["flight_lengths"]
    for s in (mine.summary, builtin.summary):
        s["flight_lengths"].pop("mu_estimate", None)
        s["flight_lengths"].pop("mu_standard_error", None)
    assert without_timing(mine.summary) == without_timing(builtin.summary)
    pd.testing.assert_frame_equal(mine.flights, builtin.flights)
    pd.testing.assert_frame_equal(mine.events, builtin.events)


def ballistic(position, rng):
    # The built-in ballistic policy's draws, in Python: a uniform direction by rejection.
    while True:
        u, v = 2.0 * rng.uniform() - 1.0, 2.0 * rng.uniform() - 1.0
        q = u * u + v * v
        if 1e-300 < q <= 1.0:
            k = 1.0 / math.sqrt(q)
            return np.array([u * k, v * k]), math.inf


def test_a_ballistic_python_policy_reproduces_the_builtin(worlds):
    w = levysim.load_world(worlds / "viswanathan_destructive.yaml",
                           {"search.policy": "ballistic", "stop.max_flights": 500})
    base = levysim.run(w, seed=4)

    mine = levysim.run(w, seed=4, policy=ballistic)
    assert mine.summary.pop("custom_policy") == "python: test_levysim.ballistic"
    assert without_timing(mine.summary) == without_timing(base.summary)
    pd.testing.assert_frame_equal(mine.trajectory, base.trajectory)


@pytest.mark.parametrize("sets", [
    {"team.size": 4, "team.spread": 30, "stop.max_flights": 200},
    # Quadrotors in one physics world, each member's moves on a stack of its own.
    {"agent.type": "quadrotor", "team.size": 2, "team.spread": 20, "stop.max_time": 30,
     "arena.boundary": "reflect",
     "arena.altitude": 2.0, "arena.ground_z": 0.0, "search.speed": 2.0},
])
def test_a_python_policy_flies_every_member_of_a_team(worlds, sets):
    w = levysim.load_world(worlds / "viswanathan_destructive.yaml",
                           dict(sets, **{"search.policy": "ballistic"}))
    base = levysim.run(w, seed=4)

    mine = levysim.run(w, seed=4, policy=ballistic)
    mine.summary.pop("custom_policy")
    assert without_timing(mine.summary) == without_timing(base.summary)
    pd.testing.assert_frame_equal(mine.trajectory, base.trajectory)
    assert sorted(mine.trajectory["agent"].unique()) == list(range(sets["team.size"]))


def test_a_bad_policy_is_an_error_not_a_result(worlds):
    w = levysim.load_world(worlds / "paper_two_clusters.yaml")
    with pytest.raises(ValueError, match="unit vector"):
        levysim.run(w, policy=lambda p, rng: (np.array([1.0, 1.0]), 5.0))
    with pytest.raises(ValueError, match="length must be > 0"):
        levysim.run(w, policy=lambda p, rng: (np.array([1.0, 0.0]), -1.0))
    with pytest.raises(ValueError, match="length must be > 0"):
        levysim.run(w, policy=lambda p, rng: (np.array([1.0, 0.0]), math.nan))

    def broken(p, rng):
        raise ZeroDivisionError("inside the policy")

    with pytest.raises(ZeroDivisionError, match="inside the policy"):
        levysim.run(w, policy=broken)
    for bad in (None, (1, 2, 3), ("east", 5.0), (np.array([1.0, 0.0]), "far"),
                (np.array([1.0, 0.0, 0.0]), 5.0)):
        with pytest.raises(ValueError, match="policy: "):
            levysim.run(w, policy=lambda p, rng, bad=bad: bad)
    kept = []
    levysim.run(levysim.load_world(w, {"stop.max_flights": 3}),
                policy=lambda p, rng: (kept.append(rng), (np.array([0.0, -1.0]), 3.0))[1])
    with pytest.raises(RuntimeError, match="inside the policy call"):
        kept[0].uniform()


def endless(worlds):
    # A ballistic searcher in an empty periodic arena: only an interrupt ends it.
    return levysim.load_world(worlds / "viswanathan_destructive.yaml",
                              {"search.policy": "ballistic", "rewards.poisson.density": 0,
                               "stop.max_time": 1e15, "stop.when": "max_time"})


def interrupt_soon():
    # SIGINT from another thread once the run is under way (no sleep in the test itself).
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    return timer


def test_ctrl_c_raises_keyboard_interrupt(worlds):
    w = endless(worlds)
    t = interrupt_soon()
    with pytest.raises(KeyboardInterrupt):
        levysim.run(w, logs="summary")
    t.join()


def test_ctrl_c_can_return_the_run_so_far(worlds):
    w = endless(worlds)
    t = interrupt_soon()
    r = levysim.run(w, logs="summary", interrupt="return")
    t.join()
    assert r.status == "interrupted"
    assert 0 < r.summary["time"] < 1e15


def test_ctrl_c_reaches_a_python_policy(worlds):
    w = endless(worlds)
    calls = []

    def slow(position, rng):  # stays in Python until something stops it
        calls.append(1)
        while True:
            sum(range(1000))

    t = interrupt_soon()
    with pytest.raises(KeyboardInterrupt):
        levysim.run(w, logs="summary", policy=slow, interrupt="return")
    t.join()
    assert calls == [1]


def test_seed_and_option_checks(worlds):
    w = levysim.load_world(worlds / "paper_two_clusters.yaml", {"stop.max_flights": 5})
    assert levysim.run(w, seed=2**64 - 1).summary["seed"] == 2**64 - 1
    with pytest.raises(ValueError, match="seed"):
        levysim.run(w, seed=-1)
    with pytest.raises(TypeError, match="seed"):
        levysim.run(w, seed=1.5)
    with pytest.raises(ValueError, match="logs"):
        levysim.run(w, logs="some")


def test_help_explains():
    for f in (levysim.run, levysim.load_world, levysim.sweep, levysim.summarize,
              levysim.validate):
        assert f.__doc__ and len(f.__doc__) > 100, f.__name__


def test_a_policy_keeps_one_python_thread_for_the_trial(worlds):
    # One thread state for all of a trial's policy calls: threading.local persists.
    local = threading.local()
    seen = []

    def counting(position, rng):
        local.n = getattr(local, "n", 0) + 1
        seen.append(local.n)
        return np.array([1.0, 0.0]), 1.0

    w = levysim.load_world(worlds / "viswanathan_destructive.yaml", {"stop.max_flights": 5})
    levysim.run(w, policy=counting, logs="summary")
    assert seen == [1, 2, 3, 4, 5]


def test_sweep_curves_are_the_clis(cli, worlds, tmp_path):
    w = levysim.load_world(worlds / "paper_two_clusters.yaml", {"stop.max_time": 1000.0})
    levysim.sweep(w, grid={"search.mu": [1.5, 2.5]}, trials=4, out=tmp_path / "py", curves=11)
    cli("sweep", worlds / "paper_two_clusters.yaml", "--set", "stop.max_time=1000", "--grid",
        "search.mu=1.5,2.5", "--trials", "4", "--curves", "11", "--out", tmp_path / "cli", "-q",
        "--no-charts")
    assert (tmp_path / "py" / "curves.csv").read_bytes() == (tmp_path / "cli" / "curves.csv").read_bytes()
    with pytest.raises(ValueError, match="out="):
        levysim.sweep(w, trials=2, curves=11)
    with pytest.raises(ValueError, match="curves"):
        levysim.sweep(w, trials=2, curves=1, out=tmp_path / "x")
    with pytest.raises(ValueError, match="needs curves"):
        levysim.sweep(w, trials=2, curves_until=100.0, out=tmp_path / "y")


def test_a_team_runs_from_python_with_its_members_in_the_logs(worlds):
    w = levysim.load_world(worlds / "team_two_clusters.yaml", {"stop.max_time": 500})
    run = levysim.run(w)
    team = run.summary["team"]
    assert team["size"] == 4
    assert sum(m["rewards_collected"] for m in team["members"]) == run.summary["rewards_collected"]
    assert sorted(run.trajectory["agent"].unique()) == [0, 1, 2, 3]
    # Each member's rows are in time order; every member ends at the team's time.
    for _, rows in run.trajectory.groupby("agent"):
        assert rows["t"].is_monotonic_increasing
        assert rows["t"].iloc[-1] == pytest.approx(run.summary["time"])
    collected = run.events[run.events["kind"] == "collect"]
    assert collected["reward"].is_unique
