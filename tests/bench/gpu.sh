#!/usr/bin/env bash
# The GPU deformation benchmark in one call, for a machine with a real GPU:
# measures the Vulkan path at 1M, 4M and 16M vertices (and the CPU reference
# at 1M for scale), one JSON object a line on stdout, and in
# $OUT/gpu-bench.jsonl as each run ends when $OUT is set. A run that fails is
# reported and the others still run; the exit status is 1 if any failed.
# Without BUILD_DIR it runs the benchmark packed by tests/bench/gpu-bundle.sh
# when .gpu-bundle/ is there (a machine without our build dependencies), else
# the one in build/; with BUILD_DIR, that build's, built if needed.
# With a build (BUILD_DIR, or build/ without a bundle) it also runs the
# viewer's render benchmark: lungstream-view offscreen, stereo 2 x 1440x1600,
# breathing at 100k and 1M vertices, its --stats-json as one line each; a run
# that lands on a CPU Vulkan device (llvmpipe) counts as failed.
# Usage: tests/bench/gpu.sh [BUILD_DIR]   (about 2 minutes on an H100 host)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bundle="$root/.gpu-bundle"
viewer=""

if [[ $# -eq 0 && -x "$bundle/lungstream-bench" ]]; then
  bench="$bundle/lungstream-bench"
  export LD_LIBRARY_PATH="$bundle/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  if ! "$bench" --help >/dev/null 2>&1; then  # the machine's C++ runtime is older than Debian 12's
    export LD_LIBRARY_PATH="$bundle/lib-cxx:$LD_LIBRARY_PATH"
  fi
  "$bench" --help >/dev/null || { echo "gpu.sh: the packed benchmark does not start here" >&2; exit 1; }
  echo "gpu.sh: running the packed benchmark in $bundle" >&2
else
  build=${1:-$root/build}
  bench="$build/tests/bench/lungstream_bench/lungstream-bench"
  [[ -f "$build/build.ninja" ]] || cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >&2
  cmake --build "$build" --target lungstream-bench lungstream-view --parallel "$(nproc)" >&2
  viewer="$build/clients/viewer/lungstream-view"
fi

# The NVIDIA driver of the lent machines keeps its Vulkan manifest outside the
# loader's search path.
nvidia_icd=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
if [[ -z "${VK_DRIVER_FILES:-}${VK_ICD_FILENAMES:-}" && -f "$nvidia_icd" ]] &&
   ! compgen -G '/usr/share/vulkan/icd.d/nvidia*' >/dev/null &&
   ! compgen -G '/etc/vulkan/icd.d/nvidia*' >/dev/null; then
  export VK_DRIVER_FILES="$nvidia_icd" VK_ICD_FILENAMES="$nvidia_icd"
  echo "gpu.sh: using the NVIDIA Vulkan driver at $nvidia_icd" >&2
fi

command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader >&2 || true
results=/dev/null
if [[ -n "${OUT:-}" ]]; then results="$OUT/gpu-bench.jsonl"; : >"$results"; fi
failed=0
run() {
  if ! timeout 120 "$bench" deform --json --quiet "$@" | tee -a "$results"; then
    echo "gpu.sh: failed: deform $*" >&2
    failed=1
  fi
}
run --vertices 1000000 --deformer cpu --frames 30
for n in 1000000 4000000 16000000; do
  run --vertices "$n" --deformer vulkan --frames 60
done

# The viewer: render_ms per eye, sample_ms per frame, and the device it ran on.
view() {
  local n=$1 frames stats
  frames=$(mktemp -d)
  stats="$frames/stats.json"
  if timeout 300 "$viewer" -q --mesh "builtin:$n" --breathe --offscreen --eye both --width 1440 --height 1600 \
       --frames 30 --every-s 0.1 --out "$frames" --stats-json "$stats" &&
     ! grep -q '"device":"llvmpipe' "$stats"; then
    { printf '{"benchmark":"view","vertices":%s,' "$n"; cut -c2- "$stats"; } | tee -a "$results"
  else
    echo "gpu.sh: failed: lungstream-view at $n vertices (on no GPU, or the run failed: $(cat "$stats" 2>/dev/null || echo "no statistics"))" >&2
    failed=1
  fi
  rm -rf "$frames"
}
if [[ -z "$viewer" ]]; then
  echo "gpu.sh: failed: the viewer's benchmark needs a build (gpu.sh BUILD_DIR); the bundle holds lungstream-bench only" >&2
  failed=1
else
  for n in 100000 1000000; do view "$n"; done
fi
exit "$failed"
