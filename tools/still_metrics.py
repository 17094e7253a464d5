"""Still-tank metrics of a run folder: max speed at the end, hydrostatic slope and zero (analysis helper)."""
import sys, glob, json
import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy
run = sys.argv[1]
l0 = json.load(open(run + "/summary.json"))["l0"]
last = sorted(glob.glob(run + "/particles/*.vtu"))[-1]
r = vtk.vtkXMLUnstructuredGridReader(); r.SetFileName(last); r.Update()
g = r.GetOutput(); pd = g.GetPointData()
pos = vtk_to_numpy(g.GetPoints().GetData()); vel = vtk_to_numpy(pd.GetArray("velocity"))
p = vtk_to_numpy(pd.GetArray("pressure")); kind = vtk_to_numpy(pd.GetArray("kind")); surf = vtk_to_numpy(pd.GetArray("free_surface"))
f = kind == 0
sp = np.linalg.norm(vel[f], axis=1)
top = pos[f, 2].max()
m = f & (surf == 0) & (pos[:, 2] < top - 2 * l0) & (pos[:, 2] > 2 * l0) & (pos[:, 0] > 2 * l0) & (pos[:, 0] < pos[f, 0].max() - 2 * l0)
c = np.polyfit(pos[m, 2], p[m], 1)
print(f"{last}: max|v| {sp.max():.3e} rms {np.sqrt((sp**2).mean()):.2e} slope/rho g {-c[0]/9810:.4f} zero-top {(-c[1]/c[0]-top)/l0:+.2f} l0  zmin {pos[f,2].min():.4f}")
