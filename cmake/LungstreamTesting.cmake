# lungstream_discover_tests(TARGET LABELS label...): registers every GoogleTest
# case of TARGET with ctest and gives each all the labels. (gtest_discover_tests
# splits a list given in PROPERTIES, so "mesh;untrusted" would lose a label;
# the labels are applied by a small script ctest runs after discovery instead.)
# Test executables labelled `untrusted` are also dependencies of the target
# lungstream_untrusted_tests, so the sanitizer pass builds only what it runs.
include(GoogleTest)
if(NOT TARGET lungstream_untrusted_tests)
  add_custom_target(lungstream_untrusted_tests)
endif()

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
  if("untrusted" IN_LIST arg_LABELS)
    add_dependencies(lungstream_untrusted_tests ${target})
  endif()
endfunction()
