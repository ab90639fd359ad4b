#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The main job on bundled data. Usage: scripts/demo.sh BIN_DIR OUT_DIR
# Grows with the pipeline: today it runs the stages that are built.
set -euo pipefail
bin=${1:-build/bin}
out=${2:-out/demo}
mkdir -p "$out"
"$bin/coopmap" --version
"$bin/coopmap" params --dump -o "$out/params.ini"
# Two robots in the simulated lab building (VLP-16 packets + IMU, ground truth in truth.json).
"$bin/coopmap" simulate --scene lab --out "$out/lab" --seed 1
echo
echo "demo: results in $out/"
ls -l "$out"
