#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The main job on bundled data. Usage: scripts/demo.sh BIN_DIR OUT_DIR
# Grows with the pipeline: today it runs the stages that are built.
set -euo pipefail
bin=${1:-build/bin}
out=${2:-out/demo}
shared=${COOPMAP_SHARED_DATA:-$(cd "$(dirname "$0")/.." && pwd)/../shared/data}
mkdir -p "$out"
"$bin/coopmap" --version
"$bin/coopmap" params --dump -o "$out/params.ini"

# 1. Two robots in the simulated lab building (VLP-16 packets + IMU, ground truth in truth.json):
#    each robot's local map, then the most similar keyframe pair, scored against the truth.
"$bin/coopmap" simulate --scene lab --out "$out/lab" --seed 1
for k in 1 2; do
  "$bin/coopmap" localmap "$out/lab/robot_$k.rawlog" -o "$out/lab/robot_$k.localmap"
  "$bin/coopmap" eval "$out/lab/robot_$k.localmap/trajectory.tum" \
    --truth "$out/lab/robot_$k.gt.tum" -o "$out/lab/robot_$k.localmap/metrics.json"
done
"$bin/coopmap" match "$out/lab/robot_1.localmap" "$out/lab/robot_2.localmap" -o "$out/lab/match"
"$bin/coopmap" eval "$out/lab/match" --truth "$out/lab" -o "$out/lab/match/metrics.json"

# 2. Real data: the Intel Research Lab log split into two robots that share no scan, each robot's
#    local map from its own scans and wheel odometry, scored against the corrected poses.
intel="$shared/real2d/intel.clf.bz2"
if [ -f "$intel" ]; then
  "$bin/coopmap" split "$intel" --ranges 0:6815,6815:13631 \
    --truth "$shared/real2d/intel-corrected.log.gz" -o "$out/intel"
  for k in 1 2; do
    "$bin/coopmap" localmap "$out/intel/robot_$k.rawlog" -o "$out/intel/robot_$k.localmap"
    "$bin/coopmap" eval "$out/intel/robot_$k.localmap/trajectory.tum" \
      --truth "$out/intel/robot_$k.gt.tum" -o "$out/intel/robot_$k.localmap/metrics.json"
  done
  "$bin/coopmap" match "$out/intel/robot_1.localmap" "$out/intel/robot_2.localmap" -o "$out/intel/match"
  "$bin/coopmap" eval "$out/intel/match" --truth "$out/intel" -o "$out/intel/match/metrics.json"
else
  echo "demo: $intel not found; skipping the real-data part"
fi

echo
echo "demo: results in $out/"
ls -l "$out"
