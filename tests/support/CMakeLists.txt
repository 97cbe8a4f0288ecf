# What the multi-process tests and benchmarks share: child processes.
add_library(lungstream_test_support STATIC process.cpp)
target_include_directories(lungstream_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lungstream_test_support PRIVATE lungstream::warnings)
