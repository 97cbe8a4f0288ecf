#!/usr/bin/env bash
# The main job, from a fresh clone: installs dependencies, builds, plots the
# breathing PV driver of the default patient, renders the breathing lung
# (lungstream-view), then streams the built-in lung
# (100k vertices, 60 Hz) from lungstream-server to one lungstream-client over
# loopback DDS for about 15 seconds, printing both sides' statistics and
# recording frames the client received as PLY.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${LUNGSTREAM_DEMO_OUT:-$root/out/demo}
seconds=${LUNGSTREAM_DEMO_SECONDS:-15}

"$root/deploy/build.sh" "$root/build"
bin="$root/build"
rm -rf "$out/frames" "$out/view"
mkdir -p "$out"

echo "== PV driver, default patient (FRC 2400 ml, TV 500 ml, 15/min, I:E 1:2) =="
"$bin/compute/pv/app/lungstream-pv" curve --csv "$out/curve.csv" --png "$out/curve.png" --pv-png "$out/pv-loop.png"
"$bin/compute/pv/app/lungstream-pv" timeline --hz 60 --seconds 12 --csv "$out/timeline.csv" --png "$out/timeline.png"

echo "== the breathing lung rendered offscreen (lungstream-view) =="
# The default breath lasts 4 s with I:E 1:2: inhalation peaks at 1.33 s and
# exhalation ends at 4 s; frame 0 is the peak, frame 1 (3.93 s) the end of exhalation.
view="$bin/clients/viewer/lungstream-view"
"$view" -q --mesh builtin:100000 --breathe --offscreen --colour phase --frames 2 --start-s 1.3333 \
  --every-s 2.6 --out "$out/view/phase"
"$view" -q --mesh builtin:100000 --breathe --offscreen --colour displacement --start-s 1.3333 \
  --out "$out/view/displacement"
cp "$out/view/phase/frame-0000-mono.png" "$out/lung-peak-inhalation.png"
cp "$out/view/phase/frame-0001-mono.png" "$out/lung-end-exhalation.png"
cp "$out/view/displacement/frame-0000-mono.png" "$out/lung-displacement.png"

echo "== streaming the built-in lung over loopback DDS for ${seconds} s =="
# Loopback only (no multicast, no other host), on a domain of its own.
export CYCLONEDDS_URI="file://$root/deploy/dds/loopback.xml"
domain=42
"$bin/server/lungstream-server" --mesh builtin:100000 --rate-hz 60 --domain $domain \
  --stats-json "$out/server-stats.json" &
server=$!
trap 'kill $server 2>/dev/null || true' EXIT
"$bin/clients/headless/lungstream-client" --domain $domain --duration-s "$seconds" \
  --record "$out/frames" --record-every-s 5 --stats-json "$out/client-stats.json"
kill -TERM $server
wait $server
trap - EXIT

echo "== server statistics ($out/server-stats.json) =="
cat "$out/server-stats.json"
echo "== client statistics ($out/client-stats.json) =="
cat "$out/client-stats.json"

cat <<EOT

Wrote:
  $out/curve.png          the inhalation and exhalation volume paths (the hysteresis)
  $out/pv-loop.png        the pressure-volume loop
  $out/timeline.png       12 s of breathing volume, as the server samples it (CSVs beside them)
  $out/lung-peak-inhalation.png, lung-end-exhalation.png
                          the built-in lung rendered by lungstream-view (phase colours)
  $out/lung-displacement.png
                          the same at peak inhalation, coloured by displacement from rest (viridis, 0-10 mm)
  $out/frames/            lung frames as the client reconstructed them (PLY; open in any
                          mesh viewer, e.g. MeshLab or Blender)
  $out/server-stats.json  frames published and skipped, time per stage
  $out/client-stats.json  frames received and verified, gaps, latency
EOT
