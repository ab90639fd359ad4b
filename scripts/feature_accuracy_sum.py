#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Sums the six fitting_eval.json of feature_accuracy.sh: per type, overall, per scene.
Usage: feature_accuracy_sum.py DIR NAME"""
import json
import sys

TYPES = ["l_w", "a_w", "p_f", "p_F", "a_c", "r_c"]
REASONS = ["not_extracted", "merged", "noise", "other_type"]
d, name = sys.argv[1], sys.argv[2]
tot = {k: {t: 0 for t in TYPES} for k in ["truth", "correct", "wrong"] + REASONS}
scene = {}
for s in ["lab", "teaching", "parking"]:
    sc = [0, 0]
    for r in [1, 2]:
        e = json.load(open(f"{d}/{s}/{name}_{r}/fitting_eval.json"))
        for t in TYPES:
            for k in ["truth", "correct", "wrong"]:
                tot[k][t] += e[k][t]
            for k in REASONS:
                tot[k][t] += e["missed"][k][t]
            sc[0] += e["correct"][t]
            sc[1] += e["truth"][t]
    scene[s] = sc
cells = []
for t in TYPES:
    tr, c, w = tot["truth"][t], tot["correct"][t], tot["wrong"][t]
    miss = " / ".join(str(tot[k][t]) for k in REASONS)
    cells.append(f"{t} {100 * c / tr if tr else 0:.1f} % ({c}/{tr}, w {w}; miss {miss})")
T = sum(tot["truth"].values())
C = sum(tot["correct"].values())
W = sum(tot["wrong"].values())
print("\n".join(cells))
print(f"overall {100 * C / T:.1f} % ({C}/{T}), wrong {W}")
print("  ".join(f"{s} {100 * a / b:.1f} % ({a}/{b})" for s, (a, b) in scene.items()))
