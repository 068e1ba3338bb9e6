"""Run by ParaView's pvpython (tests/check_paraview.py starts it): pv_dump_xdmf.py XMF OUT.npz READER...

Opens XMF with each named ParaView reader (Xdmf3ReaderS, Xdmf3ReaderT, XDMFReader) and saves what
the reader gives at each of its time steps into OUT.npz, for check_paraview.py to compare with the
HDF5 files (pvpython need not have h5py): the time values, and per step and per grid (the leaves of
the multiblock or multipiece data set a step's spatial collection gives, in order) the points, the
cell types, the cells' connectivity and offsets, every point array; and the cells a Threshold of
the point field kind to 0 (the water) keeps over all grids. A reader that raises is recorded as
"<reader>:error"."""
import sys
import traceback

import numpy as np
from paraview import servermanager as sm
from paraview import simple
from vtkmodules.util.numpy_support import vtk_to_numpy


def arr(a):
    """A copy: vtk_to_numpy's view dies with the fetched data set."""
    return vtk_to_numpy(a).copy()


def leaves(d):
    """The data sets of d in order: d itself, or the leaves of a multiblock or multipiece tree."""
    if d is None:
        return []
    if d.IsA("vtkMultiPieceDataSet"):
        return [x for i in range(d.GetNumberOfPieces()) for x in leaves(d.GetPiece(i))]
    if d.IsA("vtkMultiBlockDataSet"):
        return [x for i in range(d.GetNumberOfBlocks()) for x in leaves(d.GetBlock(i))]
    return [d]


def datasets(proxy):
    out = leaves(sm.Fetch(proxy))
    if not out:
        raise RuntimeError("no data")
    return out


def dump(reader, xmf, out):
    if reader == "XDMFReader":
        r = simple.XDMFReader(FileNames=[xmf])
    else:
        r = getattr(simple, reader)(FileName=xmf)
    r.UpdatePipelineInformation()
    times = [float(t) for t in r.TimestepValues]
    out[f"{reader}:times"] = np.array(times)
    th = simple.Threshold(Input=r, Scalars=["POINTS", "kind"], LowerThreshold=0, UpperThreshold=0)
    for k, t in enumerate(times):
        r.UpdatePipeline(t)
        grids = datasets(r)
        out[f"{reader}:{k}:ngrids"] = np.array(len(grids))
        for b, d in enumerate(grids):
            p = f"{reader}:{k}:{b}:"
            out[p + "class"] = np.array(d.GetClassName())
            out[p + "points"] = arr(d.GetPoints().GetData()) if d.GetPoints() else np.zeros((0, 3))
            out[p + "ncells"] = np.array(d.GetNumberOfCells())
            out[p + "cell_types"] = arr(d.GetCellTypesArray()) if d.GetNumberOfCells() else np.zeros(0, np.uint8)
            out[p + "cell_connectivity"] = arr(d.GetCells().GetConnectivityArray())
            out[p + "cell_offsets"] = arr(d.GetCells().GetOffsetsArray())
            pd = d.GetPointData()
            names = [pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())]
            out[p + "arrays"] = np.array(names)
            for name in names:
                out[p + "array:" + name] = arr(pd.GetArray(name))
        th.UpdatePipeline(t)
        out[f"{reader}:{k}:threshold_water_cells"] = np.array(sum(x.GetNumberOfCells() for x in datasets(th)))


def main():
    xmf, path, readers = sys.argv[1], sys.argv[2], sys.argv[3:]
    out = {}
    for reader in readers:
        try:
            dump(reader, xmf, out)
        except Exception:
            out[f"{reader}:error"] = np.array(traceback.format_exc())
    np.savez(path, **out)


main()
