#!/usr/bin/env python3
"""The plate's figures over the members of a convergence study (`mps convergence
solitary-plate-2d --l0 ... --members N --out DIR`), as median [least, largest] per spacing:
first contact, the filtered Fz peak, the Fz impulse over 1.5-1.8 s and the mean filtered Fz over
1.60-1.75 s (trapezoids on the probe's own sample times), the reaction form at the Fz peak, the
top's wetting, the Fx peak and the crest at the 0.61 m gauge. The first contact is also given
against the theory's crest time at the 1.10 m gauge (the leading edge): the still water is
built in whole layers (0.112, 0.116 and 0.114 m deep at 8, 4 and 2 mm), and the wave's
arrival moves with that depth (the summary's `gauge_1.10_crest_time_theory_s`).

    python3 tools/force_ensemble.py DIR [DIR ...] [BODY]      (BODY: default "plate")

Several study folders (e.g. the coarse spacings of one study and the finest of another) are
tabulated together, spacing by spacing.
"""
import csv
import json
import pathlib
import statistics
import sys


def trapezoid(t, f, lo, hi):
    s = 0.0
    for k in range(1, len(t)):
        a, b = max(t[k - 1], lo), min(t[k], hi)
        if b <= a:
            continue
        # linear interpolation of f at a and b within the sample interval
        dt = t[k] - t[k - 1]
        fa = f[k - 1] + (f[k] - f[k - 1]) * (a - t[k - 1]) / dt
        fb = f[k - 1] + (f[k] - f[k - 1]) * (b - t[k - 1]) / dt
        s += 0.5 * (fa + fb) * (b - a)
    return s


def member_figures(run, body):
    ev = json.loads((run / "summary.json").read_text()).get("events", {})
    rows = [r for r in (run / "probes" / f"force_{body}.csv").read_text().splitlines() if not r.startswith("#")]
    head = rows[0].split(",")
    data = [list(map(float, r.split(","))) for r in rows[1:]]
    col = {name: [d[k] for d in data] for k, name in enumerate(head)}
    t = col["time_s"]
    fz = col["fz_N_per_m"]
    fzf = col["fz_N_per_m_filtered"]
    out = {
        "first contact (s)": ev.get("first_contact_s"),
        "first contact - theory's crest time at 1.10 m (s)": (
            ev["first_contact_s"] - ev["gauge_1.10_crest_time_theory_s"]
            if "first_contact_s" in ev and "gauge_1.10_crest_time_theory_s" in ev
            else None
        ),
        "Fz max, filtered (N/m)": ev.get("fz_max_N_per_m"),
        "Fz impulse 1.5-1.8 s (N s/m)": trapezoid(t, fz, 1.5, 1.8),
        "mean filtered Fz 1.60-1.75 s (N/m)": trapezoid(t, fzf, 1.60, 1.75) / 0.15,
        "reaction form / Fz at the Fz max": (
            ev["fz_reaction_at_fz_max_N_per_m"] / ev["fz_max_N_per_m"]
            if ev.get("fz_max_N_per_m")
            else None
        ),
        "top_wet (s)": ev.get("top_wet_s"),
        "Fx max, filtered (N/m)": ev.get("fx_max_N_per_m"),
        "crest at the 0.61 m gauge (m)": ev.get("gauge_0.61_crest_m"),
    }
    return out


def main():
    args = sys.argv[1:]
    studies = [pathlib.Path(a) for a in args if pathlib.Path(a).is_dir()]
    bodies = [a for a in args if not pathlib.Path(a).is_dir()]
    if not studies:
        sys.exit(__doc__)
    body = bodies[0] if bodies else "plate"
    spacings = sorted(
        (sp for study in studies for sp in study.glob("l0_*")), key=lambda p: -float(p.name[3:])
    )
    table = {}
    counts = []
    for sp in spacings:
        members = sorted(m for m in sp.glob("member_*") if (m / "summary.json").exists())
        if not members:
            members = [sp] if (sp / "summary.json").exists() else []
        figs = [member_figures(m, body) for m in members]
        counts.append((sp.name[3:], len(figs)))
        for f in figs:
            for k, v in f.items():
                table.setdefault(k, {}).setdefault(sp.name[3:], []).append(v)
    print("| figure | " + " | ".join(f"l0 = {h} m ({n} runs)" for h, n in counts) + " |")
    print("|---|" + "---|" * len(counts))
    for k, per in table.items():
        cells = []
        for h, _ in counts:
            vals = [v for v in per.get(h, []) if v is not None]
            missing = len(per.get(h, [])) - len(vals)
            if not vals:
                cells.append("none" if missing else "")
                continue
            fmt = (lambda v: f"{v:.4f}") if "(s)" in k else (lambda v: f"{v:.4g}")
            c = f"{fmt(statistics.median(vals))} [{fmt(min(vals))}, {fmt(max(vals))}]"
            if missing:
                c += f" ({missing} none)"
            cells.append(c)
        print(f"| {k} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
