"""granseg's VTK files read by VTK itself (vtkmodules: Debian's python3-paraview or python3-vtk9): every snapshot .vtp of
a run in both formats, the .pvd collection (also after a resume), the geometry files."""
import os
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest

vtk = pytest.importorskip("vtkmodules.all", reason="VTK's Python module is absent (Debian: python3-paraview or python3-vtk9)")
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402

BINARY = os.environ.get("GRANSEG_BINARY", shutil.which("granseg") or "granseg")
TINY_2D = {"system.width": 12, "base.teeth": 2, "grains.layers": 2, "run.cycles": 3, "run.settle_cycles": 0.5,
           "output.series_every": 1, "output.profile_every": 1, "output.flow_every": 1, "output.snapshot_every": 1,
           "output.checkpoint_every": 1}
TINY_CYLINDER = {**TINY_2D, "system.dimension": 3, "system.geometry": '"cylinder"', "system.width": 8,
                 "grains.layers": 1, "run.cycles": 2}


def run(out, sets, *extra):
    args = [BINARY, "run", "--out", str(out), "--quiet", "--threads", "1"]
    for k, v in sets.items():
        args += ["--set", f"{k}={v}"]
    subprocess.run(args + list(extra), check=True)


def read_vtp(path):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(str(path))
    r.Update()
    assert r.GetErrorCode() == 0, path
    return r.GetOutput()


def read_xyz(path):
    lines = open(path).read().splitlines()
    n = int(lines[0])
    rows = [line.split() for line in lines[2:2 + n]]
    return n, lines[1], np.array([[float(v) for v in r[1:]] for r in rows]).reshape(n, 11)


def collection(run_dir):
    root = ET.parse(run_dir / "snapshots" / "snapshots.pvd").getroot()
    assert root.get("type") == "Collection"
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]


def field(poly, name):
    return poly.GetFieldData().GetArray(name).GetValue(0)


def check_run(run_dir, cycles, exact):
    entries = collection(run_dir)
    assert [t for t, _ in entries] == [float(c) for c in cycles]
    for cycle, name in entries:
        assert name == f"{int(cycle):08}.vtp"
        poly = read_vtp(run_dir / "snapshots" / name)
        n, comment, cols = read_xyz(run_dir / "snapshots" / f"{int(cycle):08}.xyz")
        assert poly.GetNumberOfPoints() == n and poly.GetNumberOfVerts() == n
        assert field(poly, "TimeValue") == cycle
        offset = float(re.search(r"base_offset=(\S+)", comment).group(1))
        assert field(poly, "base_offset") == offset and field(poly, "time") == float(re.search(r" time=(\S+)", comment).group(1))
        pd = poly.GetPointData()
        for array, comps in [("id", 1), ("species", 1), ("radius", 1), ("diameter", 1), ("velocity", 3),
                             ("omega", 3)]:
            assert pd.GetArray(array).GetNumberOfComponents() == comps, array
            assert pd.GetArray(array).GetNumberOfTuples() == n, array
        pos = vtk_to_numpy(poly.GetPoints().GetData())
        got = {"pos": pos, "id": vtk_to_numpy(pd.GetArray("id")), "radius": vtk_to_numpy(pd.GetArray("radius")),
               "velocity": vtk_to_numpy(pd.GetArray("velocity")), "omega": vtk_to_numpy(pd.GetArray("omega"))}
        want = {"pos": cols[:, 0:3], "id": cols[:, 3], "radius": cols[:, 4], "velocity": cols[:, 5:8],
                "omega": cols[:, 8:11]}
        for key in want:
            if exact:
                assert np.array_equal(got[key].astype(np.float64), want[key]), key
            else:  # Float32: within its rounding
                assert np.allclose(got[key], want[key], rtol=1e-6, atol=1e-6 * np.abs(want[key]).max()), key
        species = vtk_to_numpy(pd.GetArray("species"))
        assert set(np.unique(species)) <= {0, 1}
    assert (run_dir / "geometry" / "base.vtp").exists()
    base = read_vtp(run_dir / "geometry" / "base.vtp")
    assert base.GetNumberOfPolys() > 0
    return base


@pytest.mark.parametrize("fmt", ["binary", "ascii"])
def test_2d_run_every_snapshot_and_the_collection(tmp_path, fmt):
    run(tmp_path / "r", {**TINY_2D, "output.vtp_format": f'"{fmt}"'})
    text = (tmp_path / "r" / "snapshots" / "00000001.vtp").read_bytes()
    assert (b'format="appended"' in text) == (fmt == "binary")
    assert (b"vtkZLibDataCompressor" in text) == (fmt == "binary")
    base = check_run(tmp_path / "r", range(4), exact=fmt == "ascii")
    # The 2D base is the sawtooth over the width, extruded a little along y, below the grains.
    x0, x1, y0, y1, z0, z1 = base.GetBounds()
    assert x0 == pytest.approx(0, abs=0.5) and x1 == pytest.approx(12, abs=0.5)
    assert 0 < y1 - y0 < 2 and z1 - z0 >= 2
    walls = read_vtp(tmp_path / "r" / "geometry" / "walls.vtp")
    assert walls.GetNumberOfPolys() == 2
    assert sorted({round(walls.GetPoint(i)[0], 9) for i in range(walls.GetNumberOfPoints())}) == [0, 12]
    n_base = int(open(tmp_path / "r" / "geometry" / "base_grains.xyz").readline())
    assert n_base > 50


def test_cylinder_run_and_its_geometry(tmp_path):
    run(tmp_path / "c", TINY_CYLINDER)
    base = check_run(tmp_path / "c", range(3), exact=False)
    x0, x1, y0, y1, _, _ = base.GetBounds()
    assert x1 == pytest.approx(4, abs=0.3) and x0 == pytest.approx(-4, abs=0.3)
    assert y1 == pytest.approx(4, abs=0.3)
    walls = read_vtp(tmp_path / "c" / "geometry" / "walls.vtp")
    assert walls.GetNumberOfPolys() > 30
    radii = np.hypot(*vtk_to_numpy(walls.GetPoints().GetData())[:, :2].T)
    assert np.allclose(radii, 4)
    # The XYZ cell (Lattice from Origin) holds the cylinder, its grains and its base grains.
    ase_io = pytest.importorskip("ase.io", reason="ASE is absent (Debian: python3-ase)")
    for path in [tmp_path / "c" / "snapshots" / "00000002.xyz", tmp_path / "c" / "geometry" / "base_grains.xyz"]:
        atoms = ase_io.read(path, format="extxyz")
        origin = np.array(atoms.info["Origin"], dtype=float)
        assert np.array_equal(origin, [-4, -4, 0]) and np.allclose(atoms.cell.lengths()[:2], [8, 8])
        inside = (atoms.positions >= origin) & (atoms.positions <= origin + atoms.cell.lengths())
        assert inside.all(), path
    assert set(ase_io.read(path, format="extxyz").get_chemical_symbols()) == {"Ba"}


def test_resumed_run_lists_every_snapshot_once(tmp_path):
    d = tmp_path / "r"
    run(d, TINY_2D)
    early = (d / "checkpoint" / "state.bin").read_bytes()
    subprocess.run([BINARY, "resume", str(d), "--cycles", "2", "--quiet", "--threads", "1"], check=True)
    assert [t for t, _ in collection(d)] == [0, 1, 2, 3, 4, 5]
    # Back to cycle 3 with snapshots 4 and 5 on disk: the resumed run writes them again,
    # and the collection still lists each once, in order.
    (d / "checkpoint" / "state.bin").write_bytes(early)
    subprocess.run([BINARY, "resume", str(d), "--cycles", "2", "--quiet", "--threads", "1"], check=True)
    check_run(d, range(6), exact=False)
    # Half a cycle on from cycle 3: the collection is its checkpoint's (snapshots 4 and 5 of
    # the earlier resumes left out) and its last snapshot, at 3.5.
    (d / "checkpoint" / "state.bin").write_bytes(early)
    subprocess.run([BINARY, "resume", str(d), "--cycles", "0.5", "--quiet", "--threads", "1"], check=True)
    assert collection(d)[-2:] == [(3.0, "00000003.vtp"), (3.5, "00000004.vtp")] and len(collection(d)) == 5
