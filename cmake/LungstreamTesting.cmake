# lungstream_discover_tests(TARGET LABELS label...): registers every GoogleTest
# case of TARGET with ctest and gives each all the labels. (gtest_discover_tests
# splits a list given in PROPERTIES, so "mesh;untrusted" would lose a label;
# the labels are applied by a small script ctest runs after discovery instead.)
include(GoogleTest)

function(lungstream_discover_tests target)
  cmake_parse_arguments(arg "" "" "LABELS" ${ARGN})
  gtest_discover_tests(${target} TEST_LIST ${target}_TESTS DISCOVERY_TIMEOUT 60)
  set(script ${CMAKE_CURRENT_BINARY_DIR}/${target}_labels.cmake)
  string(JOIN ";" labels ${arg_LABELS})
  file(WRITE ${script}
    "if(${target}_TESTS)\n"
    "  set_tests_properties(\${${target}_TESTS} PROPERTIES LABELS \"${labels}\")\n"
    "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${script})
endfunction()
