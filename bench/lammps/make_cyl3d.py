#!/usr/bin/env python3
"""LAMMPS data file of the grooved cylinder of `granseg bench --system cyl3d`.

    python3 make_cyl3d.py [SEED] > data.cyl3d

A cylinder of radius 30 around the z axis over concentric grooves: a sawtooth in r of
tooth width 8.2 and height 2, each tooth climbing its steep face at its inner edge (the
face looks toward the axis) and falling linearly outward, the profile cut at r = 30.
LAMMPS has no tori, so each point of the profile (about 0.17 apart) becomes a ring of
frozen spheres (type 3, diameter 0.33) about 0.17 apart. Above it 8 layers of free
spheres, as granseg counts them (8 pi R^2 / d_mean^2 with d_mean 1.10675): 33% large
(type 2, diameter uniform in [1.35, 1.5]) and 67% small (type 1, [0.9, 1.0]), on a
loose lattice inside the wall, in random order, at rest.
"""
import math
import random
import sys

R, TOOTH, HEIGHT = 30.0, 8.2, 2.0
BASE_D, SPACING = 0.33, 0.17
LARGE_SHARE = 0.33
D_MEAN = 0.95 * (0.67 * 1.0 + 0.33 * 1.5)


def profile():
    """The radial profile as (r, z) points about SPACING apart along it."""
    corners = [(0.0, 0.0)]
    r0 = 0.0
    while r0 < R - 1e-9:
        end = r0 + TOOTH
        corners.append((r0, HEIGHT))  # the steep face, at the inner edge
        if end <= R:
            corners.append((end, 0.0))
        else:
            corners.append((R, HEIGHT * (end - R) / TOOTH))
        r0 = end
    points = []
    for (a0, z0), (a1, z1) in zip(corners, corners[1:]):
        n = max(1, round(math.hypot(a1 - a0, z1 - z0) / SPACING))
        points += [(a0 + (a1 - a0) * q / n, z0 + (z1 - z0) * q / n) for q in range(n)]
    points.append(corners[-1])
    return points


def base():
    out = []
    for r, z in profile():
        n = 1 if r < 1e-9 else max(1, round(2 * math.pi * r / SPACING))
        out += [(r * math.cos(2 * math.pi * k / n), r * math.sin(2 * math.pi * k / n), z) for k in range(n)]
    return out


def grains(rng):
    count = round(8 * math.pi * R * R / D_MEAN**2)
    n_large = round(LARGE_SHARE * count)
    kinds = [2] * n_large + [1] * (count - n_large)
    rng.shuffle(kinds)
    a = 1.02 * 1.5
    reach = R - 0.5 * a
    m = int(reach / a)
    sites = [(i * a, j * a) for i in range(-m, m + 1) for j in range(-m, m + 1) if math.hypot(i * a, j * a) <= reach]
    z0 = HEIGHT + 0.5 * BASE_D + 0.5 * a + 0.05
    out = []
    for k, kind in enumerate(kinds):
        top = 1.5 if kind == 2 else 1.0
        d = top * (1.0 - 0.1 * rng.random())
        x, y = sites[k % len(sites)]
        out.append((kind, d, x, y, z0 + (k // len(sites)) * a))
    return out


def main():
    rng = random.Random(int(sys.argv[1]) if len(sys.argv) > 1 else 2024)
    atoms = grains(rng) + [(3, BASE_D, x, y, z) for x, y, z in base()]
    print("granseg bench/lammps: the grooved cylinder\n")
    print(f"{len(atoms)} atoms\n3 atom types\n")
    print(f"{-R - 1.0} {R + 1.0} xlo xhi\n{-R - 1.0} {R + 1.0} ylo yhi\n-4.0 60.0 zlo zhi\n")
    print("Atoms # sphere\n")
    for i, (kind, d, x, y, z) in enumerate(atoms, start=1):
        print(f"{i} {kind} {d:.6f} 1.0 {x:.6f} {y:.6f} {z:.6f}")


if __name__ == "__main__":
    main()
