"""granseg: vibrated granular layers on a sawtooth base (Rapaport's segregation model).

    import granseg
    sim = granseg.Simulation(set={"system.width": 60, "base.teeth": 7}, seed=3)
    sim.advance(5000)                 # time steps (the first ones settle the bed)
    sim.positions                     # numpy (N, 2) in 2D as (x, z), (N, 3) in 3D
    sim.run(out="runs/mine")          # the whole run into a run directory, as `granseg run`

    run = granseg.read_run("runs/mine")
    run.series                        # pandas DataFrame of series.csv
    run.snapshots[1000.0]["x"]        # a snapshot by cycle, as numpy arrays

Simulation(config=None, set=None, seed=None, threads=None): `config` a TOML file, `set` a
dict of config keys (the keys and values of `--set`), `seed` overrides run.seed. Its
arrays (positions, velocities, spins, diameters, species (0 small, 1 large), ids) are
copies, one row per grain in ascending id, taken when read. Bad keys or values raise
InputError (a ValueError) with the command line's one-line message; a simulation that
becomes unstable raises InstabilityError.
"""

import json
import os

from ._core import InputError, InstabilityError, Simulation, StoppedError, version

__all__ = ["Simulation", "InputError", "InstabilityError", "StoppedError", "version", "read_run", "Run"]


def _frame(path):
    if not os.path.exists(path):
        return None
    import pandas

    return pandas.read_csv(path)


class _Snapshots(dict):
    """Snapshots by cycle, read when first asked for: each a dict of numpy arrays
    (species as "small"/"large", id, x, y, z, radius, vx, vy, vz, wx, wy, wz)."""

    def __init__(self, folder):
        super().__init__()
        self._files = {}
        if os.path.isdir(folder):
            for name in sorted(os.listdir(folder)):
                stem, ext = os.path.splitext(name)
                if ext == ".xyz" and stem.isdigit():
                    self._files[float(int(stem))] = os.path.join(folder, name)

    def cycles(self):
        return sorted(self._files)

    def keys(self):
        return self.cycles()

    def __iter__(self):
        return iter(self.cycles())

    def __len__(self):
        return len(self._files)

    def __contains__(self, cycle):
        return float(cycle) in self._files

    def __getitem__(self, cycle):
        cycle = float(cycle)
        if not dict.__contains__(self, cycle):
            if cycle not in self._files:
                raise KeyError(f"no snapshot at cycle {cycle:g} (there are: {self.cycles()})")
            dict.__setitem__(self, cycle, read_xyz(self._files[cycle]))
        return dict.__getitem__(self, cycle)


def read_xyz(path):
    """One extended XYZ snapshot as written by granseg: a dict of numpy arrays by column."""
    import numpy as np

    with open(path) as f:
        n = int(f.readline())
        comment = f.readline()
        rows = [f.readline().split() for _ in range(n)]
    props = comment.split("Properties=")[1].split()[0].split(":")
    names = []
    for k in range(0, len(props), 3):
        name, width = props[k], int(props[k + 2])
        if width == 1:
            names.append(name)
        else:
            axes = {"pos": "xyz", "velo": ["vx", "vy", "vz"], "omega": ["wx", "wy", "wz"]}.get(name)
            names += list(axes) if axes else [f"{name}{a}" for a in range(width)]
    out = {}
    for k, name in enumerate(names):
        column = [r[k] for r in rows]
        if name == "species":
            out[name] = np.array(["large" if s == "La" else "small" for s in column])
        elif name == "id":
            out[name] = np.array(column, dtype=np.int64)
        else:
            out[name] = np.array(column, dtype=float)
    return out


class Run:
    """A run directory's outputs: series, profiles, flow, outlets (pandas DataFrames, None
    when the file is not there), config (a dict of the resolved config.toml), info
    (run.json as a dict) and status, and snapshots by cycle."""

    def __init__(self, path):
        import tomllib

        self.path = os.fspath(path)
        if not os.path.isdir(self.path):
            raise FileNotFoundError(f"{self.path}: not a run directory")
        with open(os.path.join(self.path, "config.toml"), "rb") as f:
            self.config = tomllib.load(f)
        with open(os.path.join(self.path, "run.json")) as f:
            self.info = json.load(f)
        self.status = self.info.get("status")
        self.series = _frame(os.path.join(self.path, "series.csv"))
        self.profiles = _frame(os.path.join(self.path, "profiles.csv"))
        self.flow = _frame(os.path.join(self.path, "flow.csv"))
        self.outlets = _frame(os.path.join(self.path, "outlets.csv"))
        self.trajectories = _frame(os.path.join(self.path, "trajectories.csv"))
        self.snapshots = _Snapshots(os.path.join(self.path, "snapshots"))

    def __repr__(self):
        return f"granseg.Run({self.path!r}, status={self.status!r}, snapshots={self.snapshots.cycles()})"


def read_run(path):
    """The outputs of the run directory `path` (see Run)."""
    return Run(path)
