"""A mu sweep with 95% confidence intervals: search efficiency (rewards per metre) on the
two-cluster world against the Lévy exponent.

    python examples/python/mu_sweep.py [OUT_DIR] [TRIALS]
"""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import levysim

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "figures")
trials = int(sys.argv[2]) if len(sys.argv) > 2 else 20
out.mkdir(parents=True, exist_ok=True)
world = levysim.load_world(levysim.data_dir() / "worlds" / "paper_two_clusters.yaml")
df = levysim.sweep(world, grid={"search.mu": [1.2, 1.6, 2.0, 2.4, 2.8]}, trials=trials)
table = levysim.summarize(df)
fig, ax = plt.subplots(figsize=(3.5, 2.6))
ax.errorbar(table["search.mu"], table["efficiency_mean"], yerr=table["efficiency_ci95"],
            marker="o", ms=3, capsize=2, color="#0072B2")
ax.set_xlabel("Lévy exponent mu")
ax.set_ylabel("efficiency (rewards / m)")
fig.tight_layout()
fig.savefig(out / "mu_sweep.png", dpi=200)
print(table[["search.mu", "n", "efficiency_mean", "efficiency_ci95"]].to_string(index=False))
print(f"wrote {out}/mu_sweep.png")
