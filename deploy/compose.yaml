# An operator's first run: the server with its metrics port and a headless
# client that verifies its frames, both on the host's network (DDS over
# loopback with deploy/dds/loopback.xml). Build the image first:
#   deploy/container/make-base.sh && docker build --network host -f deploy/container/Dockerfile -t lungstream .
#   docker compose -f deploy/compose.yaml up
services:
  server:
    image: lungstream:latest
    network_mode: host
    read_only: true
    environment:
      LUNGSTREAM_STREAM_ID: patient-1
      LUNGSTREAM_METRICS_PORT: "9464"  # http://127.0.0.1:9464/metrics, /healthz, /readyz
      CYCLONEDDS_URI: file:///etc/lungstream/dds/loopback.xml
    stop_signal: SIGTERM
  client:
    image: lungstream:latest
    network_mode: host
    read_only: true
    entrypoint: ["/usr/local/bin/lungstream-client", "--stream-id", "patient-1"]
    environment:
      CYCLONEDDS_URI: file:///etc/lungstream/dds/loopback.xml
    depends_on:
      server:
        condition: service_healthy
