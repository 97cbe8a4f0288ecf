#!/usr/bin/env bash
# lungstream-bench stream with multicast fan-out, as on a real network: in a
# network namespace of its own (needs root; nothing outside it is touched)
# whose loopback has multicast on, with deploy/dds/loopback-multicast.xml.
# Usage: tests/bench/stream-multicast.sh [BUILD_DIR] [lungstream-bench stream options...]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$root/build
if [[ $# -gt 0 && -d $1 ]]; then build=$1; shift; fi
bench=$build/tests/bench/lungstream_bench/lungstream-bench
[[ -x $bench ]] || { echo "stream-multicast.sh: error: no $bench (build first)" >&2; exit 1; }
exec unshare --net bash -c '
  ip link set lo up && ip link set lo multicast on
  exec "$0" stream --dds-config "file://$1" "${@:2}"' \
  "$bench" "$root/deploy/dds/loopback-multicast.xml" "$@"
