# Fails unless LIBRARY's dynamic symbols are the C API (lungstream_*) and
# lungstream::sdk alone: protobuf messages, the codec, fmt and the SDK's own
# internals stay local, so an engine with its own copies can load the SDK.
execute_process(COMMAND nm -D --defined-only --demangle ${LIBRARY}
  OUTPUT_VARIABLE listing RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "nm -D ${LIBRARY} failed")
endif()
string(REPLACE "\n" ";" lines "${listing}")
# The public C++ names (client.h, registration.h, presentation.h); anything else of
# lungstream::sdk is internal.
set(public "^lungstream::sdk::(Client::[~A-Za-z_]+|discover_streams|set_log_handler|to_string|version|(RigidTransform|FiducialRegistration|RegistrationTracker)::[~A-Za-z_=]+(\\[abi:cxx11\\])?|register_fiducials|refine_on_surface|parse_fiducials_csv|read_fiducials_csv|interpolate_pose|status_of|triangle_indices)$")
set(bad "")
set(count 0)
foreach(line IN LISTS lines)
  if(line STREQUAL "")
    continue()
  endif()
  # "ADDRESS TYPE NAME@@VERSION"
  string(REGEX REPLACE "^[0-9a-f]+ [A-Za-z] " "" name "${line}")
  string(REGEX REPLACE "@@?LUNGSTREAM_SDK_[0-9]+$" "" name "${name}")
  if(name MATCHES "^LUNGSTREAM_SDK_[0-9]+$")
    continue()  # the version node itself
  endif()
  math(EXPR count "${count} + 1")
  string(REGEX REPLACE "\\(.*" "" qualified "${name}")  # the name without its arguments
  if(name MATCHES "^lungstream_v1_" OR qualified MATCHES "::Impl")
    list(APPEND bad "${name}")
  elseif(NOT name MATCHES "^lungstream_[a-z_]+$" AND NOT qualified MATCHES "${public}")
    list(APPEND bad "${name}")
  endif()
endforeach()
if(bad)
  string(JOIN "\n  " text ${bad})
  message(FATAL_ERROR "${LIBRARY} exports symbols outside its API:\n  ${text}")
endif()
foreach(required "lungstream_client_create" "lungstream_version" "lungstream_discover"
                 "lungstream::sdk::Client::create" "lungstream::sdk::discover_streams")
  string(FIND "${listing}" "${required}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${LIBRARY} does not export ${required}:\n${listing}")
  endif()
endforeach()
message(STATUS "${LIBRARY}: ${count} exported symbols, all lungstream_* or lungstream::sdk")
