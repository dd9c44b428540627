"""Run by ParaView's pvpython: open a fields ``.pvd`` and print its times, cells and cell
arrays as one ``RESULT {json}`` line (ParaView's Python and the standard library only)."""

import json
import sys


def main(path: str) -> None:
    from paraview.simple import PVDReader, servermanager

    reader = PVDReader(FileName=path)
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues)
    out = {"times": times, "cells": [], "arrays": {}, "ranges": {}}
    for t in times:
        reader.UpdatePipeline(t)
        data = servermanager.Fetch(reader)
        out["cells"].append(data.GetNumberOfCells())
        cd = data.GetCellData()
        for i in range(cd.GetNumberOfArrays()):
            arr = cd.GetArray(i)
            out["arrays"][arr.GetName()] = arr.GetNumberOfComponents()
            out["ranges"][arr.GetName()] = list(arr.GetRange(-1))
    print("RESULT " + json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1])
