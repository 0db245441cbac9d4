"""The cost per flight of a Python policy against the built-in one: the same Lévy walk
(mu = 2) on an empty periodic field, drawn by levysim in C++ and by a Python function.

    python examples/python/policy_bench.py [FLIGHTS]
"""

import math
import sys
import time

import numpy as np

import levysim

flights = int(sys.argv[1]) if len(sys.argv) > 1 else 200_000
world = levysim.load_world(levysim.data_dir() / "worlds" / "viswanathan_destructive.yaml",
                           {"rewards.poisson.density": 0, "stop.when": "max_time",
                            "stop.max_time": 1e18, "stop.max_flights": flights})


def python_levy(position, rng):
    length = 1.0 / (1.0 - rng.uniform() * (1.0 - 1e-3))  # mu = 2, l in [1, 1000]
    angle = 2 * math.pi * rng.uniform()
    return np.array([math.cos(angle), math.sin(angle)]), length


def best_of(n, f):
    return min(timed(f) for _ in range(n))


def timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


builtin = best_of(3, lambda: levysim.run(world, logs="summary"))
python = best_of(3, lambda: levysim.run(world, logs="summary", policy=python_levy))
print(f"{flights} flights, best of 3: built-in {builtin / flights * 1e6:.2f} us/flight, "
      f"Python policy {python / flights * 1e6:.2f} us/flight, ratio {python / builtin:.1f}")
