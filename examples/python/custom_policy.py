"""A custom Mode A policy: a Lévy walk whose exponent changes after each detection (more
local, mu = 2.8, for the next five flights after finding something; mu = 1.6 otherwise).
Detection, Mode B, walls and metrics stay levysim's; the policy draws from the trial's own
seeded stream, so the run is reproducible.

    python examples/python/custom_policy.py [OUT_DIR]
"""

import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import levysim


def truncated_power_law(u, mu, l_min, l_max):
    a, b = l_min ** (1 - mu), l_max ** (1 - mu)
    return (a - u * (a - b)) ** (1 / (1 - mu))


class AdaptiveLevy:
    def __init__(self, l_min=1.0, l_max=1000.0):
        self.l_min, self.l_max = l_min, l_max
        self.last, self.local = None, 0

    def __call__(self, position, rng):
        # A flight that did not start where the last one was planned to end was cut by a
        # detection (and Mode B moved the searcher), or turned by a wall: search locally
        # for a while.
        if self.last is not None and np.linalg.norm(position - self.last) > 1e-6:
            self.local = 5
        mu = 2.8 if self.local > 0 else 1.6
        self.local = max(0, self.local - 1)
        length = truncated_power_law(rng.uniform(), mu, self.l_min, self.l_max)
        angle = 2 * math.pi * rng.uniform()
        d = np.array([math.cos(angle), math.sin(angle)])
        self.last = position + length * d
        return d, length


out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "figures")
out.mkdir(parents=True, exist_ok=True)
world = levysim.load_world(levysim.data_dir() / "worlds" / "paper_two_clusters.yaml",
                           {"arena.boundary": "reflect"})
runs = {"built-in Lévy, mu = 2": levysim.run(world, seed=4),
        "adaptive Lévy (Python)": levysim.run(world, seed=4, policy=AdaptiveLevy())}
fig, ax = plt.subplots(figsize=(3.5, 2.6))
for (name, r), colour in zip(runs.items(), ("#0072B2", "#D55E00")):
    c = r.events[r.events["kind"] == "collect"].reset_index(drop=True)
    ax.step(c["t"], c.index + 1, where="post", label=name, color=colour)
    print(f"{name}: {r.summary['status']} at {r.summary['time']:.0f} s, "
          f"efficiency {r.summary['efficiency']:.4f} rewards/m")
ax.set_xlabel("time (s)")
ax.set_ylabel("rewards collected")
ax.legend(fontsize=6)
fig.tight_layout()
fig.savefig(out / "custom_policy.png", dpi=200)
print(f"wrote {out}/custom_policy.png")
