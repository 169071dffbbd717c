"""Reads back, with VTK's own parallel reader, the frames that 08_mpi_dam_break
wrote on several ranks: every .pvtu in the .pvd series holds one piece per rank,
the pieces together hold every particle once (ids 0 .. N-1), each particle's
`rank` field names the piece it came from, and the frame times increase.
usage: read_pvtu.py OUT_DIR RANKS"""
import csv
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPUnstructuredGridReader, vtkXMLUnstructuredGridReader

out, ranks = sys.argv[1], int(sys.argv[2])
with open(os.path.join(out, "scaling.csv")) as f:
    row = next(csv.DictReader(f))
n = int(row["particles"])
series = ET.parse(os.path.join(out, "particles.pvd")).getroot()
frames = [(float(d.get("timestep")), d.get("file")) for d in series.iter("DataSet")]
assert len(frames) >= 2, f"expected at least two frames, got {len(frames)}"
times = [t for t, _ in frames]
assert all(b > a for a, b in zip(times, times[1:])), f"frame times do not increase: {times}"
for t, name in frames:
    path = os.path.join(out, name)
    pieces = [p.get("Source") for p in ET.parse(path).getroot().iter("Piece")]
    assert len(pieces) == ranks, f"{name}: {len(pieces)} pieces for {ranks} ranks"
    reader = vtkXMLPUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    assert grid.GetNumberOfPoints() == n, f"{name}: {grid.GetNumberOfPoints()} points, expected {n}"
    ids = np.sort(vtk_to_numpy(grid.GetPointData().GetArray("id")).astype(np.int64))
    assert np.array_equal(ids, np.arange(n)), f"{name}: the ids are not 0..{n - 1} once each"
    for q, piece in enumerate(pieces):
        r = vtkXMLUnstructuredGridReader()
        r.SetFileName(os.path.join(os.path.dirname(path), piece))
        r.Update()
        rank = vtk_to_numpy(r.GetOutput().GetPointData().GetArray("rank"))
        assert rank.size > 0 and np.all(rank == q), f"{piece}: rank field is not {q} throughout"
print(f"read_pvtu: {len(frames)} frames, {ranks} pieces each, {n} particles once each")
