#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Prints the demo's summary table from the metrics.json / timing.json files of its runs.
Usage: demo_summary.py NAME=RUN_DIR [NAME=RUN_DIR ...] (RUN_DIR holds metrics.json, timing.json)."""
import json
import os
import sys


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def fmt(v, unit="", digits=3):
    return "-" if v is None else f"{v:.{digits}f}{unit}"


rows = []
for arg in sys.argv[1:]:
    name, run = arg.split("=", 1)
    m, t = load(os.path.join(run, "metrics.json")), load(os.path.join(run, "timing.json"))
    if m is None:
        rows.append((name, "no metrics", "", "", "", "", "", run))
        continue
    merged = [p for p in m["pairs"] if p["merged"] and p["true_overlaps"] > 0]
    err = "-" if not m["pairs"] else (
        "not merged" if not merged else ", ".join(
            f"{p['translation_error_m'] * 100:.1f} cm / {p['rotation_error_deg']:.2f} deg"
            for p in merged))
    rows.append((name, err, f"{m['false_merges']}/{m['missed_merges']}",
                 fmt(m["end_point_error_m"], " m"), fmt(m["relative_accuracy_pct"], " %"),
                 fmt(m["ate_rmse_m"], " m"),
                 fmt(t and t.get("wall_to_global_map"), " s", 1),
                 os.path.join(run, "report.html")))
head = ("run", "error at the overlap", "false/missed", "end point", "relative acc.", "ATE",
        "wall time", "report")
widths = [max(len(str(r[i])) for r in rows + [head]) for i in range(len(head))]
for r in [head] + rows:
    print("  ".join(str(c).ljust(w) for c, w in zip(r, widths)))
