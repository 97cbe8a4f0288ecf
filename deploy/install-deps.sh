#!/usr/bin/env bash
# Installs every Debian 12 package that lungstream's build, tests and demo need.
# Non-interactive and idempotent: when everything is present it only checks.
set -euo pipefail

packages=(
  # toolchain
  cmake ninja-build pkg-config g++ clang libclang-rt-14-dev patchelf
  # libraries the modules link
  libnanoflann-dev  # the SDK's registration: the k-d tree of its ICP
  libeigen3-dev cyclonedds-dev cyclonedds-tools libprotobuf-dev protobuf-compiler
  libssl-dev openssl  # DDS Security: the PKI script and the preflight of --security folders
  libvulkan-dev glslang-tools glslang-dev spirv-tools libassimp-dev libmeshoptimizer-dev
  libzstd-dev libcli11-dev libspdlog-dev nlohmann-json3-dev libpng-dev libdraco-dev
  libopenxr-dev libglfw3-dev xvfb xauth  # clients/viewer: --xr (the Khronos OpenXR loader), --window and its test
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  tcpdump  # tests/security captures the loopback traffic of a secured run
  iproute2 iptables docker.io mmdebstrap python3-yaml  # tests/net (hosts, faults), tests/container, tests/deploy
  libnetfilter-queue-dev  # tests/net: the delay relay on the router (NFQUEUE; this kernel has no netem)
  # Vulkan on the CPU (lavapipe), and its tools
  mesa-vulkan-drivers vulkan-tools
  # plots
  gnuplot-nox fonts-dejavu-core
)

missing=()
for p in "${packages[@]}"; do
  if [[ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null)" != "install ok installed" ]]; then
    missing+=("$p")
  fi
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo=(sudo)
fi
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
