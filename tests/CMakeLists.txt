include(GoogleTest)
add_subdirectory(pv)
