# The libFuzzer targets, one per decoder of network data. A separate CMake
# tree because libFuzzer needs clang while the main build uses g++:
#   cmake -S tests/fuzz -B build-fuzz -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++
#   cmake --build build-fuzz && ctest --test-dir build-fuzz
# It builds core, codec and proto from their own CMakeLists with coverage
# instrumentation, ASan and UBSan, generates the seed corpus (make_fuzz_corpus)
# and registers one bounded run per target (LUNGSTREAM_FUZZ_SECONDS each).
cmake_minimum_required(VERSION 3.25)
project(lungstream_fuzz LANGUAGES C CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(LUNGSTREAM_FUZZ_SECONDS 5 CACHE STRING "Seconds each fuzz target runs under ctest")

get_filename_component(_root ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
list(APPEND CMAKE_MODULE_PATH ${_root}/cmake)
include(LungstreamWarnings)
find_package(CycloneDDS REQUIRED)
find_package(Protobuf REQUIRED)
find_package(meshoptimizer REQUIRED)
find_package(zstd REQUIRED)
find_package(spdlog REQUIRED)

# Everything in this tree, the library code included, is instrumented.
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
  -fno-sanitize-recover=undefined)
add_link_options(-fsanitize=address,undefined)

add_subdirectory(${_root}/compute/core core)
add_subdirectory(${_root}/compute/codec codec)
add_subdirectory(${_root}/proto proto)

set(_targets stream_info frame frame_payload topology basis control)
foreach(_t IN LISTS _targets)
  add_executable(fuzz_${_t} fuzz_${_t}.cpp)
  target_link_libraries(fuzz_${_t} PRIVATE lungstream::proto lungstream::warnings)
  target_link_options(fuzz_${_t} PRIVATE -fsanitize=fuzzer)
endforeach()

add_executable(make_fuzz_corpus make_fuzz_corpus.cpp)
target_link_libraries(make_fuzz_corpus PRIVATE lungstream::proto lungstream::warnings)
set(_corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus)
add_custom_command(OUTPUT ${_corpus}/.stamp
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${_corpus}
  COMMAND make_fuzz_corpus ${_corpus}
  COMMAND ${CMAKE_COMMAND} -E touch ${_corpus}/.stamp
  DEPENDS make_fuzz_corpus
  COMMENT "Generating the fuzz seed corpus")
add_custom_target(fuzz_corpus ALL DEPENDS ${_corpus}/.stamp)

enable_testing()
foreach(_t IN LISTS _targets)
  # New inputs go to work/<target>; the seeds stay as generated.
  set(_work ${CMAKE_CURRENT_BINARY_DIR}/work/${_t})
  add_test(NAME fuzz_${_t}
    COMMAND sh -c "mkdir -p '${_work}' && exec '$<TARGET_FILE:fuzz_${_t}>' -max_total_time=${LUNGSTREAM_FUZZ_SECONDS} -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 '${_work}' '${_corpus}/${_t}'")
  set_tests_properties(fuzz_${_t} PROPERTIES LABELS "fuzz" TIMEOUT 120)
endforeach()
