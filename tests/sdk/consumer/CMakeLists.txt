# Two headset apps in miniature, configured out of tree against an installed
# lungstream SDK and nothing else (tests/sdk/installed_consumers.sh): one in
# C99, one in C++17, both through find_package(lungstream_sdk).
cmake_minimum_required(VERSION 3.16)
project(lungstream_sdk_consumers LANGUAGES C CXX)

find_package(lungstream_sdk 0.6 REQUIRED)

add_executable(c_consumer c_consumer.c)
set_target_properties(c_consumer PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(c_consumer PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(c_consumer PRIVATE lungstream::sdk)

add_executable(cpp_consumer cpp_consumer.cpp)
set_target_properties(cpp_consumer PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_compile_options(cpp_consumer PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(cpp_consumer PRIVATE lungstream::sdk)
