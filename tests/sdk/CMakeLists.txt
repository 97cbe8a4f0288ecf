# The client SDK: its internals on their own (frame chain, connection state,
# the C API's struct_size rule), the client over real Cyclone DDS on the
# loopback profile (C++ and C API), allocation failures at the C API, and the
# shared library as a headset app gets it (dependencies, exported symbols,
# installed and consumed out of tree, C and C++17).
#
# Test programs that also publish with lungstream::proto link
# lungstream_sdk_internal, not liblungstream_sdk.so: the shared library
# carries its own copy of the lungstream.v1 messages, and protobuf refuses a
# second registration of one .proto in a process.
add_executable(lungstream_sdk_tests frame_chain_test.cpp connection_test.cpp struct_size_test.cpp
  clock_filter_test.cpp)
target_include_directories(lungstream_sdk_tests PRIVATE ${PROJECT_SOURCE_DIR}/clients/sdk/src)
target_link_libraries(lungstream_sdk_tests
  PRIVATE lungstream_sdk_internal GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_sdk_tests LABELS sdk untrusted)

# sample()'s engine on synthetic frames (no DDS): history, interpolation,
# playout delay, conventions, normals, buffer checks.
add_executable(lungstream_presentation_tests presentation_test.cpp)
target_include_directories(lungstream_presentation_tests PRIVATE ${PROJECT_SOURCE_DIR}/clients/sdk/src)
target_link_libraries(lungstream_presentation_tests
  PRIVATE lungstream_sdk_internal GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_presentation_tests LABELS sdk)

add_executable(lungstream_sdk_dds_tests client_test.cpp identity_test.cpp lifetime_test.cpp
  c_api_test.cpp trust_test.cpp)
target_link_libraries(lungstream_sdk_dds_tests
  PRIVATE lungstream_sdk_internal lungstream_test_support zstd::libzstd_shared GTest::gtest_main
          lungstream::warnings)
target_compile_definitions(lungstream_sdk_dds_tests
  PRIVATE LUNGSTREAM_LOOPBACK_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml")
# A peer inventing stream ids, in a process of its own (trust_test.cpp).
add_executable(lungstream_sdk_key_flood key_flood.cpp)
target_link_libraries(lungstream_sdk_key_flood PRIVATE lungstream::proto lungstream::warnings)
target_compile_definitions(lungstream_sdk_dds_tests
  PRIVATE LUNGSTREAM_KEY_FLOOD="$<TARGET_FILE:lungstream_sdk_key_flood>")
add_dependencies(lungstream_sdk_dds_tests lungstream_sdk_key_flood)
lungstream_discover_tests(lungstream_sdk_dds_tests LABELS sdk dds untrusted)

# The registration C API: fits, refusals, the tracker, its structs, and
# ClientStatus.registration over real Cyclone DDS (domain 196).
add_executable(lungstream_sdk_c_registration_tests c_api_registration_test.cpp)
target_link_libraries(lungstream_sdk_c_registration_tests
  PRIVATE lungstream_sdk_internal GTest::gtest_main lungstream::warnings)
target_compile_definitions(lungstream_sdk_c_registration_tests
  PRIVATE LUNGSTREAM_LOOPBACK_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml")
lungstream_discover_tests(lungstream_sdk_c_registration_tests LABELS sdk dds untrusted)

# The clock estimate over DDS against the server's own time responder,
# whose two sources compile
# in here rather than linking the whole server.
add_executable(lungstream_sdk_clock_tests clock_sync_test.cpp
  ${PROJECT_SOURCE_DIR}/server/src/time_answers.cpp ${PROJECT_SOURCE_DIR}/server/src/time_responder.cpp)
target_include_directories(lungstream_sdk_clock_tests PRIVATE ${PROJECT_SOURCE_DIR}/server/src)
target_link_libraries(lungstream_sdk_clock_tests
  PRIVATE lungstream_sdk_internal GTest::gtest_main lungstream::warnings)
target_compile_definitions(lungstream_sdk_clock_tests
  PRIVATE LUNGSTREAM_LOOPBACK_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml")
lungstream_discover_tests(lungstream_sdk_clock_tests LABELS sdk dds untrusted)

# Every allocation of the calling thread fails in turn: the C API answers
# LUNGSTREAM_ERROR_OUT_OF_MEMORY and never lets the exception out. Its own
# program, since it replaces operator new.
add_executable(lungstream_sdk_oom_tests oom_test.cpp)
target_link_libraries(lungstream_sdk_oom_tests
  PRIVATE lungstream_sdk_internal GTest::gtest_main lungstream::warnings)
target_compile_definitions(lungstream_sdk_oom_tests
  PRIVATE LUNGSTREAM_LOOPBACK_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml")
lungstream_discover_tests(lungstream_sdk_oom_tests LABELS sdk untrusted)

# A headset app links the SDK alone: the shared library must not pull in
# Vulkan or assimp, and exports only the C API and lungstream::sdk.
add_test(NAME lungstream_sdk_links_no_vulkan_or_assimp
  COMMAND ${CMAKE_COMMAND} -DLIBRARY=$<TARGET_FILE:lungstream_sdk>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_dependencies.cmake)
add_test(NAME lungstream_sdk_exports_only_its_api
  COMMAND ${CMAKE_COMMAND} -DLIBRARY=$<TARGET_FILE:lungstream_sdk>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.cmake)
set_tests_properties(lungstream_sdk_links_no_vulkan_or_assimp lungstream_sdk_exports_only_its_api
  PROPERTIES LABELS sdk)

# The C header compiles as C99 and the shared library links from C.
add_executable(lungstream_sdk_c_smoke c_api_smoke.c)
set_target_properties(lungstream_sdk_c_smoke PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_compile_options(lungstream_sdk_c_smoke PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(lungstream_sdk_c_smoke PRIVATE lungstream_sdk)
add_test(NAME lungstream_sdk_c_smoke COMMAND lungstream_sdk_c_smoke)
set_tests_properties(lungstream_sdk_c_smoke PROPERTIES LABELS "sdk;untrusted")
add_dependencies(lungstream_untrusted_tests lungstream_sdk_c_smoke)

# The installed SDK, used as a headset app would: cmake --install into a
# prefix, a C and a C++17 consumer configured out of tree against that
# prefix only (CMake package and pkg-config), run against the real server
# over loopback until they verify frames. Needs the server, so not in the
# SDK-only build.
if(NOT LUNGSTREAM_SDK_ONLY)
  add_test(NAME lungstream_sdk_installed_consumers
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/installed_consumers.sh
            ${PROJECT_BINARY_DIR} $<TARGET_FILE:lungstream-server>
            ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_CURRENT_BINARY_DIR}/installed
            ${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml 222)
  set_tests_properties(lungstream_sdk_installed_consumers PROPERTIES
    LABELS "sdk;integration" RUN_SERIAL TRUE TIMEOUT 600)
endif()
