"""A granseg run in ParaView: the grains of snapshots/snapshots.pvd as spheres of their
true radius coloured by species, the base (geometry/base.vtp, moved by each snapshot's
base_offset) and the walls (geometry/walls.vtp), with the camera set for the run's
dimension (2D: looking along +y with z up, the plane the grains move in).

    pvbatch scripts/paraview_state.py RUN [--png FILE] [--cycle C] [--size W H] [--cutaway]
    pvpython scripts/paraview_state.py RUN --png FILE          (the same, with a window)
    ParaView GUI: View > Python Shell > Run Script, after setting sys.argv, or
    paraview --script=scripts/paraview_state.py (RUN from $GRANSEG_RUN)

Without --png the pipeline stays in ParaView (the GUI shows it and plays the run);
with --png the frame at cycle C (default: the last) is saved as a PNG.
"""
import argparse
import builtins  # pvbatch's namespace may hold VTK's array min and max
import json
import os
import sys

from paraview import simple as pv

SMALL = [0.30, 0.50, 0.85]  # species 0
LARGE = [0.90, 0.40, 0.10]  # species 1
BASE = [0.45, 0.45, 0.45]

# Runs inside the pipeline: a copy of the base's surface raised by the grains' snapshot's
# base_offset (field data), so the base moves with the time the view shows.
MOVE_BASE = """
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
grains = self.GetInputDataObject(0, 0)
base = self.GetInputDataObject(0, 1)
if grains.IsA("vtkMultiBlockDataSet"):
    grains = grains.GetBlock(0)
offset = grains.GetFieldData().GetArray("base_offset")
dz = offset.GetValue(0) if offset is not None else 0.0
out = self.GetOutputDataObject(0)
out.ShallowCopy(base)
xyz = vtk_to_numpy(base.GetPoints().GetData()).copy()
xyz[:, 2] += dz
points = vtkPoints()
points.SetData(numpy_to_vtk(xyz, deep=1))
out.SetPoints(points)
"""


def arguments(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", nargs="?", default=os.environ.get("GRANSEG_RUN"), help="the run's folder")
    p.add_argument("--png", help="save the frame as this PNG")
    p.add_argument("--cycle", type=float, help="the cycle to show (default: the last snapshot)")
    p.add_argument("--size", type=int, nargs=2, default=[1600, 900], metavar=("W", "H"))
    p.add_argument("--cutaway", action="store_true",
                   help="3D: leave out the half y < 0 (nearer the camera) of the grains, base and walls, "
                        "to show the base's profile in section under the grains")
    a = p.parse_args(argv)
    if not a.run:
        p.error("name the run's folder (or set GRANSEG_RUN)")
    return a


def dimension(run):
    """The run's dimension, from the first snapshot's XYZ comment line (dimension=D)."""
    snaps = os.path.join(run, "snapshots")
    for name in sorted(os.listdir(snaps)):
        if name.endswith(".xyz"):
            with open(os.path.join(snaps, name)) as f:
                f.readline()
                for word in f.readline().split():
                    if word.startswith("dimension="):
                        return int(word.split("=")[1])
    raise SystemExit(f"{snaps}: no snapshot .xyz to tell the dimension")


def species_colours(display):
    pv.ColorBy(display, ("POINTS", "species"))
    lut = pv.GetColorTransferFunction("species")
    lut.InterpretValuesAsCategories = 1
    lut.Annotations = ["0", "small", "1", "large"]
    lut.IndexedColors = SMALL + LARGE
    display.SetScalarBarVisibility(pv.GetActiveView(), False)


def cut(source, cutaway, name):
    """The source, or with cutaway only its part at y >= 0."""
    if not cutaway:
        return source
    clip = pv.Clip(registrationName=name, Input=source, ClipType="Plane")
    clip.ClipType.Origin = [0, 0, 0]
    clip.ClipType.Normal = [0, 1, 0]
    clip.Invert = 0  # keep the side the normal points to
    return clip


def build(run, view, cutaway):
    pvd = os.path.join(run, "snapshots", "snapshots.pvd")
    if not os.path.exists(pvd):
        raise SystemExit(f"{pvd}: no collection (granseg writes it with the snapshots)")
    grains = pv.PVDReader(registrationName="grains", FileName=pvd)
    spheres = pv.Glyph(registrationName="spheres", Input=cut(grains, cutaway, "grains, cut"), GlyphType="Sphere")
    spheres.GlyphMode = "All Points"
    spheres.ScaleArray = ["POINTS", "diameter"]  # the glyph is a sphere of diameter 1
    spheres.ScaleFactor = 1.0
    spheres.OrientationArray = ["POINTS", "No orientation array"]
    spheres.GlyphType.ThetaResolution = 16
    spheres.GlyphType.PhiResolution = 12
    species_colours(pv.Show(spheres, view))

    geometry = os.path.join(run, "geometry")
    base_file = os.path.join(geometry, "base.vtp")
    if os.path.exists(base_file):
        base = pv.XMLPolyDataReader(registrationName="base at rest", FileName=[base_file])
        # The grains first: the filter takes its times from its first input, and so runs
        # again at each time the view asks for.
        moved = pv.ProgrammableFilter(registrationName="base", Input=[grains, base])
        moved.Script = MOVE_BASE
        shown = pv.Show(cut(moved, cutaway, "base, cut"), view)
        shown.ColorArrayName = ["POINTS", ""]
        shown.AmbientColor = shown.DiffuseColor = BASE
    walls_file = os.path.join(geometry, "walls.vtp")
    if os.path.exists(walls_file):
        walls = pv.XMLPolyDataReader(registrationName="walls", FileName=[walls_file])
        shown = pv.Show(cut(walls, cutaway, "walls, cut"), view)
        shown.ColorArrayName = ["POINTS", ""]
        shown.AmbientColor = shown.DiffuseColor = [0.6, 0.6, 0.65]
        shown.Opacity = 0.15
    return grains, spheres


def frame_camera(view, bounds, dim, size, cutaway=False):
    x0, x1, y0, y1, z0, z1 = bounds
    centre = [(x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2]
    if dim == 2:
        # granseg's 2D plane is x-z: look along +y, z up, without perspective.
        view.CameraParallelProjection = 1
        view.CameraFocalPoint = centre
        view.CameraPosition = [centre[0], y0 - 10 * builtins.max(x1 - x0, z1 - z0), centre[2]]
        view.CameraViewUp = [0, 0, 1]
        aspect = size[0] / size[1]
        view.CameraParallelScale = 0.55 * builtins.max(z1 - z0, (x1 - x0) / aspect)
    else:
        span = builtins.max(x1 - x0, y1 - y0, z1 - z0)
        view.CameraFocalPoint = centre
        # A cutaway is seen lower and more from the front, toward its cut face.
        slant = [0.3, -1.8, 0.7] if cutaway else [0.9, -1.5, 1.1]
        view.CameraPosition = [centre[k] + slant[k] * span for k in range(3)]
        view.CameraViewUp = [0, 0, 1]
        view.CameraParallelProjection = 0
        view.ResetCamera(x0, x1, y0, y1, z0, z1)
        pv.GetActiveCamera().Dolly(1.4)  # ResetCamera leaves a wide margin


def main(argv):
    a = arguments(argv)
    run = os.path.abspath(a.run)
    dim = dimension(run)
    view = pv.GetActiveViewOrCreate("RenderView")
    view.ViewSize = a.size
    view.OrientationAxesVisibility = 1
    view.Background = [1, 1, 1]
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    grains, spheres = build(run, view, a.cutaway and dim == 3)
    scene = pv.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    times = list(grains.TimestepValues) if grains.TimestepValues else [0.0]
    t = a.cycle if a.cycle is not None else times[-1]
    scene.AnimationTime = t
    view.ViewTime = t
    spheres.UpdatePipeline(t)
    bounds = list(spheres.GetDataInformation().GetBounds())
    base = pv.FindSource("base")
    base_z = None
    if base is not None:
        base.UpdatePipeline(t)
        b = base.GetDataInformation().GetBounds()
        base_z = [b[4], b[5]]
        bounds = [builtins.min(bounds[k], b[k]) if k % 2 == 0 else builtins.max(bounds[k], b[k]) for k in range(6)]
    pv.Render(view)  # the first render resets the camera to everything shown: frame it after
    frame_camera(view, bounds, dim, a.size, a.cutaway)
    pv.Render(view)
    if a.png:
        pv.SaveScreenshot(a.png, view, ImageResolution=a.size)
        print(json.dumps({"png": a.png, "cycle": t, "cycles": times, "dimension": dim,
                          "grains": grains.GetDataInformation().GetNumberOfPoints(), "base_z": base_z}))


if __name__ == "__main__":
    main(sys.argv[1:])
