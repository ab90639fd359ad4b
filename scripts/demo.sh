#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The main job on bundled data. Usage: scripts/demo.sh BIN_DIR OUT_DIR
set -euo pipefail
bin=${1:-build/bin}
out=${2:-out/demo}
here=$(cd "$(dirname "$0")" && pwd)
shared=${COOPMAP_SHARED_DATA:-$here/../../shared/data}
mkdir -p "$out"
"$bin/coopmap" --version
"$bin/coopmap" params --dump -o "$out/params.ini"

# 1. Two robots in the simulated lab building (VLP-16 packets + IMU, ground truth in truth.json),
#    rawlogs to the global map with `coopmap run`, scored against the truth; and the paper's
#    single-robot baseline (one robot from robot 1's start to robot 2's end) the same way.
"$bin/coopmap" simulate --scene lab --out "$out/lab" --seed 1
"$bin/coopmap" run "$out/lab/robot_1.rawlog" "$out/lab/robot_2.rawlog" -o "$out/lab/run"
"$bin/coopmap" eval "$out/lab/run" --truth "$out/lab" -o "$out/lab/run/metrics.json"
"$bin/coopmap" simulate --scene lab --single --out "$out/lab_single" --seed 1
"$bin/coopmap" run "$out/lab_single/robot_1.rawlog" -o "$out/lab_single/run"
"$bin/coopmap" eval "$out/lab_single/run" --truth "$out/lab_single" \
  -o "$out/lab_single/run/metrics.json"
runs=("lab (2 robots)=$out/lab/run" "lab single robot=$out/lab_single/run")

# 2. Real data: the Intel Research Lab log split into two robots that share no scan (corrected
#    poses attached as the truth), merged from their own scans and wheel odometry.
intel="$shared/real2d/intel.clf.bz2"
if [ -f "$intel" ]; then
  "$bin/coopmap" split "$intel" --ranges 0:6815,6815:13631 \
    --truth "$shared/real2d/intel-corrected.log.gz" -o "$out/intel"
  "$bin/coopmap" run "$out/intel/robot_1.rawlog" "$out/intel/robot_2.rawlog" -o "$out/intel/run"
  "$bin/coopmap" eval "$out/intel/run" --truth "$out/intel" -o "$out/intel/run/metrics.json"
  runs+=("intel split (real)=$out/intel/run")
else
  echo "demo: $intel not found; skipping the real-data part"
fi

echo
python3 "$here/demo_summary.py" "${runs[@]}"
echo
echo "demo: results in $out/ (open the report.html files in a browser)"
