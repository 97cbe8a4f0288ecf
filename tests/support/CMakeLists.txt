# What the multi-process tests and benchmarks share: child processes, and an
# in-process client that waits for a stream.
add_library(lungstream_test_support STATIC process.cpp stream_watch.cpp)
target_include_directories(lungstream_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The SDK's internal library, not liblungstream_sdk.so: the programs that link
# this also publish with lungstream::proto (see tests/sdk/CMakeLists.txt).
target_link_libraries(lungstream_test_support PUBLIC lungstream_sdk_internal PRIVATE lungstream::warnings)
