#!/usr/bin/python3
"""Reads sphfem's VTU/PVD output back with VTK's own reader and compares it with
the expectations the writer recorded.

usage: read_vtu.py EXPECTED_JSON FILE...   (FILE: .vtu or .pvd)

EXPECTED_JSON = {"files": {rel_path: {"points", "cells", "point_fields": {name: comps},
"cell_fields": {...}, "values": [[array, item, component, value], ...],
optional "cell_type", "cell_nodes": [[cell, [node ids]]], "cell_volume" (each cell's
volume as VTK computes it, which is positive only in VTK's node order)}},
"pvd": {rel_path: [[t, file]]}}
with paths relative to the folder of EXPECTED_JSON. A .pvd is parsed with
xml.etree (plain VTK has no PVD reader) and every file it lists is checked.
Exit code 0 when everything matches, 1 otherwise.
"""
import json
import os
import sys
import xml.etree.ElementTree as ET

import vtk
from vtk.util.numpy_support import vtk_to_numpy

errors = []


def fail(msg):
    errors.append(msg)
    print("MISMATCH:", msg)


def check_vtu(path, exp):
    if not os.path.isfile(path):
        fail(f"{path}: missing")
        return
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        fail(f"{path}: VTK reader error code {r.GetErrorCode()}")
    g = r.GetOutput()
    if g.GetNumberOfPoints() != exp["points"]:
        fail(f"{path}: {g.GetNumberOfPoints()} points, expected {exp['points']}")
    if g.GetNumberOfCells() != exp["cells"]:
        fail(f"{path}: {g.GetNumberOfCells()} cells, expected {exp['cells']}")
    if "cell_type" in exp:
        for c in range(g.GetNumberOfCells()):
            if g.GetCellType(c) != exp["cell_type"]:
                fail(f"{path}: cell {c} has type {g.GetCellType(c)}, expected {exp['cell_type']}")
                break
    for c, nodes in exp.get("cell_nodes", []):
        ids = g.GetCell(c).GetPointIds()
        got = [ids.GetId(k) for k in range(ids.GetNumberOfIds())]
        if got != nodes:
            fail(f"{path}: cell {c} nodes {got}, expected {nodes}")
    if "cell_volume" in exp:
        q = vtk.vtkMeshQuality()
        q.SetInputData(g)
        q.SetHexQualityMeasureToVolume()
        q.Update()
        vol = vtk_to_numpy(q.GetOutput().GetCellData().GetArray("Quality"))
        for c, v in enumerate(vol):
            if abs(v - exp["cell_volume"]) > 1e-12:
                fail(f"{path}: cell {c} has VTK volume {v}, expected {exp['cell_volume']}")
                break
    arrays = {}
    for kind, data in (("point_fields", g.GetPointData()), ("cell_fields", g.GetCellData())):
        names = {data.GetArrayName(k) for k in range(data.GetNumberOfArrays())}
        if names != set(exp[kind]):
            fail(f"{path}: {kind} {sorted(names)}, expected {sorted(exp[kind])}")
        for name, comps in exp[kind].items():
            a = data.GetArray(name)
            if a is None:
                continue
            if a.GetNumberOfComponents() != comps:
                fail(f"{path}: {name} has {a.GetNumberOfComponents()} components, expected {comps}")
            arrays[name] = vtk_to_numpy(a).reshape(a.GetNumberOfTuples(), a.GetNumberOfComponents())
    pts = g.GetPoints()
    if pts is not None and g.GetNumberOfPoints() > 0:
        arrays["Points"] = vtk_to_numpy(pts.GetData()).reshape(-1, 3)
    for name, item, comp, value in exp["values"]:
        if name not in arrays:
            fail(f"{path}: no array {name}")
            continue
        got = float(arrays[name][item, comp])
        if abs(got - value) > 1e-12 * max(1.0, abs(value)):
            fail(f"{path}: {name}[{item}][{comp}] = {got}, expected {value}")


def check_pvd(path, exp_frames, exp_files, root):
    tree = ET.parse(path)
    if tree.getroot().get("type") != "Collection":
        fail(f"{path}: VTKFile type is not Collection")
    sets = tree.getroot().findall("./Collection/DataSet")
    got = [(float(d.get("timestep")), d.get("file")) for d in sets]
    want = [(float(t), f) for t, f in exp_frames]
    if len(got) != len(want):
        fail(f"{path}: {len(got)} frames, expected {len(want)}")
    for (tg, fg), (tw, fw) in zip(got, want):
        if abs(tg - tw) > 1e-12 or fg != fw:
            fail(f"{path}: frame ({tg}, {fg}), expected ({tw}, {fw})")
    base = os.path.dirname(os.path.abspath(path))
    for _, f in got:
        full = os.path.join(base, f)
        rel = os.path.relpath(full, root)
        if rel not in exp_files:
            fail(f"{path}: lists {f}, which the writer did not record")
            continue
        check_vtu(full, exp_files[rel])


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    with open(argv[1]) as fh:
        exp = json.load(fh)
    root = os.path.dirname(os.path.abspath(argv[1]))
    for f in argv[2:]:
        rel = os.path.relpath(os.path.abspath(f), root)
        if f.endswith(".pvd"):
            if rel not in exp["pvd"]:
                fail(f"{f}: no expectation recorded")
                continue
            check_pvd(f, exp["pvd"][rel], exp["files"], root)
        else:
            if rel not in exp["files"]:
                fail(f"{f}: no expectation recorded")
                continue
            check_vtu(f, exp["files"][rel])
    if errors:
        print(f"{len(errors)} mismatch(es)")
        return 1
    print("all VTU/PVD files read back by VTK match")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
