# The container image: a Docker engine of the test's own (no bridge
# network), the base image from Debian's archive, the runtime image from the
# binaries this build made (Dockerfile target prebuilt), server and client
# containers streaming over --network host, HEALTHCHECK and SIGTERM. Needs
# root and network access to Debian's archive (base and runtime packages);
# skipped (77) without root. One engine per machine: RESOURCE_LOCK.
add_test(NAME container_image_streams_and_stops
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/container-test.sh
          $<TARGET_FILE:lungstream-server> $<TARGET_FILE:lungstream-client>
          $<TARGET_SONAME_FILE:lungstream_sdk> 183)
set_tests_properties(container_image_streams_and_stops PROPERTIES
  LABELS container SKIP_RETURN_CODE 77 RESOURCE_LOCK docker_engine TIMEOUT 900)
