"""Script run by ParaView's own ``pvpython`` to check a ``.pvd`` (used by tests and users).

Usage: ``pvpython slitflow/render/paraview/probe.py case.pvd`` (strip ``PYTHONPATH``,
``PYTHONHOME`` and ``VIRTUAL_ENV`` from the environment first). It may only use ParaView's
Python and the standard library (pvpython cannot import the venv). It prints one line
``RESULT {json}`` with the time values, the points per block at every time and the point-array
names of the first block; pvpython exits 0 even after reader errors, so callers must check it.
"""

import json
import sys


def main(path: str) -> None:
    from paraview.simple import PVDReader, servermanager

    reader = PVDReader(FileName=path)
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues)
    out = {"times": times, "points": [], "arrays": []}
    for t in times:
        reader.UpdatePipeline(t)
        data = servermanager.Fetch(reader)
        if data.IsA("vtkMultiBlockDataSet"):
            blocks = [data.GetBlock(i) for i in range(data.GetNumberOfBlocks())]
        else:
            blocks = [data]
        out["points"].append([b.GetNumberOfPoints() if b is not None else -1 for b in blocks])
        first = blocks[0] if blocks else None
        while first is not None and first.IsA("vtkMultiBlockDataSet"):  # part -> piece
            first = first.GetBlock(0) if first.GetNumberOfBlocks() else None
        if not out["arrays"] and first is not None:
            pd = first.GetPointData()
            out["arrays"] = [pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())]
    print("RESULT " + json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1])
