# The codec's tests. Round trips carry the label "codec"; every decoder test
# (golden bytes, truncation, hostile input) carries "untrusted", which CI runs
# again under ASan and UBSan.
add_executable(lungstream_codec_tests codec_test.cpp huge_pages_test.cpp)
target_link_libraries(lungstream_codec_tests PRIVATE lungstream::codec GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_codec_tests LABELS codec)

add_executable(lungstream_codec_untrusted_tests untrusted_test.cpp)
target_link_libraries(lungstream_codec_untrusted_tests
  PRIVATE lungstream::codec GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_codec_untrusted_tests LABELS codec untrusted)

# Decompression bombs against the stream description (zstd makes them).
add_executable(lungstream_codec_bomb_tests bomb_test.cpp)
target_link_libraries(lungstream_codec_bomb_tests
  PRIVATE lungstream::codec zstd::libzstd_shared GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_codec_bomb_tests LABELS codec untrusted)

# lungstream-bench codec end to end on a small lung: it exits 0 only when
# every frame came back bit for bit, and prints every key of the issue.
if(NOT LUNGSTREAM_SDK_ONLY)
add_test(NAME lungstream_bench_codec_smoke
  COMMAND lungstream-bench codec --mesh builtin:2000 --seconds 1 --reference-samples 1 --json)
set_tests_properties(lungstream_bench_codec_smoke PROPERTIES LABELS codec
  PASS_REGULAR_EXPRESSION "\"vertices\".*\"hz\".*\"frames\".*\"step_mm\".*\"max_error_mm\".*\"bits_per_vertex_per_frame\".*\"keyframe_bits_per_vertex\".*\"raw_float_bytes_per_frame\".*\"zstd_float_bytes_per_frame\".*\"draco_bytes_per_frame\".*\"encode_ms_per_frame\".*\"decode_ms_per_frame\".*\"decode_checksum_ratio_to_floor\".*\"join_ratio_to_floor\"")
endif()

# The block-wise passes against the whole-frame ones (reads the codec's
# internal streaming hash, so it sees the codec's sources).
add_executable(lungstream_codec_block_tests block_pass_test.cpp)
target_include_directories(lungstream_codec_block_tests PRIVATE ${PROJECT_SOURCE_DIR}/compute/codec/src)
target_link_libraries(lungstream_codec_block_tests
  PRIVATE lungstream::codec GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_codec_block_tests LABELS codec)
# The same on the narrower loops (the default run takes the widest the CPU has).
foreach(path portable avx2)
  add_test(NAME codec_block_passes_on_${path}
    COMMAND lungstream_codec_block_tests --gtest_filter=BlockPasses.*)
  set_tests_properties(codec_block_passes_on_${path} PROPERTIES
    ENVIRONMENT LUNGSTREAM_CPU_KERNEL=${path} LABELS codec)
endforeach()
