# The codec's tests. Round trips carry the label "codec"; every decoder test
# (golden bytes, truncation, hostile input) carries "untrusted", which CI runs
# again under ASan and UBSan.
add_executable(lungstream_codec_tests codec_test.cpp)
target_link_libraries(lungstream_codec_tests PRIVATE lungstream::codec GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_codec_tests LABELS codec)

add_executable(lungstream_codec_untrusted_tests untrusted_test.cpp)
target_link_libraries(lungstream_codec_untrusted_tests
  PRIVATE lungstream::codec GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_codec_untrusted_tests LABELS codec untrusted)
