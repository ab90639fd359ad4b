#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Runs every Google Benchmark binary in BIN_DIR, writing JSON next to the console output.
set -euo pipefail
bin=${1:-build-bench/bin}
out=${2:-out/bench}
mkdir -p "$out"
shopt -s nullglob
benches=("$bin"/*_bench)
if [ ${#benches[@]} -eq 0 ]; then echo "bench: no benchmark binaries in $bin"; exit 0; fi
for b in "${benches[@]}"; do
  echo "== $(basename "$b")"
  "$b" --benchmark_out="$out/$(basename "$b").json" --benchmark_out_format=json
done
echo "bench: JSON results in $out/"
