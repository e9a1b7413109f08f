# Run by pvpython (tests/shape/paraview_check.sh): ParaView's XDMF3 reader must see every body of
# every snapshot as one VTK polyhedron cell (type 42) whose volume, as VTK computes it from the
# faces, is the stored volume_m3, and the spheres as points. Exit 1 with the reason otherwise.
import sys

import paraview.servermanager as sm
from paraview.simple import CellSize, Xdmf3ReaderS

path, want_bodies, want_spheres = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
reader = Xdmf3ReaderS(FileName=[path])
reader.UpdatePipelineInformation()
times = list(reader.TimestepValues)
if len(times) < 2:
    sys.exit(f"expected several snapshots, the reader sees {len(times)}")
size = CellSize(Input=reader)
size.ComputeVolume = 1
worst = 0.0
for t in times:
    size.UpdatePipeline(t)
    data = sm.Fetch(size)
    bodies = spheres = 0
    it = data.NewIterator()
    it.InitTraversal()
    while not it.IsDoneWithTraversal():
        block = it.GetCurrentDataObject()
        n = block.GetNumberOfCells()
        if n and block.GetCellType(0) == 42:
            if any(block.GetCellType(i) != 42 for i in range(n)):
                sys.exit(f"t = {t}: a polyhedra cell is not a VTK polyhedron")
            vtk_volume = block.GetCellData().GetArray("Volume")
            stored = block.GetCellData().GetArray("volume_m3")
            if stored is None:
                sys.exit(f"t = {t}: no volume_m3 cell attribute")
            for i in range(n):
                worst = max(worst, abs(vtk_volume.GetValue(i) - stored.GetValue(i)) / stored.GetValue(i))
            bodies += n
        else:
            spheres += block.GetNumberOfPoints()
        it.GoToNextItem()
    if bodies != want_bodies or spheres != want_spheres:
        sys.exit(f"t = {t}: ParaView sees {bodies} polyhedra and {spheres} sphere points, "
                 f"expected {want_bodies} and {want_spheres}")
if worst > 1e-9:
    sys.exit(f"VTK's cell volume differs from volume_m3 by {worst:.3e} (relative)")
print(f"ParaView: {len(times)} snapshots, {want_bodies} polyhedron cells and {want_spheres} sphere "
      f"points each, cell volumes = volume_m3 to {worst:.1e}")
