include(GoogleTest)
add_subdirectory(pv)
add_subdirectory(bench)
