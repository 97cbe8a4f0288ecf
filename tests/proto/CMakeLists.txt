# The codec on the protocol messages (lungstream/proto/stream_codec.h) and the
# message parsers. The round trip carries the label "codec"; the tests on
# hostile and truncated messages carry "untrusted", which CI runs again under
# ASan and UBSan.
add_executable(lungstream_proto_tests stream_codec_test.cpp)
target_link_libraries(lungstream_proto_tests PRIVATE lungstream::proto GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_proto_tests LABELS codec)

add_executable(lungstream_proto_untrusted_tests untrusted_test.cpp)
target_link_libraries(lungstream_proto_untrusted_tests
  PRIVATE lungstream::proto GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_proto_untrusted_tests LABELS codec untrusted)
