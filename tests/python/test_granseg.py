"""The Python module against the command line and against itself: the same run
directory bit for bit, the grains' arrays, read_run's frames, errors."""
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import granseg

BINARY = os.environ.get("GRANSEG_BINARY", shutil.which("granseg") or "granseg")
SMALL = {"system.width": 24, "base.teeth": 3, "grains.layers": 4, "run.cycles": 20, "run.settle_cycles": 2,
         "output.series_every": 1, "output.snapshot_every": 10, "output.profile_every": 10, "output.flow_every": 10}
SERIES = ["cycle", "time", "com_large_x", "com_small_x", "com_large_z", "com_small_z", "kinetic_energy",
          "max_overlap", "grains"]


def cli_sets(sets):
    args = []
    for k, v in sets.items():
        args += ["--set", f"{k}={v}"]
    return args


def test_run_writes_the_cli_s_files_bit_for_bit(tmp_path):
    granseg.Simulation(set=SMALL, seed=3).run(out=str(tmp_path / "py"))
    subprocess.run([BINARY, "run", "--seed", "3", *cli_sets(SMALL), "--out", str(tmp_path / "cli"), "--quiet"],
                   check=True)
    for name in ["series.csv", "profiles.csv", "flow.csv", "trajectories.csv", "config.toml",
                 "snapshots/00000010.xyz"]:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name


def test_read_run_gives_frames_config_status_and_snapshots(tmp_path):
    granseg.Simulation(set=SMALL, seed=3).run(out=str(tmp_path / "r"))
    run = granseg.read_run(tmp_path / "r")
    assert list(run.series.columns) == SERIES
    assert len(run.series) == 21 and run.series["cycle"].iloc[-1] == 20
    assert list(run.profiles.columns) == ["cycle", "x", "large", "small"]
    assert list(run.flow.columns) == ["cycle", "z", "vx"]
    assert run.outlets is None
    assert run.status == "finished" and run.info["seed"] == 3
    assert run.config["system"]["width"] == 24.0 and run.config["base"]["teeth"] == 3
    assert run.snapshots.cycles() == [0.0, 10.0, 20.0]
    snap = run.snapshots[20]
    n = len(snap["x"])
    assert n == run.series["grains"].iloc[-1]
    assert set(np.unique(snap["species"])) <= {"small", "large"}
    assert np.all(snap["radius"] > 0.4) and np.all(snap["y"] == 0)
    with pytest.raises(KeyError):
        run.snapshots[15]


def test_arrays_are_copies_in_id_order_and_follow_the_state():
    sim = granseg.Simulation(set=SMALL, seed=3)
    n = sim.grains
    assert sim.dimension == 2
    assert sim.positions.shape == (n, 2) and sim.velocities.shape == (n, 2) and sim.spins.shape == (n,)
    assert sim.diameters.shape == (n,) and set(np.unique(sim.species)) == {0, 1}
    assert np.array_equal(sim.ids, np.arange(n))
    assert sim.step == -2 * sim.steps_per_cycle and sim.time < 0
    before = sim.positions
    before[:] = 0  # a copy: the engine's grains do not change
    assert not np.array_equal(sim.positions, before)
    sim.advance(2500)  # through the settling and a spatial sort of the arrays
    assert sim.step == 1500 and sim.cycle == pytest.approx(3.0)
    assert np.array_equal(sim.ids, np.arange(n))  # still in id order after the sort
    assert np.all(np.isfinite(sim.positions))


def test_advance_in_pieces_equals_the_run():
    a = granseg.Simulation(set=SMALL, seed=5)
    b = granseg.Simulation(set=SMALL, seed=5)
    a.advance(3000)
    for _ in range(6):
        b.advance(500)
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.spins, b.spins)


def test_three_dimensions():
    sim = granseg.Simulation(set={"system.dimension": 3, "system.geometry": "cylinder", "system.width": 10,
                                  "base.tooth_width": 5.0, "grains.layers": 2, "run.settle_cycles": 1,
                                  "system.height": 20})
    sim.advance(200)
    n = sim.grains
    assert sim.positions.shape == (n, 3) and sim.spins.shape == (n, 3)
    assert np.all(np.hypot(sim.positions[:, 0], sim.positions[:, 1]) <= 5.0)


def test_bad_keys_and_values_raise_the_cli_s_message():
    with pytest.raises(granseg.InputError, match=r"unknown key 'base.teth' \(did you mean 'base.teeth'\?\)"):
        granseg.Simulation(set={"base.teth": 3})
    with pytest.raises(ValueError, match="grains.large.fraction must be in"):
        granseg.Simulation(set={"grains.large.fraction": 1.5})
    with pytest.raises(granseg.InputError, match="cannot read config file"):
        granseg.Simulation(config="/nonexistent/config.toml")
    with pytest.raises(TypeError):
        granseg.Simulation(set={"base.teeth": object()})


def test_version_names_the_kernels():
    assert "kernels x86-64" in granseg.version() or "kernels generic" in granseg.version()
    assert granseg.version().split()[0] == subprocess.run([BINARY, "--version"], capture_output=True, text=True,
                                                          check=True).stdout.split()[1]
