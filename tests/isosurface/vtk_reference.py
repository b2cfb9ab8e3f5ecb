#!/usr/bin/python3
"""VTK's iso-surface of a voxel grid, the peer the extraction is measured against.

usage: vtk_reference.py RAW NX NY NZ X0 Y0 Z0 DX DY DZ VALUE
RAW holds NX*NY*NZ float32 samples, x fastest (sample (i, j, k) at (X0 + i DX, ...)).
Prints one JSON line: vtkFlyingEdges3D's triangle count, total area and bounds.
"""
import json
import sys

import numpy
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkFiltersCore import vtkFlyingEdges3D


def main():
    raw = sys.argv[1]
    nx, ny, nz = (int(a) for a in sys.argv[2:5])
    origin = [float(a) for a in sys.argv[5:8]]
    spacing = [float(a) for a in sys.argv[8:11]]
    value = float(sys.argv[11])
    samples = numpy.fromfile(raw, dtype="<f4")
    if samples.size != nx * ny * nz:
        sys.exit(f"{raw}: {samples.size} samples, expected {nx * ny * nz}")
    image = vtkImageData()
    image.SetDimensions(nx, ny, nz)
    image.SetOrigin(*origin)
    image.SetSpacing(*spacing)
    image.GetPointData().SetScalars(numpy_to_vtk(samples, deep=True))
    fe = vtkFlyingEdges3D()
    fe.SetInputData(image)
    fe.SetValue(0, value)
    fe.ComputeNormalsOff()
    fe.Update()
    out = fe.GetOutput()
    tris = out.GetNumberOfCells()
    area = 0.0
    bounds = [0.0] * 6
    if tris > 0:
        p = vtk_to_numpy(out.GetPoints().GetData()).astype(numpy.float64)
        cells = vtk_to_numpy(out.GetPolys().GetConnectivityArray()).reshape(-1, 3)
        a, b, c = p[cells[:, 0]], p[cells[:, 1]], p[cells[:, 2]]
        area = float(0.5 * numpy.linalg.norm(numpy.cross(b - a, c - a), axis=1).sum())
        bounds = list(out.GetBounds())
    print(json.dumps({"triangles": tris, "area": area, "bounds": bounds}))


main()
