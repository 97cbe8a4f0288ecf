include(GoogleTest)
add_subdirectory(pv)
add_subdirectory(bench)
add_subdirectory(mesh)
