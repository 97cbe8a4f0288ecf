#!/usr/bin/env python3
"""Checks the invariants of lungstream's deployment files (no cluster runs here):
deploy/k8s/lungstream.yaml, deploy/compose.yaml, deploy/systemd/lungstream-server.service.
Usage: check_manifests.py REPO_ROOT. Prints one line per broken invariant; exits 1 if any."""
import configparser
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import yaml

failures = []


def check(condition, what):
    if not condition:
        failures.append(what)


def env_of(container):
    return {e["name"]: e for e in container.get("env", [])}


def check_k8s(path):
    docs = [d for d in yaml.safe_load_all(path.read_text()) if d]
    by_kind = {d["kind"]: d for d in docs}
    check(set(by_kind) == {"ConfigMap", "Service", "Deployment"}, f"{path}: kinds {sorted(by_kind)}")
    deployment, service, config = by_kind["Deployment"], by_kind["Service"], by_kind["ConfigMap"]
    pod = deployment["spec"]["template"]
    labels = pod["metadata"]["labels"]
    check(deployment["spec"]["selector"]["matchLabels"].items() <= labels.items(),
          "the Deployment's selector matches its pods")
    check(service["spec"].get("clusterIP") == "None", "the Service is headless (clusterIP: None)")
    check(service["spec"]["selector"].items() <= labels.items(), "the Service selects the server pods")
    spec = pod["spec"]
    check(spec.get("securityContext", {}).get("runAsNonRoot") is True, "pods run as non-root")
    check(len(spec["containers"]) == 1, "one container per pod")
    container = spec["containers"][0]
    env = env_of(container)
    stream = env.get("LUNGSTREAM_STREAM_ID", {})
    check(stream.get("valueFrom", {}).get("fieldRef", {}).get("fieldPath") == "metadata.name",
          "the stream id is the pod's name (downward API)")
    check(container.get("readinessProbe", {}).get("httpGet", {}).get("path") == "/readyz",
          "readiness probe on /readyz")
    check(container.get("livenessProbe", {}).get("httpGet", {}).get("path") == "/healthz",
          "liveness probe on /healthz")
    check(env.get("LUNGSTREAM_METRICS_ADDRESS", {}).get("value") == "0.0.0.0",
          "the metrics endpoint listens on the pod's address, where the kubelet probes")
    resources = container.get("resources", {})
    for kind in ("requests", "limits"):
        for resource in ("cpu", "memory"):
            check(resource in resources.get(kind, {}), f"resources.{kind}.{resource} set")
    security = container.get("securityContext", {})
    check(security.get("readOnlyRootFilesystem") is True, "read-only root filesystem")
    check(security.get("allowPrivilegeEscalation") is False, "no privilege escalation")
    # The DDS profile: from the ConfigMap, mounted where CYCLONEDDS_URI points.
    uri = env.get("CYCLONEDDS_URI", {}).get("value", "")
    mounts = {m["name"]: m["mountPath"] for m in container.get("volumeMounts", [])}
    volumes = {v["name"]: v for v in spec.get("volumes", [])}
    mounted = [name for name, v in volumes.items()
               if v.get("configMap", {}).get("name") == config["metadata"]["name"]]
    check(len(mounted) == 1 and name_in_uri(uri, mounts.get(mounted[0], "?"), config),
          "CYCLONEDDS_URI names the ConfigMap's profile where it is mounted")
    for key, text in config["data"].items():
        root = ET.fromstring(text.strip())
        ns = {"c": "https://cdds.io/config"}
        check(root.findtext(".//c:AllowMulticast", namespaces=ns) == "false", f"{key}: no multicast")
        peers = [p.get("address", "") for p in root.findall(".//c:Peers/c:Peer", ns)]
        check(any(p.startswith(service["metadata"]["name"] + ".") for p in peers),
              f"{key}: the peers are found through the Service ({peers})")


def name_in_uri(uri, mount_path, config):
    return any(uri == f"file://{mount_path}/{key}" for key in config["data"])


def check_compose(path):
    services = yaml.safe_load(path.read_text())["services"]
    server, client = services.get("server", {}), services.get("client", {})
    check("LUNGSTREAM_METRICS_PORT" in server.get("environment", {}), "compose: the server's metrics port")
    check(server.get("network_mode") == "host" and client.get("network_mode") == "host",
          "compose: DDS on the host's network, never a bridge")
    check("lungstream-client" in " ".join(client.get("entrypoint", [])), "compose: a headless client")
    check(client.get("depends_on", {}).get("server", {}).get("condition") == "service_healthy",
          "compose: the client starts once the server is healthy")


def check_systemd(path):
    unit = configparser.ConfigParser(strict=False, interpolation=None)
    unit.read_string(path.read_text())
    service = unit["Service"]
    check(service.get("ExecStart", "").startswith("/usr/local/bin/lungstream-server"),
          "systemd: ExecStart runs lungstream-server")
    check(service.get("KillSignal") == "SIGTERM", "systemd: stopped by SIGTERM")
    check(service.get("DynamicUser") == "yes", "systemd: not root")


def main():
    if len(sys.argv) != 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(sys.argv) == 2 else 2
    root = Path(sys.argv[1])
    check_k8s(root / "deploy/k8s/lungstream.yaml")
    check_compose(root / "deploy/compose.yaml")
    check_systemd(root / "deploy/systemd/lungstream-server.service")
    for f in failures:
        print("check_manifests: broken invariant:", f)
    print(f"check_manifests: {'FAILED' if failures else 'ok'}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
