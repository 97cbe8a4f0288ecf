# Several hosts: lungstream-server and three lungstream-client processes in
# network namespaces of their own behind a router namespace, on
# deploy/dds/unicast.xml, with faults on the router (random loss, a partition,
# the server killed, 20 +- 5 ms delay with reordering). Needs root, iproute2
# and iptables (label netns; the relay's own tests, delay_relay_test.cpp,
# need none); each test its own domain (180-189) and subnets
# (10.213.x.0/24), so they may run in parallel with the rest.

# The delay: this kernel has no netem qdisc, so the router holds packets in
# an NFQUEUE of its own (libnetfilter_queue).
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETFILTER_QUEUE REQUIRED IMPORTED_TARGET libnetfilter_queue)
add_executable(lungstream_delay_relay delay_relay.cpp)
target_link_libraries(lungstream_delay_relay
  PRIVATE lungstream::cli PkgConfig::NETFILTER_QUEUE spdlog::spdlog lungstream::warnings)

add_executable(lungstream_net_tests faults_test.cpp network_lab.cpp delay_relay_test.cpp)
target_include_directories(lungstream_net_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lungstream_net_tests
  PRIVATE lungstream_test_support nlohmann_json::nlohmann_json GTest::gtest_main
          lungstream::warnings)
target_compile_definitions(lungstream_net_tests PRIVATE
  LUNGSTREAM_SERVER_BIN="$<TARGET_FILE:lungstream-server>"
  LUNGSTREAM_CLIENT_BIN="$<TARGET_FILE:lungstream-client>"
  LUNGSTREAM_DELAY_RELAY_BIN="$<TARGET_FILE:lungstream_delay_relay>"
  LUNGSTREAM_UNICAST_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/unicast.xml"
  LUNGSTREAM_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
add_dependencies(lungstream_net_tests lungstream-server lungstream-client lungstream_delay_relay)
lungstream_discover_tests(lungstream_net_tests LABELS netns)
