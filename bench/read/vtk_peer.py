#!/usr/bin/env python3
"""Peer for cfdtiles-bench-read: VTK's vtkOpenFOAMReader (Debian python3-vtk9) on the same case.

usage: vtk_peer.py CASE [--centres]

Reads the internal mesh and every cell field of the latest time, as ParaView would, and prints
cells/s and peak RSS in the same form as cfdtiles-bench-read. --centres also runs
vtkCellCenters (VTK's centres are vertex averages, not OpenFOAM's); without it, the reader
alone is the peer's figure. Writes CASE/case.foam, the empty file vtkOpenFOAMReader opens a
case by.
"""
import os
import resource
import sys
import time

try:
    import vtk
except ImportError:
    print("vtk: python3-vtk9 is not installed (apt-get install python3-vtk9)", file=sys.stderr)
    sys.exit(3)


def main():
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    case = sys.argv[1]
    foam = os.path.join(case, "case.foam")
    open(foam, "a").close()
    t0 = time.perf_counter()
    r = vtk.vtkOpenFOAMReader()
    r.SetFileName(foam)
    r.UpdateInformation()
    r.SetCreateCellToPoint(0)
    r.DecomposePolyhedraOff()
    r.EnableAllCellArrays()
    for i in range(r.GetNumberOfPatchArrays()):
        name = r.GetPatchArrayName(i)
        r.SetPatchArrayStatus(name, 1 if name == "internalMesh" else 0)
    times = r.GetTimeValues()
    if times is not None and times.GetNumberOfTuples() > 0:
        r.UpdateTimeStep(times.GetValue(times.GetNumberOfTuples() - 1))
    r.Update()
    t_read = time.perf_counter() - t0
    out = r.GetOutput()
    mesh = out.GetBlock(0)
    cells = mesh.GetNumberOfCells()
    arrays = [mesh.GetCellData().GetArrayName(i) for i in range(mesh.GetCellData().GetNumberOfArrays())]
    print(f"vtk case    {case} ({len(arrays)} cell arrays: {', '.join(arrays)})")
    print(f"vtk read    {t_read:.3f} s  ({cells / t_read / 1e6:.2f} M cells/s, {cells} cells)")
    if "--centres" in sys.argv:
        t1 = time.perf_counter()
        cc = vtk.vtkCellCenters()
        cc.SetInputData(mesh)
        cc.Update()
        t_cc = time.perf_counter() - t1
        total = t_read + t_cc
        print(f"vtk centres {t_cc:.3f} s  (total {cells / total / 1e6:.2f} M cells/s incl. vertex-average centres)")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"vtk peak RSS {rss:.0f} MiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
