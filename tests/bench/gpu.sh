#!/usr/bin/env bash
# The GPU deformation benchmark in one call, for a machine with a real GPU:
# measures the Vulkan path at 1M, 4M and 16M vertices (and the CPU reference
# at 1M for scale), one JSON object a line on stdout. Copies the lines to
# $OUT/gpu-bench.jsonl when $OUT is set.
# It runs the benchmark packed by tests/bench/gpu-bundle.sh when .gpu-bundle/
# is there (a machine without our build dependencies), else the one in
# BUILD_DIR, building it if needed.
# Usage: tests/bench/gpu.sh [BUILD_DIR]   (about 2 minutes on an H100 host)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
bundle="$root/.gpu-bundle"

if [[ -x "$bundle/lungstream-bench" ]]; then
  bench="$bundle/lungstream-bench"
  export LD_LIBRARY_PATH="$bundle/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  if ! "$bench" --help >/dev/null 2>&1; then  # the machine's C++ runtime is older than Debian 12's
    export LD_LIBRARY_PATH="$bundle/lib-cxx:$LD_LIBRARY_PATH"
  fi
  "$bench" --help >/dev/null || { echo "gpu.sh: the packed benchmark does not start here" >&2; exit 1; }
  echo "gpu.sh: running the packed benchmark in $bundle" >&2
else
  bench="$build/tests/bench/lungstream_bench/lungstream-bench"
  if [[ ! -x "$bench" ]]; then
    echo "gpu.sh: building lungstream-bench in $build" >&2
    if [[ ! -f "$build/build.ninja" ]]; then
      cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >&2
    fi
    cmake --build "$build" --target lungstream-bench --parallel "$(nproc)" >&2
  fi
fi

# The NVIDIA driver of the lent machines keeps its Vulkan manifest outside the
# loader's search path.
nvidia_icd=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
if [[ -z "${VK_DRIVER_FILES:-}${VK_ICD_FILENAMES:-}" && -f "$nvidia_icd" ]] &&
   ! ls /usr/share/vulkan/icd.d/nvidia* /etc/vulkan/icd.d/nvidia* >/dev/null 2>&1; then
  export VK_DRIVER_FILES="$nvidia_icd" VK_ICD_FILENAMES="$nvidia_icd"
  echo "gpu.sh: using the NVIDIA Vulkan driver at $nvidia_icd" >&2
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
