#!/usr/bin/env bash
# Configures (once) and builds lungstream. Usage: deploy/build.sh [BUILD_DIR] [CMAKE_ARGS...]
# Installs the Debian dependencies first when any is missing. LUNGSTREAM_TARGET
# builds one target instead of everything.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
shift || true
"$root/deploy/install-deps.sh"
if [[ ! -f "$build/build.ninja" ]]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@"
elif (($#)); then
  cmake "$build" "$@"
fi
cmake --build "$build" --parallel "$(nproc)" ${LUNGSTREAM_TARGET:+--target "$LUNGSTREAM_TARGET"}
