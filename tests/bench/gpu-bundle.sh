#!/usr/bin/env bash
# Packs lungstream-bench for a GPU machine that has none of our build
# dependencies (the lent NVIDIA machines have CUDA, no Debian -dev packages and
# no network): the stripped benchmark, every shared library it loads except
# glibc's own, and the Vulkan loader it dlopens, into one folder under 64 MiB
# that the device tool can carry. tests/bench/gpu.sh runs from it when present.
# The target needs glibc 2.36 or newer (Debian 12's; Ubuntu 24.04 has 2.39).
# Usage: tests/bench/gpu-bundle.sh [BUILD_DIR] [BUNDLE_DIR]   (default build, .gpu-bundle)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
bundle=${2:-$root/.gpu-bundle}
bench="$build/tests/bench/lungstream_bench/lungstream-bench"

# Always through the build, so a stale benchmark is never packed.
[[ -f "$build/build.ninja" ]] || cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >&2
cmake --build "$build" --target lungstream-bench --parallel "$(nproc)" >&2

rm -rf "$bundle"
mkdir -p "$bundle/lib" "$bundle/lib-cxx"
strip --strip-debug -o "$bundle/lungstream-bench" "$bench"
# glibc and the dynamic loader come from the target machine; everything else
# travels. The C++ runtime goes apart, in lib-cxx: gpu.sh uses it only if the
# machine's own is too old, so a newer one stays in charge for the GPU driver.
glibc='^(ld-linux.*|libc|libm|libmvec|libdl|libpthread|librt|libresolv|libutil|libanl|libnss_.*|libBrokenLocale)\.so'
cxx='^(libstdc\+\+|libgcc_s)\.so'
ldd "$bench" | awk '$2 == "=>" && $3 ~ /^\// {print $3}' | while read -r lib; do
  name=$(basename "$lib")
  if [[ "$name" =~ $glibc ]]; then continue; fi
  if [[ "$name" =~ $cxx ]]; then cp -L "$lib" "$bundle/lib-cxx/$name"; else cp -L "$lib" "$bundle/lib/$name"; fi
done
ldconfig=$(command -v ldconfig || echo /sbin/ldconfig)
# The x86-64 loader (an i386 one may be listed too); no early exit: pipefail.
loader=$("$ldconfig" -p | awk '/libvulkan\.so\.1 .*x86-64/ && !found {print $NF; found = 1}')
if [[ -z "$loader" ]]; then
  echo "gpu-bundle.sh: no x86-64 libvulkan.so.1 here to pack (apt-get install libvulkan1)" >&2
  exit 1
fi
cp -L "$loader" "$bundle/lib/libvulkan.so.1"

# Check: with the bundle first on the path, every library but glibc's must
# resolve into it (the system still has them all here, so "not found" alone
# would prove nothing).
outside=$(LD_LIBRARY_PATH="$bundle/lib:$bundle/lib-cxx" ldd "$bundle/lungstream-bench" |
  awk -v bundle="$bundle/" '$2 == "=>" {print $1, $3}' | while read -r name path; do
    if [[ "$name" =~ $glibc ]]; then continue; fi
    [[ "$path" == "$bundle/"* ]] || echo "$name => $path"
  done)
if [[ -n "$outside" ]]; then
  echo "gpu-bundle.sh: libraries not in the bundle: $outside" >&2
  exit 1
fi
size=$(du -sm "$bundle" | cut -f1)
echo "gpu-bundle.sh: $bundle holds lungstream-bench and $(ls "$bundle/lib" "$bundle/lib-cxx" | grep -c '\.so') libraries, $size MiB" >&2
if (( size > 60 )); then
  echo "gpu-bundle.sh: over the 60 MiB the device tool can carry beside the tree" >&2
  exit 1
fi
