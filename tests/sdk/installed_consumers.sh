#!/usr/bin/env bash
# The SDK as a headset developer gets it: installs the build's SDK component
# into an empty prefix, builds the C and C++17 consumers in consumer/ out of
# tree against that prefix only (CMake package, and pkg-config for the C one),
# checks what they link, and runs each against the real lungstream-server
# over loopback until it holds verified frames.
# Usage: installed_consumers.sh BUILD_DIR SERVER_BIN CONSUMER_SRC WORK_DIR DDS_PROFILE DOMAIN
set -euo pipefail
build=$1 server=$2 src=$3 work=$4 profile=$5 domain=$6
prefix=$work/prefix
rm -rf "$work"
mkdir -p "$work"

echo "== cmake --install $build --component sdk --prefix $prefix"
cmake --install "$build" --component sdk --prefix "$prefix" >"$work/install.log"
for f in include/lungstream/sdk/lungstream_sdk.h include/lungstream/sdk/client.h \
         lib/liblungstream_sdk.so lib/cmake/lungstream_sdk/lungstream_sdkConfig.cmake \
         lib/pkgconfig/lungstream_sdk.pc; do
  [[ -e $prefix/$f ]] || { echo "missing from the install: $f"; exit 1; }
done
# The prefix carries what the SDK needs beyond glibc and the C++ runtime.
outside=$(ldd "$prefix/lib/liblungstream_sdk.so" | awk '$3 ~ /^\// {print $1, $3}' |
          grep -vE '^(libc|libm|libstdc\+\+|libgcc_s|ld-linux[^ ]*)\.so' | grep -v " $prefix/lib/" || true)
if [[ -n $outside ]]; then
  echo "the installed SDK loads libraries from outside its prefix:"; echo "$outside"; exit 1
fi
echo "bundled: $(ls "$prefix/lib" | grep -v lungstream | tr '\n' ' ')"
# What a header shows: only the SDK's own and the standard library's headers.
if grep -rhoE '#include [<"][^>"]+[>"]' "$prefix/include" | grep -vE '[<"]lungstream/sdk/|<[a-z_]+(\.h)?>'; then
  echo "an installed header includes something outside the SDK and the standard library"; exit 1
fi

echo "== configure and build the consumers against the prefix only"
cmake -S "$src" -B "$work/build" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF >"$work/configure.log"
cmake --build "$work/build" >"$work/build.log"
PKG_CONFIG_PATH=$prefix/lib/pkgconfig
export PKG_CONFIG_PATH
# shellcheck disable=SC2046
cc -std=c99 -Wall -Wextra -Werror "$src/c_consumer.c" -o "$work/c_consumer_pkgconfig" \
  $(pkg-config --cflags --libs lungstream_sdk) -Wl,-rpath,"$prefix/lib"

echo "== what the consumers link"
for exe in "$work/build/c_consumer" "$work/build/cpp_consumer" "$work/c_consumer_pkgconfig"; do
  needed=$(readelf -d "$exe" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | tr '\n' ' ')
  echo "$(basename "$exe"): $needed"
  for lib in $needed; do
    case $lib in
      liblungstream_sdk.so.*|libc.so.*|libm.so.*|libstdc++.so.*|libgcc_s.so.*) ;;
      *) echo "$(basename "$exe") links $lib itself"; exit 1 ;;
    esac
  done
  if ldd "$exe" | grep -E 'libvulkan|libassimp'; then echo "$exe pulls in Vulkan or assimp"; exit 1; fi
done
sdk_libs=$(ldd "$prefix/lib/liblungstream_sdk.so" | awk '{print $1}' | sort)
extra=$(comm -13 <(echo "$sdk_libs") <(ldd "$work/build/c_consumer" | awk '{print $1}' | sort) |
        grep -v -e '^liblungstream_sdk.so' || true)
if echo "$extra" | grep -E 'protobuf|vulkan'; then
  echo "c_consumer needs protobuf or Vulkan beyond the SDK's own: $extra"; exit 1
fi

echo "== run them against lungstream-server (domain $domain)"
export CYCLONEDDS_URI=file://$profile
"$server" --domain "$domain" --stream-id installed --mesh builtin:5000 --rate-hz 60 \
  >"$work/server.log" 2>&1 &
server_pid=$!
trap 'kill "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true' EXIT
for exe in "$work/build/c_consumer" "$work/build/cpp_consumer" "$work/c_consumer_pkgconfig"; do
  name=$(basename "$exe")
  if ! "$exe" "$domain" installed 30 120 >"$work/$name.out" 2>"$work/$name.err"; then
    echo "$name failed:"; cat "$work/$name.out" "$work/$name.err"; tail -20 "$work/server.log"; exit 1
  fi
  tail -1 "$work/$name.out"
  # The SDK logs through the application's callback only.
  if [[ -s $work/$name.err ]]; then echo "$name wrote to stderr:"; cat "$work/$name.err"; exit 1; fi
  grep -q "following stream 'installed'" "$work/$name.out" ||
    { echo "$name: the SDK's log did not reach its callback"; exit 1; }
done
echo "installed SDK: C, C++17 and pkg-config consumers verified frames"
