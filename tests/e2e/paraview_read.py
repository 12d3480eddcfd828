# Opens a drumseg sidecar with the reader ParaView picks for it and prints what it read, for
# tests/e2e/paraview.sh to check against h5dump of the run file:
#   reader NAME / times N / points N / arrays NAMES / z K VALUE / field NAME ROW COLUMN VALUE
# Usage: pvpython paraview_read.py SIDECAR SNAPSHOT_INDEX GRAIN_INDEX FIELD ROW COLUMN
import sys

from paraview import servermanager
from paraview.simple import OpenDataFile

sidecar, snapshot, grain, field, row, column = sys.argv[1:7]
snapshot, grain, row, column = int(snapshot), int(grain), int(row), int(column)

reader = OpenDataFile(sidecar)
if reader is None:
    sys.exit("paraview_read: ParaView found no reader for " + sidecar)
times = list(reader.TimestepValues)
print("reader", reader.GetXMLName())
print("times", len(times))
reader.UpdatePipeline(times[snapshot])
data = servermanager.Fetch(reader)


def leaves(block):
    if block is None:
        return
    if block.IsA("vtkMultiPieceDataSet"):
        for i in range(block.GetNumberOfPieces()):
            yield from leaves(block.GetPiece(i))
    elif block.IsA("vtkMultiBlockDataSet"):
        for i in range(block.GetNumberOfBlocks()):
            yield from leaves(block.GetBlock(i))
    else:
        yield block


grids = list(leaves(data))
grains = [b for b in grids if b.IsA("vtkUnstructuredGrid")]
fields = [b for b in grids if b.IsA("vtkRectilinearGrid")]
if len(grains) != 1 or len(fields) != 1:
    sys.exit("paraview_read: expected one point cloud and one field grid, read %d and %d" % (len(grains), len(fields)))
g, f = grains[0], fields[0]
print("points", g.GetNumberOfPoints(), "cells", g.GetNumberOfCells())
arrays = [g.GetPointData().GetArrayName(i) for i in range(g.GetPointData().GetNumberOfArrays())]
print("arrays", " ".join(sorted(arrays)))
print("z", grain, repr(g.GetPoint(grain)[2]))
nz = f.GetDimensions()[0]
values = f.GetPointData().GetArray(field)
if values is None:
    sys.exit("paraview_read: the field grid has no array " + field)
print("field", field, row, column, repr(values.GetValue(row * nz + column)))
