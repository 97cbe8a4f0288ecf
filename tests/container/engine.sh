# Sourced by the container scripts: a Docker engine of the test's own, never
# a bridge network (--bridge=none --iptables=false: its private addresses are
# not ours to use), on its own socket and data folder, stopped by its PID.
# start_engine sets DOCKER_HOST and docker; stop_engine runs from the trap.
engine_root=${LUNGSTREAM_DOCKER_ROOT:-/var/lib/lungstream-docker}
engine_run=$(mktemp -d /tmp/lungstream-docker.XXXXXX)
engine_pid=""
docker=/usr/bin/docker

start_engine() {
  /usr/sbin/dockerd --bridge=none --iptables=false --ip6tables=false \
    --host "unix://$engine_run/docker.sock" --data-root "$engine_root" \
    --exec-root "$engine_run/exec" --pidfile "$engine_run/dockerd.pid" \
    >"$engine_run/dockerd.log" 2>&1 &
  engine_pid=$!
  export DOCKER_HOST="unix://$engine_run/docker.sock" DOCKER="$docker"
  for _ in $(seq 120); do
    "$docker" info >/dev/null 2>&1 && { echo "engine: dockerd $engine_pid up"; return 0; }
    kill -0 "$engine_pid" 2>/dev/null || break
    sleep 0.5
  done
  echo "engine: dockerd did not start:" >&2
  tail -n 20 "$engine_run/dockerd.log" >&2
  return 1
}

stop_engine() {
  [[ -n "$engine_pid" ]] || return 0
  kill -TERM "$engine_pid" 2>/dev/null || true
  wait "$engine_pid" 2>/dev/null || true
  engine_pid=""
  # dockerd leaves its network namespace mounted in the exec folder.
  umount -l "$engine_run"/exec/netns/* 2>/dev/null || true
  rm -rf "$engine_run" || true
}
