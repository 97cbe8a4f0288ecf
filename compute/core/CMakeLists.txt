# lungstream::core: the vocabulary every module shares (the Result type, the
# huge-page allocator for large buffers).
add_library(lungstream_core INTERFACE)
add_library(lungstream::core ALIAS lungstream_core)
target_include_directories(lungstream_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(lungstream_core INTERFACE cxx_std_20)
