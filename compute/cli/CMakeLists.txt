# lungstream::cli: what the command-line programs share (subcommands, exit
# codes, one-line errors, the parse-and-dispatch main).
add_library(lungstream_cli STATIC src/program.cpp)
add_library(lungstream::cli ALIAS lungstream_cli)
target_include_directories(lungstream_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lungstream_cli PUBLIC lungstream::core CLI11::CLI11 spdlog::spdlog
                      PRIVATE lungstream::warnings)
