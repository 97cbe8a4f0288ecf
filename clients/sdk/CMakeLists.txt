# lungstream::sdk: liblungstream_sdk.so, the client library a headset app
# ships, with its C API (lungstream_sdk.h) and C++ API (client.h). Codec and
# wire only: never Vulkan or assimp (tests/sdk checks the dependencies and
# the export list).
#
# Every source compiles once, with hidden visibility, into
# lungstream_sdk_objects. The shared library is made of them, and exports.map
# keeps its dynamic symbols to the C API and lungstream::sdk, so protobuf, fmt
# and codec symbols never clash with an engine's own. lungstream_sdk_internal
# is the same objects as a static library, for the SDK's own tests and the
# in-tree programs that reach past the public API.
include(GNUInstallDirs)

# The version is set in lungstream_sdk.h alone (a change there configures again).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS include/lungstream/sdk/lungstream_sdk.h)
file(STRINGS include/lungstream/sdk/lungstream_sdk.h _version_lines
  REGEX "^#define LUNGSTREAM_SDK_VERSION_(MAJOR|MINOR|PATCH) ")
foreach(_part MAJOR MINOR PATCH)
  string(REGEX REPLACE ".*LUNGSTREAM_SDK_VERSION_${_part} ([0-9]+).*" "\\1"
         LUNGSTREAM_SDK_VERSION_${_part} "${_version_lines}")
endforeach()
set(LUNGSTREAM_SDK_VERSION
  ${LUNGSTREAM_SDK_VERSION_MAJOR}.${LUNGSTREAM_SDK_VERSION_MINOR}.${LUNGSTREAM_SDK_VERSION_PATCH})

add_library(lungstream_sdk_objects OBJECT
  src/version.cpp
  src/log.cpp
  src/connection.cpp
  src/description.cpp
  src/frame_chain.cpp
  src/server_clock.cpp
  src/clock_filter.cpp
  src/clock_sync.cpp
  src/client.cpp
  src/discovery.cpp
  src/c_api.cpp
  src/c_api_registration.cpp
  src/registration_transform.cpp
  src/registration_point_fit.cpp
  src/registration_fiducials.cpp
  src/registration_csv.cpp
  src/registration_surface_index.cpp
  src/registration_icp.cpp
  src/registration_tracking.cpp
  src/frame_history.cpp
  src/playout_delay.cpp
  src/vertex_convention.cpp
  src/vertex_transform.cpp
  src/normals.cpp
  src/frame_normals.cpp
  src/presenter.cpp)
target_include_directories(lungstream_sdk_objects
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(lungstream_sdk_objects PRIVATE LUNGSTREAM_SDK_BUILDING)
target_link_libraries(lungstream_sdk_objects
  PUBLIC lungstream::codec lungstream::proto
  PRIVATE fmt::fmt-header-only Threads::Threads Eigen3::Eigen nanoflann::nanoflann
          lungstream::warnings)
set_target_properties(lungstream_sdk_objects PROPERTIES
  POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

add_library(lungstream_sdk_internal STATIC)
target_link_libraries(lungstream_sdk_internal PUBLIC lungstream_sdk_objects)

add_library(lungstream_sdk SHARED)
add_library(lungstream::sdk ALIAS lungstream_sdk)
set_target_properties(lungstream_sdk PROPERTIES
  EXPORT_NAME sdk VERSION ${LUNGSTREAM_SDK_VERSION} SOVERSION ${LUNGSTREAM_SDK_VERSION_MAJOR}
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/exports.map)
target_include_directories(lungstream_sdk PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lungstream_sdk PRIVATE lungstream_sdk_objects)
target_link_options(lungstream_sdk PRIVATE
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map -Wl,--no-undefined -Wl,--as-needed)

# cmake --install: the library, the headers, a CMake package
# (find_package(lungstream_sdk) gives lungstream::sdk) and lungstream_sdk.pc.
include(CMakePackageConfigHelpers)
# The libraries it needs beyond glibc and the C++ runtime (Cyclone DDS,
# protobuf, zstd, meshoptimizer and theirs) are installed beside it, and it
# finds them there ($ORIGIN, as DT_RPATH so their own dependencies are found
# there too): the prefix's lib/ is all a headset app has to carry.
set_target_properties(lungstream_sdk PROPERTIES INSTALL_RPATH "$ORIGIN")
target_link_options(lungstream_sdk PRIVATE -Wl,--disable-new-dtags)
install(TARGETS lungstream_sdk EXPORT lungstream_sdk_targets
  RUNTIME_DEPENDENCY_SET lungstream_sdk_dependencies
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT sdk NAMELINK_COMPONENT sdk)
install(RUNTIME_DEPENDENCY_SET lungstream_sdk_dependencies
  PRE_EXCLUDE_REGEXES "^ld-linux" "^libc\\.so" "^libm\\.so" "^libdl\\.so" "^librt\\.so"
                      "^libpthread\\.so" "^libstdc\\+\\+\\.so" "^libgcc_s\\.so"
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT sdk)
# Debian's libraries carry a RUNPATH of their own (libddsc's points at
# ../lib/x86_64-linux-gnu), which would send their dependencies' lookup back
# to the system: the bundled copies look beside themselves instead.
find_program(LUNGSTREAM_PATCHELF patchelf)
if(LUNGSTREAM_PATCHELF)
  install(CODE "
    file(GLOB _bundled LIST_DIRECTORIES false \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/lib*.so.*\")
    foreach(_lib IN LISTS _bundled)
      if(NOT IS_SYMLINK \"\${_lib}\" AND NOT _lib MATCHES \"liblungstream_sdk\")
        execute_process(COMMAND \"${LUNGSTREAM_PATCHELF}\" --set-rpath \"\$ORIGIN\" \"\${_lib}\"
                        RESULT_VARIABLE _rc)
        if(NOT _rc EQUAL 0)
          message(FATAL_ERROR \"patchelf failed on \${_lib}\")
        endif()
      endif()
    endforeach()" COMPONENT sdk)
else()
  message(WARNING "patchelf not found: the SDK's bundled libraries keep their own RUNPATH "
                  "(deploy/install-deps.sh installs it)")
endif()
install(DIRECTORY include/lungstream DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT sdk)
install(EXPORT lungstream_sdk_targets NAMESPACE lungstream::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lungstream_sdk FILE lungstream_sdkTargets.cmake
  COMPONENT sdk)
configure_package_config_file(lungstream_sdkConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/lungstream_sdkConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lungstream_sdk)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lungstream_sdkConfigVersion.cmake
  VERSION ${LUNGSTREAM_SDK_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lungstream_sdkConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/lungstream_sdkConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lungstream_sdk COMPONENT sdk)
file(RELATIVE_PATH LUNGSTREAM_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(lungstream_sdk.pc.in ${CMAKE_CURRENT_BINARY_DIR}/lungstream_sdk.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lungstream_sdk.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT sdk)
