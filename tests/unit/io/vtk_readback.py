#!/usr/bin/env python3
"""Reads back every VTK file unit_io_vtk and unit_io_corruption wrote with the real VTK readers (Debian python3-vtk9)
and checks what ParaView would see: extents, origin, spacing, array names, types and values,
points, and the .pvd series. Run by ctest after both (fixture vtk_files)."""
import glob
import math
import os
import sys
import tempfile
import xml.etree.ElementTree as ET

import vtk
from vtk.util.numpy_support import vtk_to_numpy

folder = sys.argv[1] if len(sys.argv) > 1 else os.path.join(tempfile.gettempdir(), "mrfluid_unit_io_vtk")
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


class Errors(vtk.vtkOutputWindow):  # every VTK error or warning fails the test
    def DisplayText(self, text):
        failures.append("VTK: " + text.strip())

    DisplayErrorText = DisplayWarningText = DisplayGenericWarningText = DisplayText


vtk.vtkOutputWindow.SetInstance(Errors())


def read(path, reader_type):
    r = reader_type()
    r.SetFileName(path)
    if not r.GetExecutive().Update():  # a file VTK cannot parse fails, not passes empty
        failures.append(f"VTK cannot read {path}")
    return r.GetOutput()


def arrays(data):
    pd = data.GetPointData()
    return {pd.GetArrayName(k): pd.GetArray(k) for k in range(pd.GetNumberOfArrays())}


files = sorted(f for f in glob.glob(os.path.join(folder, "*.vt[ip]")) if os.path.isfile(f))
check(len(files) >= 8, f"expected the unit test's files in {folder}, found {len(files)}")
for path in files:  # every file: readable, and every array holds one tuple per point
    d = read(path, vtk.vtkXMLImageDataReader if path.endswith(".vti") else vtk.vtkXMLPolyDataReader)
    for name, a in arrays(d).items():
        check(a.GetNumberOfTuples() == d.GetNumberOfPoints(), f"{path}: {name} has {a.GetNumberOfTuples()} tuples")

for enc in ("ascii", "binary"):  # the 2D image of test_vtk.cpp, value by value
    d = read(os.path.join(folder, f"grid2d_{enc}.vti"), vtk.vtkXMLImageDataReader)
    check(d.GetDimensions() == (4, 3, 1), f"grid2d_{enc}: dimensions {d.GetDimensions()}")
    check(d.GetOrigin() == (0.5, -1.0, 0.0), f"grid2d_{enc}: origin {d.GetOrigin()}")
    check(d.GetSpacing() == (0.25, 0.25, 0.25), f"grid2d_{enc}: spacing {d.GetSpacing()}")
    a = arrays(d)
    if set(a) != {"density", "velocity", "flag", "xy"}:
        check(False, f"grid2d_{enc}: arrays {sorted(a)}")
        continue
    rho, u, flag, xy = (vtk_to_numpy(a[k]) for k in ("density", "velocity", "flag", "xy"))
    check(a["velocity"].GetDataTypeAsString() == "float", f"grid2d_{enc}: velocity is {a['velocity'].GetDataTypeAsString()}")
    for j in range(3):
        for i in range(4):
            n = i + 4 * j
            check(rho[n] == 1.0 + 0.1 * n + 1e-13, f"grid2d_{enc}: density[{n}] = {rho[n]!r}")
            check(tuple(u[n]) == (0.5 * i, -0.25 * j, 0.0), f"grid2d_{enc}: velocity[{n}] = {tuple(u[n])}")
            check(flag[n] == 10 * j + i, f"grid2d_{enc}: flag[{n}] = {flag[n]}")
            check(tuple(xy[n]) == (i, j, 0.0), f"grid2d_{enc}: xy[{n}] = {tuple(xy[n])}")
            x = d.GetPoint(n)  # the point VTK places there: origin + index x spacing
            check(x == (0.5 + 0.25 * i, -1.0 + 0.25 * j, 0.0), f"grid2d_{enc}: point {n} at {x}")

for enc in ("ascii", "binary"):  # the 2D particles: 5 points padded with z = 0
    d = read(os.path.join(folder, f"particles_{enc}.vtp"), vtk.vtkXMLPolyDataReader)
    check(d.GetNumberOfPoints() == 5, f"particles_{enc}: {d.GetNumberOfPoints()} points")
    r = vtk_to_numpy(arrays(d)["radius"])
    for k in range(d.GetNumberOfPoints()):
        check(d.GetPoint(k) == (1.0 * k, 2.0 * k, 0.0), f"particles_{enc}: point {k} at {d.GetPoint(k)}")
        check(math.isclose(r[k], 1.5e-6 + 1e-7 * k, rel_tol=1e-15), f"particles_{enc}: radius[{k}] = {r[k]}")

labelled = read(os.path.join(folder, "particle_set_2d_chain.vtp"), vtk.vtkXMLPolyDataReader)
chain = arrays(labelled).get("chain")
check(chain is not None and list(vtk_to_numpy(chain)) == [0, -1], "particle_set_2d_chain.vtp: chain labels")

a3 = {e: read(os.path.join(folder, f"grid3d_{e}.vti"), vtk.vtkXMLImageDataReader) for e in ("ascii", "binary")}
for name, arr in arrays(a3["ascii"]).items():  # ascii keeps every digit: the two encodings agree
    other = arrays(a3["binary"])[name]
    check((vtk_to_numpy(arr) == vtk_to_numpy(other)).all(), f"grid3d: {name} differs between ascii and binary")
lattice = read(os.path.join(folder, "lattice.vti"), vtk.vtkXMLImageDataReader)
check(lattice.GetOrigin()[:2] == (0.25, 0.25), f"lattice.vti: origin {lattice.GetOrigin()} (node i at (i + 1/2) h)")
check(read(os.path.join(folder, "empty.vtp"), vtk.vtkXMLPolyDataReader).GetNumberOfPoints() == 0, "empty.vtp")

# the image unit_io_corruption writes (test_io_bad_input.cpp: written atomically, values 1..4)
atomic = read(os.path.join(os.path.dirname(folder), "mrfluid_test_atomic", "a.vti"), vtk.vtkXMLImageDataReader)
check(atomic.GetDimensions() == (2, 2, 1), f"mrfluid_test_atomic/a.vti: dimensions {atomic.GetDimensions()}")
s_values = arrays(atomic).get("s")
check(s_values is not None and list(vtk_to_numpy(s_values)) == [1, 2, 3, 4], "mrfluid_test_atomic/a.vti: values")

series = ET.parse(os.path.join(folder, "series.pvd")).getroot()  # ParaView's collection format
check(series.get("type") == "Collection", "series.pvd: not a Collection")
steps = [(float(s.get("timestep")), s.get("file")) for s in series.iter("DataSet")]
check(steps == [(0.0, "fluid_0.vti"), (2.5e-9, "fluid_1.vti")], f"series.pvd: {steps}")

for f in failures:
    print("FAIL:", f)
print(f"vtk_readback: {len(files)} files read with VTK {vtk.vtkVersion.GetVTKVersion()}, {len(failures)} failures")
sys.exit(1 if failures else 0)
