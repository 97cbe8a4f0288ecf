#!/usr/bin/env bash
# The GPU deformation benchmark in one call, for a machine with a real GPU:
# builds lungstream-bench if needed, then measures the Vulkan path at 1M, 4M
# and 16M vertices (and the CPU reference at 1M for scale), one JSON object a
# line on stdout. Copies the lines to $OUT/gpu-bench.jsonl when $OUT is set.
# Usage: tests/bench/gpu.sh [BUILD_DIR]   (about 2 minutes on an H100 host)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
bench="$build/tests/bench/lungstream_bench/lungstream-bench"

if [[ ! -x "$bench" ]]; then
  echo "gpu.sh: building lungstream-bench in $build" >&2
  if [[ ! -f "$build/build.ninja" ]]; then
    cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >&2
  fi
  cmake --build "$build" --target lungstream-bench --parallel "$(nproc)" >&2
fi

command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader >&2 || true
results=$(mktemp)
run() { timeout 120 "$bench" deform --json --quiet "$@" | tee -a "$results"; }
run --vertices 1000000 --deformer cpu --frames 30
for n in 1000000 4000000 16000000; do
  run --vertices "$n" --deformer vulkan --frames 60
done
if [[ -n "${OUT:-}" ]]; then cp "$results" "$OUT/gpu-bench.jsonl"; fi
rm -f "$results"
