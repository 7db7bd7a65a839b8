#!/usr/bin/env python3
"""Read a polydem ParaView collection with VTK's own reader and print it as JSON.

    python3 scripts/vtk_read.py DIR/polydem.pvd

For every file of the collection: its `timestep` and `part`, the points, the cells (each a
list of point indices: polygons for the grains, lines for the contacts) and every cell-data
array, as VTK's `vtkXMLPolyDataReader` decodes them. Floats are printed in Python's
shortest round-trip form, so the reader of the JSON gets VTK's doubles bit for bit.
Installs VTK's Python package (vtk==9.7.2, from PyPI) when it is missing.
"""

import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

VTK_VERSION = "9.7.2"

try:
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
except ImportError:
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", f"vtk=={VTK_VERSION}"], check=True)
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader


def cells(array):
    """The cells of a vtkCellArray as lists of point indices."""
    offsets = array.GetOffsetsArray()
    conn = array.GetConnectivityArray()
    bounds = [int(offsets.GetValue(k)) for k in range(offsets.GetNumberOfValues())]
    return [[int(conn.GetValue(i)) for i in range(a, b)] for a, b in zip(bounds, bounds[1:])]


def read(path):
    reader = vtkXMLPolyDataReader()
    errors = []
    reader.AddObserver("ErrorEvent", lambda obj, event: errors.append(event))
    reader.SetFileName(str(path))
    reader.Update()
    if errors or reader.GetErrorCode() != 0:
        raise SystemExit(f"{path}: VTK reported an error reading it")
    data = reader.GetOutput()
    points = data.GetPoints()
    n = data.GetNumberOfPoints()
    out = {
        "points": [list(points.GetPoint(k)) for k in range(n)] if n else [],
        "polys": cells(data.GetPolys()),
        "lines": cells(data.GetLines()),
        "cell_data": {},
    }
    cd = data.GetCellData()
    for a in range(cd.GetNumberOfArrays()):
        arr = cd.GetArray(a)
        comps = arr.GetNumberOfComponents()
        values = [arr.GetComponent(t, c) for t in range(arr.GetNumberOfTuples()) for c in range(comps)]
        out["cell_data"][arr.GetName()] = {"type": arr.GetDataTypeAsString(), "components": comps, "values": values}
    return out


def main():
    pvd = Path(sys.argv[1])
    files = []
    for ds in ET.parse(pvd).getroot().iter("DataSet"):
        entry = read(pvd.parent / ds.get("file"))
        entry.update(file=ds.get("file"), timestep=float(ds.get("timestep")), part=int(ds.get("part")))
        files.append(entry)
    json.dump({"vtk": VTK_VERSION, "files": files}, sys.stdout)


if __name__ == "__main__":
    main()
