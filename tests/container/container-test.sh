#!/usr/bin/env bash
# The container image end to end, from the binaries CI built already:
# engine start, the base image (deploy/container/make-base.sh), the runtime
# image (Dockerfile target prebuilt), a server and a client container
# streaming to each other over --network host (DDS over loopback), the
# server's HEALTHCHECK turning healthy, SIGTERM ending it with exit 0, and
# the engine stopped. Needs root.
# Usage: container-test.sh SERVER_BINARY CLIENT_BINARY SDK_LIBRARY DOMAIN
set -euo pipefail
if [[ $# -ne 4 || "$1" == "--help" ]]; then
  sed -n 2,8p "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
server_bin=$1 client_bin=$2 sdk_lib=$3 domain=$4
if [[ $(id -u) -ne 0 ]]; then
  echo "container-test: needs root (the Docker engine); skipped"
  exit 77
fi
root=$(cd "$(dirname "$0")/../.." && pwd)
source "$root/tests/container/engine.sh"
work=$(mktemp -d /tmp/lungstream-container.XXXXXX)
tag=lungstream:test-$$
server=lungstream-server-$$
cleanup() {
  "$docker" rm -f "$server" >/dev/null 2>&1 || true
  "$docker" image rm -f "$tag" >/dev/null 2>&1 || true
  stop_engine
  rm -rf "$work"
}
trap cleanup EXIT
step() { echo "== $1 ($SECONDS s)"; }

step "engine"
start_engine
step "base image"
"$root/deploy/container/make-base.sh"

step "runtime image from the built binaries"
mkdir -p "$work/context/prebuilt/bin" "$work/context/prebuilt/lib" "$work/context/deploy"
cp -r "$root/deploy/dds" "$root/deploy/lungstream-server.toml" "$work/context/deploy/"
strip --strip-unneeded -o "$work/context/prebuilt/bin/lungstream-server" "$server_bin"
strip --strip-unneeded -o "$work/context/prebuilt/bin/lungstream-client" "$client_bin"
sdk_real=$(readlink -f "$sdk_lib")
strip --strip-unneeded -o "$work/context/prebuilt/lib/$(basename "$sdk_real")" "$sdk_real"
ln -s "$(basename "$sdk_real")" "$work/context/prebuilt/lib/$(basename "$sdk_lib")"
"$docker" build --quiet --network host --target prebuilt -t "$tag" \
  -f "$root/deploy/container/Dockerfile" "$work/context" >/dev/null
size=$("$docker" image inspect --format '{{.Size}}' "$tag")
echo "image size: $((size / 1000000)) MB ($size bytes)"

step "server and client containers"
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
dds=(-e CYCLONEDDS_URI=file:///etc/lungstream/dds/loopback.xml)
"$docker" run -d --name "$server" --network host --read-only "${dds[@]}" \
  -e LUNGSTREAM_DOMAIN="$domain" -e LUNGSTREAM_STREAM_ID=container -e LUNGSTREAM_MESH=builtin:20000 \
  -e LUNGSTREAM_RATE_HZ=30 -e LUNGSTREAM_METRICS_PORT="$port" --health-interval 1s "$tag" >/dev/null
health=""
for _ in $(seq 120); do
  health=$("$docker" inspect --format '{{.State.Health.Status}}' "$server")
  [[ "$health" == healthy ]] && break
  sleep 0.5
done
[[ "$health" == healthy ]] || { echo "FAIL: the server never turned healthy ($health)"; "$docker" logs "$server"; exit 1; }
echo "server container healthy (HEALTHCHECK on /readyz)"
mkdir -p "$work/out" && chmod 777 "$work/out"
"$docker" run --rm --network host --read-only "${dds[@]}" -v "$work/out:/out" \
  --entrypoint /usr/local/bin/lungstream-client "$tag" \
  --domain "$domain" --stream-id container --duration-s 4 --stats-json /out/client.json
python3 - "$work/out/client.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"client container: {s['frames_verified']} frames verified, {s['checksum_failures']} checksum failures")
sys.exit(0 if s["frames_verified"] > 0 and s["checksum_failures"] == 0 else 1)
PY

step "SIGTERM"
"$docker" stop --time 20 "$server" >/dev/null
code=$("$docker" inspect --format '{{.State.ExitCode}}' "$server")
[[ "$code" == 0 ]] || { echo "FAIL: the server exited $code after SIGTERM"; "$docker" logs "$server" | tail; exit 1; }
echo "server container exited 0 after SIGTERM"
step "done"
