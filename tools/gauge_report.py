#!/usr/bin/env python3
"""Crest height, crest time and half-height duration of every gauge of a run folder, beside the
summary's theory times: python3 tools/gauge_report.py RUN_DIR"""
import csv, json, sys, pathlib, math

run = pathlib.Path(sys.argv[1])
summary = json.loads((run / "summary.json").read_text())
ev = summary.get("events", {})
for f in sorted((run / "probes").glob("gauge*.csv")):
    rows = list(csv.DictReader(open(f)))
    t = [float(r["time_s"]) for r in rows]
    e = [float(r["eta_m"]) for r in rows]
    k = max(range(len(e)), key=lambda i: e[i])
    name = f.stem
    print(f"{name}: max sample {e[k]:.5f} m at {t[k]:.3f} s;",
          "crest", ev.get(name + "_crest_m"), "at", ev.get(name + "_crest_time_s"),
          "theory time", ev.get(name + "_crest_time_theory_s"),
          "half-height duration", ev.get(name + "_half_height_duration_s"))
