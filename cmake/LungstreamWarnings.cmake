# lungstream::warnings: the project's warning set, linked PRIVATE by every
# target we write (never by generated code, which gets its own target).
add_library(lungstream_warnings INTERFACE)
add_library(lungstream::warnings ALIAS lungstream_warnings)
target_compile_options(lungstream_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wsign-conversion -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
    -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2
    -Wimplicit-fallthrough>)
if(LUNGSTREAM_WERROR)
  target_compile_options(lungstream_warnings INTERFACE -Werror)
endif()
