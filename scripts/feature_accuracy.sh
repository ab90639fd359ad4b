#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Table 4 on the simulator (doc/features.md "Measured on the simulator"): the three scenes, seed 1,
# both robots. `gen DIR` simulates and builds the local maps once; `truth DIR` re-simulates only
# (new truth.json, same rawlogs); `score DIR NAME [coopmap features options...]` re-runs the
# fitting and prints the six fitting_eval.json files summed.
set -euo pipefail
bin=${COOPMAP_BIN:-build/bin/coopmap}
mode=$1
dir=$2
case $mode in
  gen)
    for s in lab teaching parking; do
      "$bin" simulate --scene $s --out "$dir/$s" --no-top-view > "$dir/$s.sim.log"
      for r in 1 2; do
        "$bin" localmap "$dir/$s/robot_$r.rawlog" -o "$dir/$s/lm_$r" > "$dir/$s/lm_$r.log"
      done
    done ;;
  truth)
    for s in lab teaching parking; do
      "$bin" simulate --scene $s --out "$dir/$s" --no-top-view > "$dir/$s.sim.log"
    done ;;
  score)
    name=$3
    shift 3
    for s in lab teaching parking; do
      for r in 1 2; do
        "$bin" features "$dir/$s/lm_$r" -o "$dir/$s/$name"_$r --truth "$dir/$s" "$@" \
          > "$dir/$s/$name"_$r.log &
      done
      wait
    done
    python3 "$(dirname "$0")/feature_accuracy_sum.py" "$dir" "$name" ;;
  *) echo "usage: $0 gen|truth|score DIR [NAME [features options]]" >&2; exit 2 ;;
esac
