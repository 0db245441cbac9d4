"""The seed paper's figures from Python: the trajectory of one search of the two-cluster
world, rewards collected over time and distance travelled over time, each with the first
arrival at every cluster marked.

    python examples/python/paper_figures.py [OUT_DIR]
"""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")  # headless
import matplotlib.pyplot as plt

import levysim

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "figures")
out.mkdir(parents=True, exist_ok=True)
world = levysim.load_world(levysim.data_dir() / "worlds" / "paper_two_clusters.yaml")
run = levysim.run(world, seed=1)
traj, events, rewards = run.trajectory, run.events, run.rewards
arrivals = events[events["kind"] == "cluster_found"]

fig, ax = plt.subplots(figsize=(3.5, 3.5))
for mode, colour in (("forage", "#0072B2"), ("collect", "#D55E00")):
    seg = traj["mode"] == mode
    ax.plot(traj["x"].where(seg), traj["y"].where(seg), lw=0.4, color=colour, label=mode)
ax.scatter(rewards["x"], rewards["y"], s=0.5, color="0.5", label="rewards")
ax.set_aspect("equal")
ax.set_xlabel("x (m)")
ax.set_ylabel("y (m)")
ax.legend(fontsize=6, loc="lower right")
fig.tight_layout()
fig.savefig(out / "trajectory.png", dpi=200)

# Rewards collected and distance travelled over time, from the events and the trajectory.
collected = events[events["kind"] == "collect"].reset_index(drop=True)
dist = (traj[["x", "y"]].diff().pow(2).sum(axis=1) ** 0.5).cumsum()
fig, (a1, a2) = plt.subplots(2, 1, figsize=(3.5, 4.0), sharex=True)
a1.step(collected["t"], collected.index + 1, where="post", color="#009E73")
a1.set_ylabel("rewards collected")
a2.plot(traj["t"], dist, color="#0072B2")
a2.set_ylabel("distance (m)")
a2.set_xlabel("time (s)")
for _, e in arrivals.iterrows():
    for a in (a1, a2):
        a.axvline(e["t"], color="0.4", lw=0.6, ls="--")
    a1.annotate(f"cluster {int(e['cluster'])}", (e["t"], 0), rotation=90, fontsize=6,
                xytext=(2, 4), textcoords="offset points")
fig.tight_layout()
fig.savefig(out / "rewards_and_distance.png", dpi=200)
print(f"{run!r}\nwrote {out}/trajectory.png and {out}/rewards_and_distance.png")
