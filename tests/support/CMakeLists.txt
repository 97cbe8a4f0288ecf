# What the multi-process tests and benchmarks share: child processes, and an
# in-process client that waits for a stream.
add_library(lungstream_test_support STATIC process.cpp stream_watch.cpp)
target_include_directories(lungstream_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lungstream_test_support PUBLIC lungstream::sdk PRIVATE lungstream::warnings)
