/* The C API from C: the header compiles as C99 on its own, the shared
 * library links, its version matches the header's, and bad arguments get
 * codes and messages, not crashes. */
#include <stdio.h>
#include <string.h>

#include "lungstream/sdk/lungstream_sdk.h"

int main(void) {
  lungstream_stats stats;
  lungstream_frame* frame = NULL;
  lungstream_client* client = NULL;
  lungstream_client_options options;
  if (lungstream_version() != LUNGSTREAM_SDK_VERSION) {
    fprintf(stderr, "library %s, header %d\n", lungstream_version_string(), LUNGSTREAM_SDK_VERSION);
    return 1;
  }
  if (lungstream_client_create(NULL, NULL) != LUNGSTREAM_ERROR_INVALID_ARGUMENT ||
      strlen(lungstream_last_error()) == 0) {
    fprintf(stderr, "create(NULL, NULL) did not refuse\n");
    return 1;
  }
  memset(&options, 0, sizeof options); /* struct_size left 0 */
  if (lungstream_client_create(&options, &client) != LUNGSTREAM_ERROR_STRUCT_SIZE || client != NULL) {
    fprintf(stderr, "a struct_size of 0 was accepted\n");
    return 1;
  }
  stats.struct_size = sizeof stats;
  if (lungstream_client_stats(NULL, &stats) != LUNGSTREAM_ERROR_INVALID_ARGUMENT ||
      lungstream_client_acquire_latest(NULL, 0, 0, &frame, NULL) != LUNGSTREAM_ERROR_INVALID_ARGUMENT) {
    fprintf(stderr, "NULL client accepted\n");
    return 1;
  }
  {
    lungstream_sample_target target;
    lungstream_sample_result result;
    size_t written = 0;
    lungstream_sample_target_init(&target);
    result.struct_size = sizeof result;
    if (lungstream_client_sample(NULL, 0, &target, &result) != LUNGSTREAM_ERROR_INVALID_ARGUMENT ||
        lungstream_stream_triangle_indices(NULL, LUNGSTREAM_CONVENTION_UNITY, NULL, 0, &written) !=
            LUNGSTREAM_ERROR_INVALID_ARGUMENT) {
      fprintf(stderr, "presentation calls accepted a NULL handle\n");
      return 1;
    }
  }
  {
    /* Registration from C: four markers moved 10 mm along x. */
    static const char* const names[4] = {"a", "b", "c", "d"};
    static const double model_mm[4][3] = {{0, 0, 0}, {100, 0, 0}, {0, 100, 0}, {0, 0, 100}};
    lungstream_fiducial model[4], world[4];
    lungstream_registration_options options;
    lungstream_registration* registration = NULL;
    lungstream_registration_info info;
    lungstream_registration_tracker* tracker = NULL;
    lungstream_rigid_transform pose, now;
    int i;
    for (i = 0; i < 4; ++i) {
      model[i].struct_size = sizeof model[i];
      model[i].name = names[i];
      memcpy(model[i].position_mm, model_mm[i], sizeof model[i].position_mm);
      world[i] = model[i];
      world[i].position_mm[0] += 10.0;
    }
    lungstream_registration_options_init(&options);
    info.struct_size = sizeof info;
    if (lungstream_register_fiducials(model, 4, world, 4, &options, &registration) != LUNGSTREAM_OK ||
        lungstream_registration_get_info(registration, &info) != LUNGSTREAM_OK ||
        info.model_to_world.translation_mm[0] < 9.999 || info.model_to_world.translation_mm[0] > 10.001) {
      fprintf(stderr, "registration from C failed: %s\n", lungstream_last_error());
      return 1;
    }
    memset(&pose, 0, sizeof pose);
    pose.rotation[0] = pose.rotation[4] = pose.rotation[8] = pose.scale = 1.0;
    if (lungstream_registration_tracker_create(NULL, &tracker) != LUNGSTREAM_OK ||
        lungstream_registration_tracker_add_pose(tracker, 0, &pose) != LUNGSTREAM_OK ||
        lungstream_registration_tracker_set_registration(tracker, &info.model_to_world, 0) != LUNGSTREAM_OK ||
        lungstream_registration_tracker_model_to_world(tracker, 0, &now) != LUNGSTREAM_OK ||
        lungstream_client_set_registration(NULL, registration, 5.0) != LUNGSTREAM_ERROR_INVALID_ARGUMENT) {
      fprintf(stderr, "tracker from C failed: %s\n", lungstream_last_error());
      return 1;
    }
    lungstream_registration_tracker_free(tracker);
    lungstream_registration_free(registration);
  }
  lungstream_client_destroy(NULL);
  lungstream_frame_release(NULL);
  lungstream_stream_release(NULL);
  lungstream_stream_list_free(NULL);
  printf("C API %s: %s\n", lungstream_version_string(), lungstream_last_error());
  return 0;
}
