#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Robustness of the two-robot merge on the real Radish logs: each raw log split at several points
# into two robots that share no scan (coopmap split --truth the corrected log), then coopmap run
# and coopmap eval of each; one line per split (merged, false merge, error at the overlap, at the
# merge's own pair).
# Usage: scripts/radish_tries.sh OUT_DIR [LOG...]   (LOG: intel aces fr079; default all three)
#        PCTS="30 35 ..." sets the split points in % of the scans (default 30, 35, ..., 75).
#        RUN_ARGS="-c FILE.ini" adds options to coopmap run.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
B="${COOPMAP:-$here/build/bin/coopmap}"
S="${COOPMAP_SHARED_DATA:-$here/../shared/data}/real2d"
out="${1:?usage: radish_tries.sh OUT_DIR [LOG...]}"
shift
logs=("$@")
[ ${#logs[@]} -gt 0 ] || logs=(intel aces fr079)
mkdir -p "$out"
for n in "${logs[@]}"; do
    case $n in
    intel) log=intel.clf.bz2 N=13631 truth=intel-corrected.log.gz ;;
    fr079) log=fr079.clf.bz2 N=4934 truth=freiburg-079-corrected.log.gz ;;
    aces) log=aces.clf.bz2 N=7374 truth=aces-corrected.log.gz ;;
    *) echo "radish_tries.sh: unknown log '$n' (intel, aces, fr079)" >&2; exit 2 ;;
    esac
    for pct in ${PCTS:-30 35 40 45 50 55 60 65 70 75}; do
        k=$((N * pct / 100))
        D="$out/${n}_$pct"
        [ -f "$D/truth.json" ] ||
            "$B" split "$S/$log" --ranges "0:$k,$k:$N" --truth "$S/$truth" -o "$D" >"$D.split.log" 2>&1
        "$B" run "$D/robot_1.rawlog" "$D/robot_2.rawlog" -o "$D/run" ${RUN_ARGS:-} >"$D.run.log" 2>&1
        "$B" eval "$D/run" --truth "$D" -o "$D/run/metrics.json" >"$D.eval.log" 2>&1
        python3 - "$D/run/metrics.json" "$n" "$pct" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))["pairs"][0]
cm = lambda v: "-" if v is None else f"{100 * v:.1f} cm"
dg = lambda v: "-" if v is None else f"{v:.2f} deg"
print(f"{sys.argv[2]} {sys.argv[3]}%: true overlaps {p['true_overlaps']}, merged {p['merged']}, "
      f"false {p['false_merge']}, at the overlap {cm(p['translation_error_m'] if p['merged'] else None)} / "
      f"{dg(p['rotation_error_deg'] if p['merged'] else None)}, at its pair "
      f"{cm(p.get('merge_pair_error_m'))} / {dg(p.get('merge_pair_error_deg'))}"
      + (f"; rigid merge alone {cm(r['translation_error_m'])} / {dg(r['rotation_error_deg'])}"
         if (r := json.load(open(sys.argv[1])).get("rigid", {}).get("pairs", [None])[0]) and p["merged"]
         else ""))
PY
    done
done
