#!/usr/bin/env python3
"""Reads isoscatter's .vtp files with VTK's own reader (vtkXMLPolyDataReader, the one
ParaView uses) and checks what ParaView needs: the point count, one vertex cell per point
(a point cloud) or the triangles (a mesh), and the Normals, radius and value arrays.

usage: vtk_check.py REPORT.json   (the report of `isoscatter extract ... --report`)
       vtk_check.py write DIR        (VTK writes .vtp and .vtu files in every encoding, for
                                      isoscatter's reader to read back: 1000 points each)
"""
import json
import sys

import types

# Only the modules needed (no rendering: `import vtk` would need libGL on a headless machine).
from vtkmodules import vtkCommonCore, vtkCommonDataModel, vtkIOXML

vtk = types.SimpleNamespace(
    vtkVersion=vtkCommonCore.vtkVersion,
    vtkPoints=vtkCommonCore.vtkPoints,
    vtkFloatArray=vtkCommonCore.vtkFloatArray,
    vtkPolyData=vtkCommonDataModel.vtkPolyData,
    vtkUnstructuredGrid=vtkCommonDataModel.vtkUnstructuredGrid,
    vtkXMLPolyDataReader=vtkIOXML.vtkXMLPolyDataReader,
    vtkXMLPolyDataWriter=vtkIOXML.vtkXMLPolyDataWriter,
    vtkXMLUnstructuredGridWriter=vtkIOXML.vtkXMLUnstructuredGridWriter,
)


def check(path, points, cells, kind):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        sys.exit(f"{path}: VTK could not read it (error {r.GetErrorCode()})")
    pd = r.GetOutput()
    got = {
        "points": pd.GetNumberOfPoints(),
        "verts": pd.GetNumberOfVerts(),
        "polys": pd.GetNumberOfPolys(),
    }
    arrays = {}
    data = pd.GetPointData()
    for i in range(data.GetNumberOfArrays()):
        a = data.GetArray(i)
        arrays[a.GetName()] = (a.GetNumberOfComponents(), a.GetNumberOfTuples(), a.GetDataTypeAsString())
    print(f"{path}: {got['points']} points, {got['verts']} vertex cells, {got['polys']} polygons; "
          f"arrays {arrays}; points {pd.GetPoints().GetData().GetDataTypeAsString()}")
    assert got["points"] == points, (got, points)
    assert got[kind] == cells, (got, kind, cells)
    for name, comps in [("Normals", 3), ("radius", 1), ("value", 1)]:
        assert name in arrays, (name, arrays)
        assert arrays[name][:2] == (comps, points), (name, arrays[name])
    assert data.GetNormals() is not None, "Normals is the point data's normals attribute"
    assert data.GetScalars() is not None and data.GetScalars().GetName() == "value"
    if kind == "polys":
        cells_ok = all(pd.GetCell(k).GetNumberOfPoints() == 3 for k in range(min(cells, 1000)))
        assert cells_ok, "triangles"
    bounds = pd.GetBounds()
    print(f"  bounds {tuple(round(b, 4) for b in bounds)}")


def write(folder):
    """VTK's writers in each of their modes: ascii, inline base64, appended raw and base64,
    zlib-compressed (their default) or not, UInt32 or UInt64 headers."""
    import math
    pts = vtk.vtkPoints()
    pts.SetDataTypeToDouble()
    rho = vtk.vtkFloatArray()
    rho.SetName("rho")
    for i in range(1000):
        x, y, z = (i % 10) / 9, (i // 10 % 10) / 9, (i // 100) / 9
        pts.InsertNextPoint(x, y, z)
        rho.InsertNextValue(math.sqrt((x - .5) ** 2 + (y - .5) ** 2 + (z - .5) ** 2))
    poly = vtk.vtkPolyData()
    poly.SetPoints(pts)
    poly.GetPointData().AddArray(rho)
    grid = vtk.vtkUnstructuredGrid()
    grid.SetPoints(pts)
    grid.GetPointData().AddArray(rho)
    for data, writer, ext in [(poly, vtk.vtkXMLPolyDataWriter, "vtp"),
                              (grid, vtk.vtkXMLUnstructuredGridWriter, "vtu")]:
        for mode in ["ascii", "binary", "appended-raw", "appended-base64"]:
            for comp in ["zlib", "none"]:
                for header in [32, 64]:
                    w = writer()
                    w.SetInputData(data)
                    if mode == "ascii":
                        w.SetDataModeToAscii()
                    elif mode == "binary":
                        w.SetDataModeToBinary()
                    else:
                        w.SetDataModeToAppended()
                        w.SetEncodeAppendedData(mode == "appended-base64")
                    if comp == "none":
                        w.SetCompressorTypeToNone()
                    else:
                        w.SetCompressorTypeToZLib()
                    w.SetHeaderTypeToUInt32() if header == 32 else w.SetHeaderTypeToUInt64()
                    name = f"{folder}/{mode}-{comp}-{header}.{ext}"
                    w.SetFileName(name)
                    assert w.Write() == 1, name
                    print(name)


def main():
    if sys.argv[1] == "write":
        return write(sys.argv[2])
    report = json.load(open(sys.argv[1]))
    for out in report["outputs"]:
        check(out["path"], out["points"], out["points"], "verts")
        if "mesh" in out:
            check(out["mesh"], out["points"], out["triangles"], "polys")
    print(f"vtk {vtk.vtkVersion.GetVTKVersion()}: all checks passed")


if __name__ == "__main__":
    main()
