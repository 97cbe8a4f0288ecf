#!/usr/bin/env bash
# The whole test suite, from a fresh clone: installs dependencies, builds, runs
# every ctest test, then rebuilds with ASan+UBSan and runs the tests of the code
# that reads untrusted input (label `untrusted`) under the sanitizers.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
jobs=$(nproc)
# Line tables are enough for the backtraces CI prints, and full debug info
# costs about a third of the compile time; the sanitizer build runs at -O1
# (ASan's recommendation), which compiles in half the time of -O2. Warnings
# are the main build's to refuse: -O1 warns differently (maybe-uninitialized).
ci_flags=(-DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG")
sanitize_flags=(-DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG")

echo "== build (RelWithDebInfo) =="
"$root/deploy/build.sh" "$root/build" -DLUNGSTREAM_WERROR=ON "${ci_flags[@]}"
echo "== tests =="
ctest --test-dir "$root/build" --output-on-failure --parallel "$jobs" --timeout 600 --no-tests=error

echo "== build (address + undefined sanitizers; the untrusted-input tests only) =="
LUNGSTREAM_TARGET=lungstream_untrusted_tests \
  "$root/deploy/build.sh" "$root/build-sanitize" -DLUNGSTREAM_SANITIZE=ON "${sanitize_flags[@]}"
echo "== tests under the sanitizers (label untrusted) =="
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir "$root/build-sanitize" --output-on-failure --parallel "$jobs" --no-tests=error \
  --timeout 900 -L untrusted

# What a headset application links: the client SDK and the headless client
# configured alone, without Vulkan, glslang, assimp or the server (the ldd
# check in tests/sdk covers the shared library of the main build).
echo "== build the client SDK alone (LUNGSTREAM_SDK_ONLY) =="
cmake -S "$root" -B "$root/build-sdk" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DLUNGSTREAM_SDK_ONLY=ON -DLUNGSTREAM_BUILD_TESTS=OFF -DLUNGSTREAM_WERROR=ON "${ci_flags[@]}" >/dev/null
cmake --build "$root/build-sdk" --parallel "$jobs" --target lungstream_sdk lungstream-client

# libFuzzer targets, one per decoder of network data (tests/fuzz). libFuzzer
# needs clang, so they build in their own CMake tree; each runs for
# LUNGSTREAM_FUZZ_SECONDS from a seed corpus the build generates.
echo "== fuzz (clang + libFuzzer, ASan, UBSan) =="
cmake -S "$root/tests/fuzz" -B "$root/build-fuzz" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DLUNGSTREAM_FUZZ_SECONDS=5 >/dev/null
cmake --build "$root/build-fuzz" --parallel "$jobs"
ctest --test-dir "$root/build-fuzz" --output-on-failure --parallel "$jobs" -L fuzz
echo "== fuzz passed =="
echo "== all tests passed =="
