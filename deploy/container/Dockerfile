# lungstream-server (and lungstream-client) as a container image.
#   Full build from source (tests/container/full-build.sh does this from
#   HEAD's files): the context needs a prebuilt/ folder, empty will do,
#   because the classic builder builds the prebuilt stage too:
#     mkdir -p prebuilt && docker build --network host -f deploy/container/Dockerfile -t lungstream .
#   From binaries built already (CI; the context is a folder holding
#   prebuilt/bin and prebuilt/lib, see tests/container/container-test.sh):
#     docker build --network host --target prebuilt -f deploy/container/Dockerfile -t lungstream CONTEXT
# The base is Debian's debian:bookworm-slim, or the one deploy/container/make-base.sh makes.
# Configuration: LUNGSTREAM_<FLAG> variables, or a TOML file mounted at
# /etc/lungstream/lungstream-server.toml (LUNGSTREAM_CONFIG names it).

# Runtime libraries only. The Vulkan loader, and no Vulkan driver of the
# image's own: on a GPU node the NVIDIA container runtime mounts its driver
# in; on a node without one --deformer auto runs the CPU deformer, which it
# would also choose over Mesa's lavapipe (a CPU implementation; see
# compute/vulkan/src/vulkan_deformer.cpp), so lavapipe and the LLVM, ICU and
# Z3 it links (171 MB) are left out. apt-get clean: the downloaded packages
# must not stay in the layer (Debian's own image has an apt hook for that,
# the base make-base.sh makes has not).
FROM debian:bookworm-slim AS runtime-base
RUN apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libddsc0debian libprotobuf32 libspdlog1.10 libfmt9 libzstd1 libssl3 libassimp5 libdraco7 \
      libmeshoptimizer2d libvulkan1 \
    && apt-get clean && rm -rf /var/lib/apt/lists/* /usr/share/doc /usr/share/man \
    && useradd --system --uid 10001 --no-create-home --home-dir /nonexistent lungstream
COPY deploy/lungstream-server.toml /etc/lungstream/lungstream-server.toml
COPY deploy/dds/ /etc/lungstream/dds/
# Nothing is written at run time: the root filesystem may be read-only.
ENV LUNGSTREAM_CONFIG=/etc/lungstream/lungstream-server.toml
EXPOSE 9464
# Ready: mesh loaded, writers created, a frame within the last second. Bash's
# /dev/tcp needs no HTTP client in the image.
HEALTHCHECK --interval=10s --timeout=3s --start-period=60s --retries=3 \
  CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/${LUNGSTREAM_METRICS_PORT:-9464} && printf 'GET /readyz HTTP/1.0\\r\\n\\r\\n' >&3 && head -c 12 <&3 | grep -q ' 200'"]
# SIGTERM: the server finishes its frame, writes its stats and exits 0.
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/lungstream-server"]

FROM runtime-base AS prebuilt
COPY prebuilt/ /usr/local/
RUN ldconfig
USER lungstream

# The compiler and the sources: only the full build needs this stage, so it
# comes after prebuilt (the classic builder builds every stage before --target).
FROM debian:bookworm-slim AS build
RUN apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      cmake ninja-build pkg-config g++ binutils libnanoflann-dev libeigen3-dev cyclonedds-dev \
      cyclonedds-tools libprotobuf-dev protobuf-compiler libssl-dev libvulkan-dev glslang-tools \
      glslang-dev spirv-tools libassimp-dev libmeshoptimizer-dev libzstd-dev libcli11-dev \
      libspdlog-dev nlohmann-json3-dev libpng-dev libdraco-dev \
    && rm -rf /var/lib/apt/lists/*
COPY . /src
RUN cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DLUNGSTREAM_BUILD_TESTS=OFF \
      -DLUNGSTREAM_BUILD_VIEWER=OFF \
    && cmake --build /build --target lungstream-server lungstream-client \
    && mkdir -p /prebuilt/bin /prebuilt/lib \
    && cp /build/server/lungstream-server /build/clients/headless/lungstream-client /prebuilt/bin/ \
    && cp -P /build/clients/sdk/liblungstream_sdk.so.* /prebuilt/lib/ \
    && strip --strip-unneeded /prebuilt/bin/* /prebuilt/lib/*.so.*.*

FROM runtime-base AS runtime
COPY --from=build /prebuilt/ /usr/local/
RUN ldconfig
USER lungstream
