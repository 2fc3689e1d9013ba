# Run by test_paraview.sh with ParaView's own Python (pvpython): opens an XDMF view written by
# `analyse --set analyse.what=xdmf` and a legacy VTK export, and checks against the state files
# (read with h5py, not with our reader) that every time step holds the particles with their arrays,
# the contact network and the cell box, with the right sizes and values; then renders a PNG.
#   pvpython paraview_check.py VIEW.xmf PNG VTK STATE_OF_VTK STATE...
import sys

import h5py
import numpy as np
from paraview import servermanager
from paraview.simple import *
from vtk.util.numpy_support import vtk_to_numpy

xmf, png, vtk_file, vtk_state, states = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5:]
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


PARTICLE_ARRAYS = {"radius", "diameter", "id", "fine", "detached", "active", "contacts", "velocity", "fluid_force"}


GRIDS = ["particles", "contacts", "cell"]


def blocks(data):
    # The XDMF 2 reader names the blocks after the grids; the XDMF 3 reader leaves them unnamed, in
    # the file's order.
    out = {}
    it = data.NewIterator()
    it.InitTraversal()
    k = 0
    while not it.IsDoneWithTraversal():
        md = it.GetCurrentMetaData()
        name = md.Get(data.NAME()) if md.Has(data.NAME()) else GRIDS[k]
        out[name] = it.GetCurrentDataObject()
        it.GoToNextItem()
        k += 1
    return out


def point_array(b, name):
    return vtk_to_numpy(b.GetPointData().GetArray(name))


def check_reader(reader, tag):
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues)
    check(times == list(range(len(states))), "%s: time steps %s for %d states" % (tag, times, len(states)))
    for k, path in enumerate(states):
        reader.UpdatePipeline(float(k))
        got = blocks(servermanager.Fetch(reader))
        with h5py.File(path, "r") as h:
            soil = h["particles/soil"]
            n = soil["id"].shape[0]
            nc = h["contacts/id1"].shape[0]
            p = got.get("particles")
            check(p is not None and p.GetNumberOfPoints() == n, tag + ": state %d: %s points for %d particles" % (k, p and p.GetNumberOfPoints(), n))
            if p is None:
                continue
            names = {p.GetPointData().GetArrayName(i) for i in range(p.GetPointData().GetNumberOfArrays())}
            check(names == PARTICLE_ARRAYS, tag + ": state %d: particle arrays %s" % (k, sorted(names)))
            pos = vtk_to_numpy(p.GetPoints().GetData())
            check(np.array_equal(pos, soil["position/value"][0]), tag + ": state %d: positions differ from the state's" % k)
            check(np.array_equal(point_array(p, "id"), soil["id"][()]), tag + ": state %d: ids differ" % k)
            check(np.array_equal(point_array(p, "diameter"), 2 * soil["radius"][()]), tag + ": state %d: diameters differ" % k)
            ff = soil["fluid_force"][()] if "fluid_force" in soil else np.zeros((n, 3))
            check(np.array_equal(point_array(p, "fluid_force"), ff), tag + ": state %d: fluid forces differ" % k)
            det = soil["detached"][()] if "detached" in soil else np.zeros(n)
            check(np.array_equal(point_array(p, "detached"), det), tag + ": state %d: detached flags differ" % k)
            check(int(point_array(p, "contacts").sum()) == 2 * nc, tag + ": state %d: contact counts do not sum to 2 Nc" % k)
            c = got.get("contacts")
            if nc == 0:
                check(c is not None and c.GetNumberOfCells() == 0, tag + ": state %d: contact lines for a state without contacts" % k)
            else:
                check(c is not None and c.GetNumberOfCells() == nc, tag + ": state %d: %s lines for %d contacts" % (k, c and c.GetNumberOfCells(), nc))
                fn = vtk_to_numpy(c.GetCellData().GetArray("normal_force"))
                ref = np.linalg.norm(h["contacts/normal_force"][()], axis=1)
                check(np.allclose(fn, ref, rtol=1e-12, atol=0), tag + ": state %d: normal forces differ" % k)
                # each line joins particle 1 to the periodic image of particle 2: its length is the branch
                # (at most R1 + R2, up to the motion of one time step: a state's contacts are those of
                # its last force evaluation, its positions one step later; a wrong image would be off
                # by a cell length)
                pts = vtk_to_numpy(c.GetPoints().GetData())
                lengths = np.linalg.norm(pts[1::2] - pts[0::2], axis=1)
                radius = dict(zip(soil["id"][()], soil["radius"][()]))
                rs = np.array([radius[a] + radius[b] for a, b in zip(h["contacts/id1"][()], h["contacts/id2"][()])])
                check(np.all(lengths <= rs * (1 + 1e-3)) and np.all(lengths > 0.5 * rs), tag + ": state %d: contact lines are not branches" % k)
            box = got.get("cell")
            check(box is not None and box.GetNumberOfCells() == 12, tag + ": state %d: no cell box of 12 edges" % k)
            if box is not None:
                bounds = box.GetBounds()
                edges = h["cell/edges"][()]
                check(np.allclose([bounds[1], bounds[3], bounds[5]], edges, rtol=1e-12), tag + ": state %d: box %s against edges %s" % (k, bounds, edges))


reader = XDMFReader(FileNames=[xmf])
check_reader(reader, "XDMF 2 reader")
check_reader(Xdmf3ReaderS(FileName=[xmf]), "XDMF 3 reader")

# the legacy VTK export carries the fluid force too
vtk = LegacyVTKReader(FileNames=[vtk_file])
vd = servermanager.Fetch(vtk)
with h5py.File(vtk_state, "r") as h:
    ff = h["particles/soil/fluid_force"][()]
arr = vd.GetPointData().GetArray("fluid_force")
check(arr is not None and np.allclose(vtk_to_numpy(arr), ff, rtol=1e-9, atol=1e-300), "VTK export: no or wrong fluid_force")

# a picture: spheres by fraction, force chains by normal force, the box
view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [640, 480]
view.ViewTime = float(len(states) - 1)
parts = ExtractBlock(Input=reader, Selectors=["/Root/particles"])
glyph = Glyph(Input=parts, GlyphType="Sphere")
glyph.ScaleArray = ["POINTS", "diameter"]
glyph.ScaleFactor = 1.0
glyph.GlyphMode = "All Points"
ColorBy(Show(glyph, view), ("POINTS", "fine"))
chains = Show(ExtractBlock(Input=reader, Selectors=["/Root/contacts"]), view)
ColorBy(chains, ("CELLS", "normal_force"))
Show(ExtractBlock(Input=reader, Selectors=["/Root/cell"]), view)
view.ResetCamera()
SaveScreenshot(png, view, ImageResolution=[640, 480])
# something drawn: at least a tenth of the picture differs from the background (spheres, not only lines)
from vtkmodules.vtkIOImage import vtkPNGReader
pr = vtkPNGReader()
pr.SetFileName(png)
pr.Update()
img = vtk_to_numpy(pr.GetOutput().GetPointData().GetScalars())
colours, counts = np.unique(img.reshape(len(img), -1), axis=0, return_counts=True)
drawn = 1 - counts.max() / counts.sum()
check(drawn > 0.1, "the picture is %.1f %% drawn" % (100 * drawn))

if failures:
    print("\n".join("FAIL: " + f for f in failures))
    sys.exit(1)
print("paraview: %d time steps checked" % len(states))
