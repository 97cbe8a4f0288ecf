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

# The version is set in lungstream_sdk.h alone.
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
  src/client.cpp
  src/discovery.cpp
  src/c_api.cpp)
target_include_directories(lungstream_sdk_objects
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(lungstream_sdk_objects PRIVATE LUNGSTREAM_SDK_BUILDING)
target_link_libraries(lungstream_sdk_objects
  PUBLIC lungstream::codec lungstream::proto
  PRIVATE fmt::fmt-header-only Threads::Threads lungstream::warnings)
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
install(TARGETS lungstream_sdk EXPORT lungstream_sdk_targets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT sdk NAMELINK_COMPONENT sdk)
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
