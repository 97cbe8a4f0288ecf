# DDS Security: the preflight of --security folders, and secured servers and
# headsets over real Cyclone DDS on the loopback profile (domains 60-79).
# The test PKI (deploy/security/make-pki.sh) is made once per ctest run by the
# fixture security_test_pki, which every test here requires.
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

# Every discovered test of TARGET requires the PKI fixture.
function(lungstream_security_tests target)
  lungstream_discover_tests(${target} ${ARGN})
  set(script ${CMAKE_CURRENT_BINARY_DIR}/${target}_fixture.cmake)
  file(WRITE ${script}
    "if(${target}_TESTS)\n"
    "  set_tests_properties(\${${target}_TESTS} PROPERTIES FIXTURES_REQUIRED security_test_pki)\n"
    "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${script})
endfunction()

add_executable(lungstream_security_preflight_tests preflight_test.cpp)
target_link_libraries(lungstream_security_preflight_tests
  PRIVATE lungstream_security_test_pki lungstream::proto GTest::gtest_main lungstream::warnings)
lungstream_security_tests(lungstream_security_preflight_tests LABELS security untrusted)
add_dependencies(lungstream_untrusted_tests lungstream_security_make_test_pki)
