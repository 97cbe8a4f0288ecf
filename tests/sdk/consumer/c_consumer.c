/* A C headset app: follows a stream until it holds `frames` verified frames
 * with the stream's topology, logging through the SDK's callback to stdout.
 * Usage: c_consumer DOMAIN STREAM_ID FRAMES TIMEOUT_S. Exit 0 on success. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime, nanosleep in strict C99 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include <lungstream/sdk/lungstream_sdk.h>

static void on_log(lungstream_log_level level, const char* message, void* user) {
  (void)user;
  printf("log %d: %s\n", (int)level, message);
}

static double now_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + (double)t.tv_nsec / 1e9;
}

int main(int argc, char** argv) {
  lungstream_client_options options;
  lungstream_client* client = NULL;
  lungstream_frame_info info;
  lungstream_stats stats;
  uint64_t generation = 0, seq = 0, frames = 0;
  double deadline;
  if (argc != 5) {
    fprintf(stderr, "usage: c_consumer DOMAIN STREAM_ID FRAMES TIMEOUT_S\n");
    return 2;
  }
  if (lungstream_version() != LUNGSTREAM_SDK_VERSION) return 3;
  lungstream_set_log_callback(on_log, NULL, LUNGSTREAM_LOG_INFO);
  lungstream_client_options_init(&options);
  options.domain = (uint32_t)atoi(argv[1]);
  options.stream_id = argv[2];
  if (lungstream_client_create(&options, &client) != LUNGSTREAM_OK) {
    printf("create: %s\n", lungstream_last_error());
    return 1;
  }
  deadline = now_s() + atof(argv[4]);
  while (frames < (uint64_t)atoll(argv[3]) && now_s() < deadline) {
    lungstream_frame* frame = NULL;
    info.struct_size = sizeof info;
    if (lungstream_client_acquire_latest(client, generation, seq, &frame, &info) == LUNGSTREAM_OK) {
      lungstream_stream* stream = NULL;
      const uint32_t* indices = NULL;
      size_t index_count = 0;
      if (lungstream_frame_acquire_stream(frame, &stream) == LUNGSTREAM_OK &&
          lungstream_stream_topology(stream, &indices, &index_count) == LUNGSTREAM_OK &&
          index_count > 0 && info.vertex_count > 0 && info.positions_mm != NULL)
        ++frames;
      lungstream_stream_release(stream);
      generation = info.generation;
      seq = info.seq;
      lungstream_frame_release(frame);
    } else {
      struct timespec pause = {0, 5000000};
      nanosleep(&pause, NULL);
    }
  }
  stats.struct_size = sizeof stats;
  lungstream_client_stats(client, &stats);
  printf("c_consumer: %llu frames held, %llu verified, %llu checksum failures, last seq %llu\n",
         (unsigned long long)frames, (unsigned long long)stats.frames_verified,
         (unsigned long long)stats.checksum_failures, (unsigned long long)seq);
  lungstream_client_destroy(client);
  lungstream_set_log_callback(NULL, NULL, LUNGSTREAM_LOG_OFF);
  return frames >= (uint64_t)atoll(argv[3]) && stats.checksum_failures == 0 ? 0 : 1;
}
