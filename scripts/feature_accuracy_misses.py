#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Tallies the missed truth items of feature_accuracy.sh's six fitting_eval.json files by scene,
type, reason and structure (trailing digits of the id folded into '*'), largest first, with up to
six examples each (r<robot>k<keyframe index>:<id>[segments]).
Usage: feature_accuracy_misses.py DIR NAME [TYPE,TYPE...]"""
import collections
import json
import re
import sys

d, name = sys.argv[1], sys.argv[2]
types = sys.argv[3].split(",") if len(sys.argv) > 3 else None
count = collections.Counter()
examples = collections.defaultdict(list)
for s in ["lab", "teaching", "parking"]:
    for r in [1, 2]:
        e = json.load(open(f"{d}/{s}/{name}_{r}/fitting_eval.json"))
        for k in e["per_keyframe"]:
            for t in k["truth"]:
                if t["miss"] in ("none", "not_scored") or (types and t["type"] not in types):
                    continue
                key = (s, t["type"], t["miss"], re.sub(r"\d+$", "*", t["id"]))
                count[key] += 1
                examples[key].append(f"r{r}k{k['index']}:{t['id']}{t.get('segments', '')}")
for key, n in sorted(count.items(), key=lambda x: -x[1]):
    print(n, " ".join(key), " ".join(examples[key][:6]))
