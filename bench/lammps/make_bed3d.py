#!/usr/bin/env python3
"""LAMMPS data file of `granseg bench --system bed3d` from one of granseg's snapshots.

    python3 make_bed3d.py SNAPSHOT.xyz > data.bed3d

The spheres are the snapshot's, with their diameters, positions, velocities and angular
velocities (types 1: small, 2: large; mass d^3 as in granseg). The base is not in the
file: in.bed3d models granseg's flat base (rods of diameter 0.33 at z = z_b) as a
granular wall plane at z_b + 0.165, where a sphere touches it at the same height.
"""
import shlex
import sys


def read_snapshot(path):
    with open(path) as f:
        count = int(f.readline())
        fields = dict(item.split("=", 1) for item in shlex.split(f.readline()))
        lattice = [float(v) for v in fields["Lattice"].split()]
        width, depth = lattice[0], lattice[4]
        columns, spec = [], fields["Properties"].split(":")
        for name, _, n in zip(spec[0::3], spec[1::3], spec[2::3]):
            columns += [name] * int(n)
        grains = []
        for _ in range(count):
            row = f.readline().split()
            by = {}
            for name, value in zip(columns, row):
                by.setdefault(name, []).append(value)
            grains.append(by)
    return width, depth, grains


def main():
    width, depth, grains = read_snapshot(sys.argv[1])
    print("granseg bench/lammps: the 3D bed on a flat base, from a granseg snapshot\n")
    print(f"{len(grains)} atoms\n2 atom types\n")
    print(f"0.0 {width} xlo xhi\n0.0 {depth} ylo yhi\n-2.0 100.0 zlo zhi\n")
    print("Atoms # sphere\n")
    for k, g in enumerate(grains, start=1):
        kind = 2 if g["species"][0] == "La" else 1
        x, y, z = (float(v) for v in g["pos"])
        print(f"{k} {kind} {2 * float(g['radius'][0]):.9f} 1.909859317102744 {x:.9f} {y:.9f} {z:.9f}")
    print("\nVelocities\n")
    for k, g in enumerate(grains, start=1):
        print(k, " ".join(g["velo"]), " ".join(g["omega"]))


if __name__ == "__main__":
    main()
