"""The peer of `skelmorph tube` as a pipeline engineer would write it with VTK (Debian's
python3-vtk9), a whole process for bench/bench_process.cpp: read an .xyz polyline, sweep a
tube with vtkTubeFilter (flat caps), triangulate (vtkTriangleFilter) and write binary PLY
(vtkPLYWriter) or OBJ (vtkOBJWriter) by the output's extension.

    python3 peer_vtk_tube.py CURVE.xyz RADIUS SIDES OUT.ply|OUT.obj

The modules are imported one by one (vtkmodules, not the whole `vtk` package) and the points
go through numpy, as a careful user would write it: the peer is not slowed by its script.
"""
import sys

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
from vtkmodules.vtkFiltersCore import vtkTriangleFilter, vtkTubeFilter


def main(curve, radius, sides, out):
    xyz = np.loadtxt(curve, comments="#", usecols=(0, 1, 2), dtype=np.float64)
    points = vtkPoints()
    points.SetData(numpy_to_vtk(xyz, deep=True))
    n = len(xyz)
    cells = vtkCellArray()
    cells.SetCells(1, numpy_to_vtkIdTypeArray(np.concatenate([[n], np.arange(n)]), deep=True))
    poly = vtkPolyData()
    poly.SetPoints(points)
    poly.SetLines(cells)
    tube = vtkTubeFilter()
    tube.SetInputData(poly)
    tube.SetRadius(float(radius))
    tube.SetNumberOfSides(int(sides))
    tube.CappingOn()
    triangles = vtkTriangleFilter()
    triangles.SetInputConnection(tube.GetOutputPort())
    if out.endswith(".obj"):
        from vtkmodules.vtkIOGeometry import vtkOBJWriter
        writer = vtkOBJWriter()
    else:
        from vtkmodules.vtkIOPLY import vtkPLYWriter
        writer = vtkPLYWriter()
        writer.SetFileTypeToBinary()
    writer.SetInputConnection(triangles.GetOutputPort())
    writer.SetFileName(out)
    if writer.Write() != 1:
        sys.exit(f"cannot write {out}")


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    main(*sys.argv[1:])
