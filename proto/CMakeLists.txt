# lungstream::proto: the wire. Generated protobuf (lungstream.v1) and Cyclone
# DDS (Envelope) sources in one library; warnings are silenced for the
# generated sources only, and their headers are included as system headers.
# It also holds the glue between the codec's plain structs and the messages.
include(${CycloneDDS_DIR}/idlc/Generate.cmake)
find_package(OpenSSL REQUIRED)  # the preflight of DDS Security folders

set(_proto_files
  ${CMAKE_CURRENT_SOURCE_DIR}/lungstream/v1/stream.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/lungstream/v1/frame.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/lungstream/v1/control.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/lungstream/v1/breath.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/lungstream/v1/time.proto)
set(_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${_gen_dir}/lungstream/v1)
protobuf_generate(LANGUAGE cpp OUT_VAR _proto_sources PROTOS ${_proto_files}
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${_gen_dir})

# idlc writes lungstream/v1/envelope.{c,h} under gen/ (BASE_DIR keeps the path).
idlc_generate(TARGET lungstream_envelope_idl FILES lungstream/v1/envelope.idl
  BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/lungstream/v1)
get_target_property(_idl_sources lungstream_envelope_idl INTERFACE_SOURCES)
set(_generated ${_proto_sources} ${_idl_sources})

# The generated code compiles in its own object library, without our warning
# set (-w); its objects go into lungstream_proto, whose own sources get the
# warnings. The generated headers are SYSTEM includes for the same reason.
add_library(lungstream_proto_generated OBJECT ${_generated})
add_dependencies(lungstream_proto_generated lungstream_envelope_idl_generate)
target_compile_options(lungstream_proto_generated PRIVATE -w)
target_include_directories(lungstream_proto_generated
  PRIVATE ${_gen_dir} ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/lungstream/v1)
target_link_libraries(lungstream_proto_generated PRIVATE protobuf::libprotobuf CycloneDDS::ddsc)
set_target_properties(lungstream_proto_generated PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(lungstream_proto STATIC src/parse.cpp src/dds.cpp src/protobuf_log.cpp src/stream_codec.cpp
  src/security_preflight.cpp src/security_qos.cpp src/security_domain_config.cpp
  $<TARGET_OBJECTS:lungstream_proto_generated>)
add_library(lungstream::proto ALIAS lungstream_proto)
add_dependencies(lungstream_proto lungstream_proto_generated)
target_include_directories(lungstream_proto PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(lungstream_proto SYSTEM PUBLIC ${_gen_dir} ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(lungstream_proto
  PUBLIC lungstream::core lungstream::codec protobuf::libprotobuf CycloneDDS::ddsc
  PRIVATE spdlog::spdlog OpenSSL::Crypto ${CMAKE_DL_LIBS} lungstream::warnings)
set_target_properties(lungstream_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into liblungstream_sdk.so

# DDS Security: OpenSSL checks a --security folder before Cyclone loads its
# plugins, which Debian keeps beside libddsc in libddsc0debian/. The folder
# found here is tried first; security_qos.cpp searches at run time too.
get_target_property(_ddsc_location CycloneDDS::ddsc LOCATION)
get_filename_component(_ddsc_dir "${_ddsc_location}" DIRECTORY)
find_library(LUNGSTREAM_DDS_SECURITY_AUTH NAMES dds_security_auth
  HINTS ${_ddsc_dir} PATH_SUFFIXES libddsc0debian)
if(LUNGSTREAM_DDS_SECURITY_AUTH)
  get_filename_component(_security_plugin_dir "${LUNGSTREAM_DDS_SECURITY_AUTH}" DIRECTORY)
  set_property(SOURCE src/security_qos.cpp APPEND PROPERTY COMPILE_DEFINITIONS
    LUNGSTREAM_DDS_SECURITY_PLUGIN_DIR="${_security_plugin_dir}")
else()
  message(STATUS "DDS Security plugins not found beside ${_ddsc_dir}: searched at run time")
endif()
