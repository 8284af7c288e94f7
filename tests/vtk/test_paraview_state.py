"""scripts/paraview_state.py under Debian's ParaView (pvbatch in xvfb-run): a 2D and a 3D
cylinder run rendered from their .pvd to PNGs that show grains of both colours spread
over an area (not a line edge-on, not a blank image) and the base."""
import json
import os
import random
import shutil
import subprocess

import numpy as np
import pytest

from test_vtk_files import TINY_2D, TINY_CYLINDER, read_vtp, run

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "scripts", "paraview_state.py")

if not (shutil.which("pvbatch") and shutil.which("xvfb-run")):
    pytest.skip("pvbatch or xvfb-run is absent (Debian: paraview, python3-paraview, xvfb)", allow_module_level=True)
image = pytest.importorskip("matplotlib.image", reason="matplotlib reads the PNGs (Debian: python3-matplotlib)")


def render(run_dir, png):
    # A 24-bit screen (xvfb-run's default has 8 bits, too few for GLX) that does not reset
    # when a client leaves (pvbatch's window then finds it), from a random display number up;
    # again if the X server still refused pvbatch's window.
    for attempt in range(3):
        out = subprocess.run(["xvfb-run", "-a", "-n", str(random.randint(100, 30000)), "-s", "-screen 0 1280x1024x24 -noreset",
                              "pvbatch", SCRIPT, str(run_dir), "--png", str(png), "--size", "800", "500"],
                             capture_output=True, text=True, timeout=240)
        if out.returncode == 0 or "bad X server connection" not in out.stderr or attempt == 2:
            break
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


def coloured(png):
    rgb = image.imread(png)[:, :, :3].astype(float)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    small = (b > r + 0.2) & (b > g)  # the blue of species 0
    large = (r > b + 0.3) & (r > g + 0.15)  # the orange of species 1
    grey = (np.abs(r - g) < 0.05) & (np.abs(g - b) < 0.05) & (r < 0.8)
    return small, large, grey


def spread(mask):
    rows, cols = np.nonzero(mask)
    return (rows.max() - rows.min()) / mask.shape[0], (cols.max() - cols.min()) / mask.shape[1]


@pytest.mark.parametrize("kind", ["2d", "cylinder"])
def test_state_renders_grains_and_base(tmp_path, kind):
    # 2D: the run ends half way through a cycle, where the base stands 2A = 2 above its rest.
    sets = {**TINY_2D, "run.cycles": 2.5} if kind == "2d" else TINY_CYLINDER
    run(tmp_path / "r", {**sets, "grains.large.fraction": 0.5})
    png = tmp_path / f"{kind}.png"
    info = render(tmp_path / "r", png)
    last = sets["run.cycles"]
    assert info["cycles"] == [float(c) for c in range(int(last) + 1)] + ([last] if last % 1 else [])
    assert info["cycle"] == last and info["dimension"] == (2 if kind == "2d" else 3)
    n = int(open(tmp_path / "r" / "snapshots" / f"{round(last):08}.xyz").readline())
    assert info["grains"] == n
    rest = read_vtp(tmp_path / "r" / "geometry" / "base.vtp").GetBounds()
    lift = 2.0 if last % 1 else 0.0
    assert info["base_z"] == pytest.approx([rest[4] + lift, rest[5] + lift], abs=1e-5)
    small, large, grey = coloured(png)
    total = small.size
    assert small.sum() > 0.01 * total and large.sum() > 0.01 * total, (small.sum(), large.sum())
    # Grains over an area: in 2D seen face-on (looking along y) the layer spans the width
    # and several grains of height, not a line.
    tall, wide = spread(small | large)
    assert tall > 0.15 and wide > 0.4, (tall, wide)
    assert grey.sum() > 0.002 * total  # the base
    if os.environ.get("GRANSEG_VTK_SHOTS"):
        shutil.copy(png, os.path.join(os.environ["GRANSEG_VTK_SHOTS"], png.name))
