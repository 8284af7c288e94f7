#!/usr/bin/python3
"""granseg from Python, as in a notebook: a 2D layer with large grains of diameter 1.4 over
seven teeth, advanced a cycle at a time while the large and small grains' centres of mass
are watched, then drawn with matplotlib.

    PYTHONPATH=build/python python3 examples/notebook.py [OUT.png]

(with an installed granseg: PYTHONPATH=PREFIX/lib/python3/dist-packages, or nothing for
the .deb). Takes about ten seconds.
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import granseg  # noqa: E402

sim = granseg.Simulation(set={"system.width": 60, "base.teeth": 7, "grains.large.diameter": 1.4}, seed=3)
print(granseg.version(), "-", sim.grains, "grains")
per_cycle = int(round(sim.steps_per_cycle))
sim.advance(-sim.step)  # the settling, with the base at rest, up to the start of vibration

large = sim.species == 1
cycles, com_large, com_small = [], [], []
for _ in range(1000):
    sim.advance(per_cycle)
    x = sim.positions[:, 0]
    cycles.append(sim.cycle)
    com_large.append(x[large].mean())
    com_small.append(x[~large].mean())
print(f"cycle {cycles[-1]:.0f}: large grains' centre of mass at x = {com_large[-1]:.1f}, "
      f"small grains' at {com_small[-1]:.1f} (uniform: 30)")

fig, ax = plt.subplots(figsize=(7, 4))
ax.plot(cycles, com_large, label="large grains")
ax.plot(cycles, com_small, "--", label="small grains")
ax.axhline(30, color="0.7", lw=0.8, ls=":", label="uniform")
ax.set_xlabel("cycle")
ax.set_ylabel("centre of mass x (small-grain diameters)")
ax.set_title("granseg from Python: 15% large grains of 1.4, box 60 wide, 7 teeth")
ax.legend(frameon=False)
fig.tight_layout()
out = sys.argv[1] if len(sys.argv) > 1 else "notebook.png"
fig.savefig(out, dpi=120)
print("figure:", out, "- final positions:", np.round(sim.positions[:3], 2).tolist(), "...")
