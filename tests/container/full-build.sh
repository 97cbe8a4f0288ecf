#!/usr/bin/env bash
# The full multi-stage build of deploy/container/Dockerfile from the sources
# of the commit checked out (build stage, then the runtime stage), on an
# engine of its own, reporting its time and the image's size. Too slow for
# CI on two cores: run it by hand, niced, and record its result in
# docs/deployment.md. Needs root.
# Usage: nice -n 19 tests/container/full-build.sh [TAG]   (default lungstream:latest)
set -euo pipefail
if [[ "${1:-}" == "--help" || "${1:-}" == "-h" ]]; then
  sed -n 2,6p "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
tag=${1:-lungstream:latest}
root=$(cd "$(dirname "$0")/../.." && pwd)
source "$root/tests/container/engine.sh"
trap stop_engine EXIT
start_engine
"$root/deploy/container/make-base.sh"
# The context: HEAD's files, and an empty prebuilt/ for the stage CI builds
# from its binaries (Debian's classic builder builds every stage).
context=$(mktemp -d /tmp/lungstream-full-build.XXXXXX)
trap 'stop_engine; rm -rf "$context"' EXIT
git -C "$root" archive HEAD | tar -x -C "$context"
mkdir "$context/prebuilt"
echo "full-build: the sources of $(git -C "$root" rev-parse --short HEAD)"
start=$SECONDS
"$docker" build --network host -t "$tag" -f "$context/deploy/container/Dockerfile" "$context"
size=$("$docker" image inspect --format '{{.Size}}' "$tag")
echo "full-build: $tag built from source in $((SECONDS - start)) s, $((size / 1000000)) MB ($size bytes)"
