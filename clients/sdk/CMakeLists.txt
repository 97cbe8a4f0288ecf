# lungstream::sdk: the client library (C++ API) and liblungstream_sdk.so (the
# same with the C API, for engines). Codec and wire only: never Vulkan or assimp
# (tests/sdk checks the shared library's dependencies).
add_library(lungstream_sdk STATIC src/client.cpp src/frame_chain.cpp)
add_library(lungstream::sdk ALIAS lungstream_sdk)
target_include_directories(lungstream_sdk PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lungstream_sdk
  PUBLIC lungstream::codec lungstream::proto
  PRIVATE spdlog::spdlog Threads::Threads lungstream::warnings)
set_target_properties(lungstream_sdk PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(lungstream_sdk_c SHARED src/c_api.cpp)
add_library(lungstream::sdk_c ALIAS lungstream_sdk_c)
set_target_properties(lungstream_sdk_c PROPERTIES OUTPUT_NAME lungstream_sdk
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(lungstream_sdk_c PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lungstream_sdk_c PRIVATE lungstream_sdk lungstream::warnings)
