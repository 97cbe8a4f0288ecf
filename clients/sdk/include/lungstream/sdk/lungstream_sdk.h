/* lungstream SDK, C API: the client library for engines (Unity, Unreal, ...)
 * that cannot use the C++ API. It wraps lungstream::sdk::Client (client.h);
 * the same threads and guarantees apply: a worker thread decodes and verifies,
 * the calls here never block on the network.
 *
 * Errors: functions that can fail return 0 on success and a negative
 * LUNGSTREAM_E* code otherwise, and write a one-line message into the
 * caller's buffer when one is given. Frames handed out by
 * lungstream_client_acquire_latest stay valid until lungstream_frame_release,
 * whatever the client receives meanwhile. */
#ifndef LUNGSTREAM_SDK_H
#define LUNGSTREAM_SDK_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define LUNGSTREAM_OK 0
#define LUNGSTREAM_EINVAL (-1) /* a bad argument */
#define LUNGSTREAM_EIO (-2)    /* DDS could not join the domain */
#define LUNGSTREAM_ENODATA (-3) /* nothing yet (no stream, no frame) */

#define LUNGSTREAM_DEFAULT_DOMAIN 0xFFFFFFFFu

typedef struct lungstream_client lungstream_client;
typedef struct lungstream_frame lungstream_frame;

typedef struct lungstream_client_options {
  const char* stream_id;  /* NULL or "": the first stream that appears */
  uint32_t domain;        /* LUNGSTREAM_DEFAULT_DOMAIN for Cyclone's default */
  const char* dds_config; /* NULL: CYCLONEDDS_URI or Cyclone's defaults */
  const char* client_id;  /* NULL: host-pid */
} lungstream_client_options;

typedef struct lungstream_frame_info {
  uint64_t seq;
  int64_t server_time_ns;  /* server clock when the breathing was sampled */
  int64_t decoded_time_ns; /* this machine's clock when the frame was ready */
  int32_t phase;           /* 1 inhalation, 2 exhalation */
  double phase_fraction;
  double volume_ml;
  double pressure_cmh2o;
  uint32_t vertex_count;
  const float* positions_mm; /* 3 * vertex_count floats, x y z */
} lungstream_frame_info;

typedef struct lungstream_stats {
  uint64_t frames_received, frames_decoded, frames_verified, checksum_failures, gaps,
      keyframe_requests, rejected_messages, stream_changes, bytes_received, internal_errors;
} lungstream_stats;

/* Joins the domain and starts following a stream. options may be NULL. */
int lungstream_client_create(const lungstream_client_options* options, lungstream_client** out,
                             char* error, size_t error_size);
/* Stops the worker and leaves the domain; frames still acquired stay valid. */
void lungstream_client_destroy(lungstream_client* client);

/* The newest verified frame, unless its seq equals newer_than (pass the seq
 * of the frame you hold, or 0 for any; after a server restart seqs start at
 * 1 again, so a smaller seq is a new frame too). Returns LUNGSTREAM_ENODATA
 * when there is none; otherwise *frame must be released with
 * lungstream_frame_release. */
int lungstream_client_acquire_latest(lungstream_client* client, uint64_t newer_than,
                                     lungstream_frame** frame, lungstream_frame_info* info);
void lungstream_frame_release(lungstream_frame* frame);

/* The triangle list of the stream (valid until the client is destroyed or the
 * stream restarts; copy it). LUNGSTREAM_ENODATA before the StreamInfo. */
int lungstream_client_topology(lungstream_client* client, const uint32_t** indices,
                               size_t* index_count, uint32_t* vertex_count);

int lungstream_client_stats(lungstream_client* client, lungstream_stats* stats);

/* Called on the SDK's worker thread for each verified frame; info and its
 * positions are valid during the call only. NULL removes it; once this
 * returns, the previous callback is not running and will not be called. */
typedef void (*lungstream_frame_callback)(const lungstream_frame_info* info, void* user);
int lungstream_client_set_frame_callback(lungstream_client* client,
                                         lungstream_frame_callback callback, void* user);

#ifdef __cplusplus
}
#endif

#endif /* LUNGSTREAM_SDK_H */
