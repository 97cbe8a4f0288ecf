# DDS Security: the preflight of --security folders, and secured servers and
# headsets over real Cyclone DDS on the loopback profile (domains 60-79).
# The test PKI (deploy/security/make-pki.sh) is made once per ctest run by the
# fixture security_test_pki, which every test here requires.
find_package(OpenSSL REQUIRED)  # a test reads the certificates make-pki.sh issues
add_library(lungstream_security_test_pki STATIC pki.cpp)
target_compile_definitions(lungstream_security_test_pki PUBLIC
  LUNGSTREAM_MAKE_PKI="${PROJECT_SOURCE_DIR}/deploy/security/make-pki.sh"
  LUNGSTREAM_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
target_include_directories(lungstream_security_test_pki PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lungstream_security_test_pki PRIVATE lungstream::warnings)

add_executable(lungstream_security_make_test_pki make_test_pki.cpp)
target_link_libraries(lungstream_security_make_test_pki
  PRIVATE lungstream_security_test_pki lungstream::warnings)
add_test(NAME security_make_test_pki COMMAND lungstream_security_make_test_pki)
set_tests_properties(security_make_test_pki PROPERTIES FIXTURES_SETUP security_test_pki
  LABELS "security;untrusted")

# Every discovered test of TARGET requires the PKI fixture; SERIAL ones run
# alone (each starts servers that use a core).
function(lungstream_security_tests target)
  cmake_parse_arguments(arg "SERIAL" "" "" ${ARGN})
  lungstream_discover_tests(${target} ${arg_UNPARSED_ARGUMENTS})
  set(properties "FIXTURES_REQUIRED security_test_pki")
  if(arg_SERIAL)
    string(APPEND properties " RUN_SERIAL TRUE TIMEOUT 300")
  endif()
  set(script ${CMAKE_CURRENT_BINARY_DIR}/${target}_fixture.cmake)
  file(WRITE ${script}
    "if(${target}_TESTS)\n"
    "  set_tests_properties(\${${target}_TESTS} PROPERTIES ${properties})\n"
    "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${script})
endfunction()

add_executable(lungstream_security_preflight_tests preflight_test.cpp)
target_link_libraries(lungstream_security_preflight_tests
  PRIVATE lungstream_security_test_pki lungstream::proto OpenSSL::Crypto GTest::gtest_main
          lungstream::warnings)
lungstream_security_tests(lungstream_security_preflight_tests LABELS security untrusted)
add_dependencies(lungstream_untrusted_tests lungstream_security_make_test_pki)

add_executable(lungstream_security_dds_tests secured_dds_test.cpp)
target_link_libraries(lungstream_security_dds_tests
  PRIVATE lungstream_security_test_pki lungstream::proto GTest::gtest_main lungstream::warnings)
target_compile_definitions(lungstream_security_dds_tests
  PRIVATE LUNGSTREAM_LOOPBACK_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml")
lungstream_security_tests(lungstream_security_dds_tests LABELS security dds)

# Servers and clients as processes, and the loopback capture (tcpdump, as
# root). One at a time (RUN_SERIAL): each starts a server that uses a core.
find_program(LUNGSTREAM_TCPDUMP tcpdump PATHS /usr/sbin /usr/bin)
if(NOT LUNGSTREAM_TCPDUMP)
  set(LUNGSTREAM_TCPDUMP /usr/bin/tcpdump)  # the test names it missing (deploy/install-deps.sh)
endif()
# The bench's LoopbackCapture captures and measures the loopback traffic.
set(loopback_capture_dir ${PROJECT_SOURCE_DIR}/tests/bench/lungstream_bench)
add_executable(lungstream_security_stream_tests secured_stream_test.cpp
  ${loopback_capture_dir}/loopback_capture.cpp)
target_include_directories(lungstream_security_stream_tests PRIVATE ${loopback_capture_dir})
target_link_libraries(lungstream_security_stream_tests
  PRIVATE lungstream_security_test_pki lungstream_test_support lungstream::proto
          nlohmann_json::nlohmann_json GTest::gtest_main lungstream::warnings)
target_compile_definitions(lungstream_security_stream_tests PRIVATE
  LUNGSTREAM_SERVER_BIN="$<TARGET_FILE:lungstream-server>"
  LUNGSTREAM_CLIENT_BIN="$<TARGET_FILE:lungstream-client>"
  LUNGSTREAM_TCPDUMP="${LUNGSTREAM_TCPDUMP}"
  LUNGSTREAM_LOOPBACK_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml")
add_dependencies(lungstream_security_stream_tests lungstream-server lungstream-client)
lungstream_security_tests(lungstream_security_stream_tests SERIAL LABELS security integration)
