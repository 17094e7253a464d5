"""Wetted top of a plate from a 3D run's VTU snapshots (analysis helper, the same rule as
`src/probes/wetted.rs`): for a run that stopped before its end (the run itself writes
`plots/wetted_top_<t>.png` and `wetted_top.gif` only when it completes).

A top-face wall particle of the body is wet when a fluid particle lies within re = 2.1 l0 of it
and more than l0/2 above it; lateral strips: the outer 30 % of the top's width on each side,
central strip: the middle 30 %, a cell counting by the part of it a strip covers.

usage: python3 tools/wetted_from_vtu.py RUN_DIR [BODY_NAME=plate]
writes RUN_DIR/post/wetted_top_vtu.csv, RUN_DIR/post/wetted_top_<t>.png (times with a wet top,
one before and one after) and RUN_DIR/post/wetted_top.gif; prints u_shape_s.
"""
import os
import re
import sys
import xml.etree.ElementTree as ET

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from PIL import Image  # noqa: E402

STRIP = 0.3


def case_info(run, body_name):
    text = open(os.path.join(run, "case.toml")).read()
    l0 = float(re.search(r"^l0 = ([0-9.eE+-]+)", text, re.M).group(1))
    re_n = float(re.search(r"^re_number_density = ([0-9.eE+-]+)", text, re.M).group(1))
    names = re.findall(r'^\[\[solid\]\]\s*\nname = "([^"]+)"', text, re.M)
    return l0, re_n * l0, names.index(body_name) + 1


def overlap(a0, a1, b0, b1):
    return np.clip(np.minimum(a1, b1) - np.maximum(a0, b0), 0.0, None)


def main():
    run = sys.argv[1]
    body_name = sys.argv[2] if len(sys.argv) > 2 else "plate"
    l0, radius, body = case_info(run, body_name)
    pvd = ET.parse(os.path.join(run, "particles.pvd")).getroot()
    frames = [(float(d.get("timestep")), d.get("file")) for d in pvd.iter("DataSet")]
    out = os.path.join(run, "post")
    os.makedirs(out, exist_ok=True)
    rows, maps = [], []
    geom = None
    for t, f in frames:
        r = vtk.vtkXMLUnstructuredGridReader()
        r.SetFileName(os.path.join(run, f))
        r.Update()
        g = r.GetOutput()
        pos = vtk_to_numpy(g.GetPoints().GetData())
        kind = vtk_to_numpy(g.GetPointData().GetArray("kind"))
        bid = vtk_to_numpy(g.GetPointData().GetArray("body"))
        if geom is None:
            wall = (bid == body) & (kind == 1)
            ztop = pos[wall, 2].max()
            top = np.where(wall & (np.abs(pos[:, 2] - ztop) < 1e-6))[0]
            top = top[np.lexsort((pos[top, 1], pos[top, 0]))]
            y0, y1 = pos[top, 1].min() - 0.5 * l0, pos[top, 1].max() + 0.5 * l0
            x0, x1 = pos[top, 0].min() - 0.5 * l0, pos[top, 0].max() + 0.5 * l0
            w, yc = y1 - y0, 0.5 * (y0 + y1)
            strips = [y0 + STRIP * w, yc - 0.5 * STRIP * w, yc + 0.5 * STRIP * w, y1 - STRIP * w]
            a, b = pos[top, 1] - 0.5 * l0, pos[top, 1] + 0.5 * l0
            weights = np.stack(
                [
                    overlap(a, b, y0, strips[0]),
                    overlap(a, b, strips[1], strips[2]),
                    overlap(a, b, strips[3], y1),
                ],
                axis=1,
            ) / l0
            geom = (top, pos[top].copy(), ztop, (x0, x1, y0, y1), strips, weights)
        top, tp, ztop, face, strips, weights = geom
        fl = kind == 0
        box = (
            fl
            & (pos[:, 0] > face[0] - radius)
            & (pos[:, 0] < face[1] + radius)
            & (pos[:, 1] > face[2] - radius)
            & (pos[:, 1] < face[3] + radius)
            & (pos[:, 2] > ztop + 0.5 * l0)
            & (pos[:, 2] < ztop + radius)
        )
        fp = pos[box]
        wet = np.zeros(len(top), dtype=bool)
        if len(fp):
            d2 = ((tp[:, None, :] - fp[None, :, :]) ** 2).sum(axis=2)
            above = fp[None, :, 2] > tp[:, None, 2] + 0.5 * l0
            wet = ((d2 < radius * radius) & above).any(axis=1)
        fr = [wet.mean()] + [
            (weights[:, s] * wet).sum() / weights[:, s].sum() for s in range(3)
        ]
        rows.append((t, fr))
        maps.append(wet)
    with open(os.path.join(out, "wetted_top_vtu.csv"), "w") as fh:
        fh.write("time_s,top_fraction,lateral_y0_fraction,central_fraction,lateral_y1_fraction\n")
        for t, fr in rows:
            fh.write(f"{t:.6f}," + ",".join(f"{v:.6f}" for v in fr) + "\n")
    u = [t for t, f in rows if 0 < f[0] < 1 and f[1] > f[2] and f[3] > f[2]]
    print("u_shape_s", u[0] if u else None)
    print("max top fraction", max(f[0] for _, f in rows))
    wet_idx = [k for k, m in enumerate(maps) if m.any()]
    if not wet_idx:
        return
    top, tp, ztop, face, strips, weights = geom
    images = []
    for k in range(max(wet_idx[0] - 1, 0), min(wet_idx[-1] + 2, len(maps))):
        t, fr = rows[k]
        fig, ax = plt.subplots(figsize=(10, 10 * (face[3] - face[2]) / (face[1] - face[0]) + 1.2))
        col = np.where(maps[k][:, None], [[0.12, 0.39, 0.82]], [[0.88, 0.84, 0.75]])
        for (x, y, _), c in zip(tp, col):
            ax.add_patch(plt.Rectangle((x - 0.475 * l0, y - 0.475 * l0), 0.95 * l0, 0.95 * l0, color=c))
        for y in strips:
            ax.plot([face[0], face[1]], [y, y], color="0.3", lw=1.5)
        ax.set_xlim(face[0], face[1])
        ax.set_ylim(face[2], face[3])
        ax.set_aspect("equal")
        ax.set_xlabel("x (m), wave from the left")
        ax.set_ylabel("y (m)")
        ax.set_title(
            f"top of `{body_name}` from above, t = {t:.3f} s: wet top {100 * fr[0]:.0f} %, "
            f"strips y0 {100 * fr[1]:.0f} % / centre {100 * fr[2]:.0f} % / y1 {100 * fr[3]:.0f} %",
            fontsize=10,
        )
        path = os.path.join(out, f"wetted_top_{t:.3f}.png")
        fig.savefig(path, dpi=90, bbox_inches="tight")
        plt.close(fig)
        images.append(Image.open(path).convert("RGB"))
    size = images[0].size
    images = [im.resize(size) for im in images]
    images[0].save(
        os.path.join(out, "wetted_top.gif"), save_all=True, append_images=images[1:], duration=400, loop=0
    )


if __name__ == "__main__":
    main()
