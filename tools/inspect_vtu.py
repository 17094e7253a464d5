"""Print where the fastest fluid particles of a VTU snapshot are (analysis helper)."""
import sys
import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

r = vtk.vtkXMLUnstructuredGridReader()
r.SetFileName(sys.argv[1])
r.Update()
g = r.GetOutput()
pd = g.GetPointData()
pos = vtk_to_numpy(g.GetPoints().GetData())
vel = vtk_to_numpy(pd.GetArray("velocity"))
p = vtk_to_numpy(pd.GetArray("pressure"))
kind = vtk_to_numpy(pd.GetArray("kind"))
surf = vtk_to_numpy(pd.GetArray("free_surface"))
f = kind == 0
sp = np.linalg.norm(vel, axis=1)
idx = np.argsort(-sp * f)[:10]
for i in idx:
    print(f"x={pos[i,0]:.4f} z={pos[i,2]:.4f} |v|={sp[i]:.4e} v=({vel[i,0]:.2e},{vel[i,2]:.2e}) p={p[i]:.1f} surf={surf[i]}")
zs = pos[f, 2]
print("fluid z range", zs.min(), zs.max(), "speed rms", np.sqrt((sp[f] ** 2).mean()))
# hydrostatic fit on interior fluid
top = zs.max()
m = f & (surf == 0) & (pos[:, 2] < top - 2 * 0.005) & (pos[:, 2] > 0.01)
A = np.vstack([pos[m, 2], np.ones(m.sum())]).T
c = np.linalg.lstsq(A, p[m], rcond=None)[0]
print("slope/rho g", -c[0] / 9810.0, "zero at", -c[1] / c[0], "top particle", top)
