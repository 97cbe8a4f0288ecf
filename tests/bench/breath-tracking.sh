#!/usr/bin/env bash
# Tracking error per breath (docs/performance.md, "Live breathing"): a 3-minute
# flow trace of irregular breaths with a leak and noise (breath_tracking.py
# generate), followed offline by `lungstream-pv track`, then replayed by
# lungstream-server for SECONDS (default 60) at 100k vertices and 60 Hz and
# verified by lungstream-client --trace-csv; each against the truth.
# Usage: tests/bench/breath-tracking.sh BUILD_DIR [OUT_DIR] [SECONDS] [DOMAIN]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:?usage: breath-tracking.sh BUILD_DIR [OUT_DIR] [SECONDS] [DOMAIN]}
out=${2:-$(mktemp -d)}
seconds=${3:-60}
domain=${4:-199}
mkdir -p "$out"
export CYCLONEDDS_URI="file://$here/../../deploy/dds/loopback.xml"
py="$here/breath_tracking.py"
python3 "$py" generate "$out"
"$build/compute/pv/app/lungstream-pv" track --csv "$out/trace.csv" --out "$out/breaths.csv"
echo "== lungstream-pv track against the truth =="
python3 "$py" track "$out" "$out/breaths.csv"
"$build/server/lungstream-server" --domain "$domain" --stream-id track --mesh builtin:100000 \
  --rate-hz 60 --breathing "replay:$out/trace.csv" --duration-s "$((seconds + 2))" \
  --stats-json "$out/server.json" >"$out/server.log" 2>&1 &
server=$!
"$build/clients/headless/lungstream-client" --domain "$domain" --stream-id track \
  --duration-s "$seconds" --trace-csv "$out/client-trace.csv" >"$out/client.log" 2>&1
wait "$server"
echo "== frames verified by the client against the truth at their depicted instant =="
python3 "$py" stream "$out" "$out/client-trace.csv" "$out/server.json" 2400
echo "(files in $out)"
