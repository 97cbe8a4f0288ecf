# lungstream::shaders: the GLSL compute shaders and the viewer's graphics shaders, compiled to SPIR-V by
# glslangValidator at build time and embedded as uint32_t arrays. Editing a
# shader file (or grid.glsl, which deform.comp includes) regenerates its
# header and relinks whatever uses it.
if(TARGET glslang::glslangValidator)
  set(LUNGSTREAM_GLSLANG_VALIDATOR $<TARGET_FILE:glslang::glslangValidator>)
else()
  find_program(LUNGSTREAM_GLSLANG_VALIDATOR glslangValidator REQUIRED)
endif()

set(_spirv_dir ${CMAKE_CURRENT_BINARY_DIR}/spirv)
set(_spirv_headers)
foreach(file deform.comp normals.comp mesh_vertex.vert mesh_fragment.frag)
  get_filename_component(shader ${file} NAME_WE)
  set(_header ${_spirv_dir}/${shader}_spirv.h)
  add_custom_command(
    OUTPUT ${_header}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_spirv_dir}
    COMMAND ${LUNGSTREAM_GLSLANG_VALIDATOR} -V --target-env vulkan1.1 --quiet
            --vn ${shader}_spirv_words -o ${_header} ${CMAKE_CURRENT_SOURCE_DIR}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${file} ${CMAKE_CURRENT_SOURCE_DIR}/grid.glsl
    COMMENT "glslangValidator ${file}"
    VERBATIM)
  list(APPEND _spirv_headers ${_header})
endforeach()

add_library(lungstream_shaders STATIC spirv.cpp ${_spirv_headers})
add_library(lungstream::shaders ALIAS lungstream_shaders)
target_include_directories(lungstream_shaders PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${_spirv_dir})
target_link_libraries(lungstream_shaders PRIVATE lungstream::warnings)
