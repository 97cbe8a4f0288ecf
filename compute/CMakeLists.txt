add_subdirectory(core)
add_subdirectory(pv)
add_subdirectory(mesh)
add_subdirectory(vulkan)
