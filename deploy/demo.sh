#!/usr/bin/env bash
# The main job, from a fresh clone: installs dependencies, builds, and runs the
# breathing PV driver for the default patient, writing its curves and plots,
# and the built-in lung deformed over one breath.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${LUNGSTREAM_DEMO_OUT:-$root/out/demo}

"$root/deploy/build.sh" "$root/build"
pv="$root/build/compute/pv/app/lungstream-pv"
mkdir -p "$out"

echo "== PV driver, default patient (FRC 2400 ml, TV 500 ml, 15/min, I:E 1:2) =="
"$pv" curve --csv "$out/curve.csv" --png "$out/curve.png" --pv-png "$out/pv-loop.png"
"$pv" timeline --hz 60 --seconds 12 --csv "$out/timeline.csv" --png "$out/timeline.png"
"$pv" figure all --out "$out/figures" --quiet

echo "== the built-in lung breathing: 12 frames over one breath =="
"$root/build/compute/mesh/app/lungstream-mesh" deform builtin:100000 --frames 12 --out "$out/breath"

cat <<EOT

Wrote:
  $out/curve.csv        inhalation and exhalation over the 199 steps of a breath
  $out/curve.png        the two volume paths (the hysteresis)
  $out/pv-loop.png      the pressure-volume loop
  $out/timeline.csv     12 s of breathing at 60 Hz, as the server will sample it
  $out/timeline.png     volume against time
  $out/figures/         the paper's figures 2a, 2b, 3a and 3b (CSV and PNG)
  $out/breath/          the built-in lung at 12 instants of a breath (PLY, open in any
                        mesh viewer) and volumes.csv (target and measured volume)
EOT
