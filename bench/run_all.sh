#!/usr/bin/env bash
# Runs every benchmark of bench/ and records it under results/bench/ (Release build in build/).
# Usage: bash bench/run_all.sh   (about 10 minutes on the 2-core development machine; run it with
# the machine otherwise quiet: the figures are wall-clock rates).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j2 --target bench_leo_j2 bench_guidance bench_force_presets bench_gravity_field
out=results/bench
build/bench/bench_leo_j2 --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_out=$out/leo_j2.json --benchmark_out_format=json
build/bench/bench_guidance --benchmark_out=$out/guidance.json --benchmark_out_format=json
build/bench/bench_force_presets --benchmark_out=$out/force_presets.json --benchmark_out_format=json
build/bench/bench_gravity_field --benchmark_out=$out/gravity_field.json --benchmark_out_format=json
