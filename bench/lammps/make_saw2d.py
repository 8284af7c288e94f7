#!/usr/bin/env python3
"""LAMMPS data file of the paper's 2D system, for timing LAMMPS beside granseg.

    python3 make_saw2d.py [GRAINS [SEED]] > data.saw2d

A box 180 wide with reflecting side walls (set in in.saw2d). The base: 20 teeth of
height 2 over the width, each rising across the tooth and dropping vertically at its
right edge, made of frozen grains (type 3) of diameter 0.33 spaced about 0.17 along the
profile, corners once. Above it GRAINS free discs (default 1440, 8 layers) on a loose
lattice: 15% large (type 2, diameter uniform in [1.08, 1.2]) and 85% small (type 1,
[0.9, 1.0]), placed in random order, at rest. LAMMPS's 2D "y" is granseg's z.
"""
import math
import random
import sys

WIDTH, TEETH, HEIGHT = 180.0, 20, 2.0
BASE_D, BASE_SPACING = 0.33, 0.17
LARGE_SHARE = 0.15


def base_points():
    """Points along the sawtooth polyline, about BASE_SPACING apart, corners once."""
    corners = [(0.0, 0.0)]
    w = WIDTH / TEETH
    for k in range(TEETH):
        corners += [((k + 1) * w, HEIGHT), ((k + 1) * w, 0.0)]
    points = []
    for (x0, z0), (x1, z1) in zip(corners, corners[1:]):
        n = max(1, round(math.hypot(x1 - x0, z1 - z0) / BASE_SPACING))
        points += [(x0 + (x1 - x0) * q / n, z0 + (z1 - z0) * q / n) for q in range(n)]
    points.append(corners[-1])
    return points


def grains(count, rng):
    n_large = round(LARGE_SHARE * count)
    kinds = [2] * n_large + [1] * (count - n_large)
    rng.shuffle(kinds)
    a = 1.02 * 1.2  # lattice spacing: a little more than the largest grain
    per_row = int(WIDTH / a)
    z0 = HEIGHT + 0.5 * BASE_D + 0.5 * a + 0.05
    out = []
    for k, kind in enumerate(kinds):
        top = 1.2 if kind == 2 else 1.0
        d = top * (1.0 - 0.1 * rng.random())
        x = (k % per_row + 0.5) * WIDTH / per_row + (rng.random() - 0.5) * (a - d)
        out.append((kind, d, x, z0 + (k // per_row) * a))
    return out


def main():
    count = int(sys.argv[1]) if len(sys.argv) > 1 else 1440
    rng = random.Random(int(sys.argv[2]) if len(sys.argv) > 2 else 12345)
    atoms = grains(count, rng) + [(3, BASE_D, x, z) for x, z in base_points()]
    z_top = max(z for _, _, _, z in atoms) + 20.0
    print("granseg bench/lammps: the paper's 2D sawtooth system\n")
    print(f"{len(atoms)} atoms\n3 atom types\n")
    print(f"-1.0 {WIDTH + 1.0} xlo xhi\n-4.0 {z_top:.3f} ylo yhi\n-0.5 0.5 zlo zhi\n")
    print("Atoms # sphere\n")
    for i, (kind, d, x, z) in enumerate(atoms, start=1):
        print(f"{i} {kind} {d:.6f} 1.0 {x:.6f} {z:.6f} 0.0")


if __name__ == "__main__":
    main()
