/* lungstream SDK, C API: the client library a headset application or an
 * engine plugin (Unity, Unreal, native OpenXR) links to follow a breathing
 * lung streamed over DDS. This header and liblungstream_sdk.so are all it
 * needs: the header includes only <stddef.h> and <stdint.h> and compiles as
 * C99 and as C++.
 *
 * Errors: every call that can fail returns a lungstream_result (0 on
 * success, a negative code otherwise) and leaves a one-line message for the
 * calling thread in lungstream_last_error(). No C++ exception ever leaves
 * this API.
 *
 * Growing structs: every struct a caller hands in starts with struct_size,
 * which the caller sets to sizeof the struct it was compiled with (the
 * *_init functions do). The library reads and writes only the fields that fit
 * in struct_size, so a program built against an older header keeps working
 * with a newer library. Fields are only ever added at the end, and no struct
 * has padding at its end, so every version has a size of its own. On output
 * the library sets struct_size to what it wrote: a field past it was not
 * filled.
 *
 * Threads: each client runs one worker thread that takes samples from DDS,
 * decodes and verifies frames and calls the callbacks; every other call here
 * may be made from any thread and never blocks on the network. */
#ifndef LUNGSTREAM_SDK_H
#define LUNGSTREAM_SDK_H

#include <stddef.h>
#include <stdint.h>

#define LUNGSTREAM_SDK_VERSION_MAJOR 0
#define LUNGSTREAM_SDK_VERSION_MINOR 6
#define LUNGSTREAM_SDK_VERSION_PATCH 0
/* MAJOR * 10000 + MINOR * 100 + PATCH, as lungstream_version() returns it. */
#define LUNGSTREAM_SDK_VERSION                                                 \
  (LUNGSTREAM_SDK_VERSION_MAJOR * 10000 + LUNGSTREAM_SDK_VERSION_MINOR * 100 + \
   LUNGSTREAM_SDK_VERSION_PATCH)

#if defined(LUNGSTREAM_SDK_BUILDING)
#define LUNGSTREAM_SDK_API __attribute__((visibility("default")))
#else
#define LUNGSTREAM_SDK_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

typedef enum lungstream_result {
  LUNGSTREAM_OK = 0,
  LUNGSTREAM_ERROR_INVALID_ARGUMENT = -1, /* a NULL handle, an option out of range */
  LUNGSTREAM_ERROR_IO = -2,               /* DDS could not join the domain */
  LUNGSTREAM_ERROR_NO_DATA = -3,          /* nothing yet (no stream, no new frame) */
  LUNGSTREAM_ERROR_STRUCT_SIZE = -4,      /* struct_size unknown to this library */
  LUNGSTREAM_ERROR_OUT_OF_MEMORY = -5,
  LUNGSTREAM_ERROR_INTERNAL = -6 /* a broken invariant inside the SDK (please report) */
} lungstream_result;

/* "LUNGSTREAM_ERROR_IO" and so on; never NULL. */
LUNGSTREAM_SDK_API const char* lungstream_result_name(lungstream_result result);
/* The message of the calling thread's latest failing call ("" if none). Valid
 * until that thread's next call into the SDK. */
LUNGSTREAM_SDK_API const char* lungstream_last_error(void);

/* The library's version, MAJOR * 10000 + MINOR * 100 + PATCH; compare with
 * LUNGSTREAM_SDK_VERSION to find a header/library mismatch. */
LUNGSTREAM_SDK_API uint32_t lungstream_version(void);
LUNGSTREAM_SDK_API const char* lungstream_version_string(void);

/* ---- Logging ----------------------------------------------------------
 * The SDK never writes to stdout or stderr. Its messages (and Cyclone DDS's
 * and protobuf's, which are process-wide and are routed here once a
 * callback is set) go to the log callback, at min_level and above. Without a
 * callback they are dropped. The callback may run on any thread, also
 * during lungstream_set_log_callback; message is valid during the call. */
typedef enum lungstream_log_level {
  LUNGSTREAM_LOG_TRACE = 0,
  LUNGSTREAM_LOG_DEBUG = 1,
  LUNGSTREAM_LOG_INFO = 2,
  LUNGSTREAM_LOG_WARN = 3,
  LUNGSTREAM_LOG_ERROR = 4,
  LUNGSTREAM_LOG_OFF = 5
} lungstream_log_level;

typedef void (*lungstream_log_callback)(lungstream_log_level level, const char* message,
                                        void* user);
/* callback NULL: drop every message. */
LUNGSTREAM_SDK_API lungstream_result lungstream_set_log_callback(lungstream_log_callback callback,
                                                                 void* user,
                                                                 lungstream_log_level min_level);

/* ---- What a stream is -------------------------------------------------- */
typedef enum lungstream_breathing_phase {
  LUNGSTREAM_PHASE_UNKNOWN = 0,
  LUNGSTREAM_PHASE_INHALATION = 1,
  LUNGSTREAM_PHASE_EXHALATION = 2
} lungstream_breathing_phase;

/* A named landmark of the model (LPS millimetres), for registration. */
typedef struct lungstream_fiducial {
  uint32_t struct_size;
  const char* name;
  double position_mm[3];
} lungstream_fiducial;

/* A stream as its server describes it. Strings stay valid as long as the
 * object they came from (a stream list or a lungstream_stream). */
typedef struct lungstream_stream_info {
  uint32_t struct_size;
  const char* stream_id;
  uint32_t vertex_count;
  uint32_t triangle_count;
  double frame_rate_hz;
  double grid_origin_mm[3]; /* positions lie on origin + k * step */
  double grid_step_mm;
  uint32_t fiducial_count;
  double breaths_per_min;
  double ie_ratio; /* inhalation time over exhalation time */
  double functional_residual_capacity_ml;
  double tidal_volume_ml;
  /* Which server run publishes it: its start time (server clock, ns since
   * the Unix epoch) and its DDS participant, so two servers claiming one
   * stream id are told apart. */
  int64_t stream_start_time_ns;
  const char* server_id;
  /* Counts the streams a client adopted (1, 2 after a restart, ...); 0 in a
   * discovery list. */
  uint64_t generation;
} lungstream_stream_info;

/* ---- Discovery --------------------------------------------------------- */
typedef struct lungstream_discovery_options {
  uint32_t struct_size;
  uint32_t domain;        /* LUNGSTREAM_DEFAULT_DOMAIN: Cyclone's default */
  const char* dds_config; /* NULL: CYCLONEDDS_URI or Cyclone's defaults */
  uint32_t wait_ms;       /* how long to listen; 0: 1000 ms */
  uint32_t max_streams;   /* at most this many entries, up to 4096; 0: 1024 */
  const char* security_dir; /* as in lungstream_client_options */
} lungstream_discovery_options;

#define LUNGSTREAM_DEFAULT_DOMAIN 0xFFFFFFFFu

typedef struct lungstream_stream_list lungstream_stream_list;

LUNGSTREAM_SDK_API void lungstream_discovery_options_init(lungstream_discovery_options* options);
/* Lists the streams that announce themselves within wait_ms, without
 * following any. Blocks for wait_ms. *list must be freed with
 * lungstream_stream_list_free. */
LUNGSTREAM_SDK_API lungstream_result lungstream_discover(const lungstream_discovery_options* options,
                                                         lungstream_stream_list** list);
LUNGSTREAM_SDK_API size_t lungstream_stream_list_count(const lungstream_stream_list* list);
LUNGSTREAM_SDK_API lungstream_result lungstream_stream_list_get(const lungstream_stream_list* list,
                                                                size_t index,
                                                                lungstream_stream_info* info);
LUNGSTREAM_SDK_API lungstream_result lungstream_stream_list_fiducial(
    const lungstream_stream_list* list, size_t index, uint32_t fiducial,
    lungstream_fiducial* out);
LUNGSTREAM_SDK_API void lungstream_stream_list_free(lungstream_stream_list* list);

/* ---- Following a stream ------------------------------------------------ */
typedef struct lungstream_client lungstream_client;
typedef struct lungstream_frame lungstream_frame;
typedef struct lungstream_stream lungstream_stream;

typedef enum lungstream_connection_state {
  LUNGSTREAM_STATE_WAITING = 0,   /* no stream adopted yet */
  LUNGSTREAM_STATE_FOLLOWING = 1, /* verified frames arrive */
  LUNGSTREAM_STATE_STALE = 2,     /* no verified frame for stale_after_ms */
  LUNGSTREAM_STATE_RESTARTED = 3, /* a new server run adopted (new generation); its first frame is due */
  LUNGSTREAM_STATE_LOST = 4       /* the server's writers are gone, or no frame for lost_after_ms */
} lungstream_connection_state;

/* The client's clock: its now in ns, on the epoch the application's display
 * times use (e.g. XrTime). Called on the worker thread and on any thread
 * that converts a time: cheap, thread-safe, never decreasing unless set. */
typedef int64_t (*lungstream_clock_callback)(void* user);

/* How predicted frames reach the client (lungstream_client_options,
 * frame_delivery). RELIABLE: a lost frame is resent from the server's
 * history while it is still there. BEST_EFFORT: never resent; a gap lasts
 * until a frame that needs no earlier one (a keyframe, or one predicted from
 * the basis). Only the client chooses: either matches the server. */
typedef enum lungstream_frame_delivery {
  LUNGSTREAM_FRAME_DELIVERY_RELIABLE = 0,
  LUNGSTREAM_FRAME_DELIVERY_BEST_EFFORT = 1
} lungstream_frame_delivery;

typedef struct lungstream_client_options {
  uint32_t struct_size;
  uint32_t domain;        /* LUNGSTREAM_DEFAULT_DOMAIN: Cyclone's default */
  const char* stream_id;  /* NULL or "": the first stream that appears */
  const char* dds_config; /* NULL: CYCLONEDDS_URI or Cyclone's defaults */
  const char* client_id;  /* NULL: host-pid */
  uint32_t max_vertices;  /* a larger StreamInfo is refused; 0: 4194304 */
  uint32_t stale_after_ms; /* 0: 500 */
  uint32_t lost_after_ms;  /* 0: 5000 */
  uint32_t reorder_wait_ms; /* how long a frame waits for its reference; 0: 60 */
  /* DDS Security: one participant's folder as deploy/security/make-pki.sh
   * writes it. NULL or "": an unsecured participant. A folder that does not
   * validate makes lungstream_client_create fail (never an unsecured run). */
  const char* security_dir;
  uint32_t max_triangles;  /* a larger StreamInfo is refused; 0: 8388608 */
  uint32_t max_stream_ids; /* stream ids (DDS instances) a reader holds; 0: 64 */
  /* Added in 0.4: the clock display times are on; NULL: CLOCK_REALTIME in
   * ns (the server clock's epoch). clock_user is passed to it. */
  lungstream_clock_callback clock;
  void* clock_user;
  /* Added in 0.4: the playout delay of lungstream_client_sample, ms; 0:
   * adaptive (docs/client-sdk.md, "Presentation"). */
  double target_delay_ms;
  /* Added in 0.6: a lungstream_frame_delivery (0: reliable), and the
   * predicted frames the client's reader holds per stream (0: 4; at most
   * 128). */
  uint32_t frame_delivery;
  uint32_t frame_history;
} lungstream_client_options;

LUNGSTREAM_SDK_API void lungstream_client_options_init(lungstream_client_options* options);
/* Joins the domain and starts following. options may be NULL (defaults). */
LUNGSTREAM_SDK_API lungstream_result lungstream_client_create(const lungstream_client_options* options,
                                                              lungstream_client** out);
/* Stops the worker and leaves the domain; frames and streams still acquired
 * stay valid. Called from one of this client's own callbacks, it returns at
 * once: no callback runs after it, and the worker finishes and frees the
 * client when the callback returns. NULL is a no-op. */
LUNGSTREAM_SDK_API void lungstream_client_destroy(lungstream_client* client);

typedef struct lungstream_frame_info {
  uint32_t struct_size;
  uint64_t seq;        /* from 1 per server run */
  uint64_t generation; /* the stream generation this frame belongs to */
  int64_t depicts_time_ns;   /* server clock: the breathing instant it shows */
  int64_t published_time_ns; /* server clock: when it was published */
  int64_t decoded_time_ns;   /* this machine's CLOCK_REALTIME: when it was ready */
  lungstream_breathing_phase phase;
  double phase_fraction; /* 0..1 through the phase */
  double volume_ml;
  double pressure_cmh2o;
  int32_t keyframe;
  /* The client's state when the frame was acquired: STALE or LOST say that
   * this is no longer the stream's present. */
  lungstream_connection_state state;
  uint32_t vertex_count;
  const float* positions_mm; /* 3 * vertex_count floats, x y z, LPS mm */
  /* Added in 0.3: nonzero while a writer other than the followed server
   * claims the stream id (a second server, or an impostor). */
  int32_t contested;
  uint32_t reserved; /* zero; keeps the struct free of tail padding */
} lungstream_frame_info;

/* The newest verified frame, unless its (generation, seq) equals the pair
 * given (pass those of the frame you hold, or 0, 0 for any). Returns
 * LUNGSTREAM_ERROR_NO_DATA when there is no newer one; otherwise *frame must
 * be released with lungstream_frame_release, and stays valid until then
 * whatever the client receives meanwhile. info may be NULL. */
LUNGSTREAM_SDK_API lungstream_result lungstream_client_acquire_latest(
    lungstream_client* client, uint64_t generation, uint64_t seq, lungstream_frame** frame,
    lungstream_frame_info* info);
LUNGSTREAM_SDK_API lungstream_result lungstream_frame_get_info(const lungstream_frame* frame,
                                                               lungstream_frame_info* info);
/* The stream this frame belongs to, whose topology matches its positions. */
LUNGSTREAM_SDK_API lungstream_result lungstream_frame_acquire_stream(const lungstream_frame* frame,
                                                                     lungstream_stream** stream);
LUNGSTREAM_SDK_API void lungstream_frame_release(lungstream_frame* frame);

/* The stream being followed (its newest generation); NO_DATA before its
 * StreamInfo. Release with lungstream_stream_release. */
LUNGSTREAM_SDK_API lungstream_result lungstream_client_acquire_stream(lungstream_client* client,
                                                                      lungstream_stream** stream);
LUNGSTREAM_SDK_API lungstream_result lungstream_stream_get_info(const lungstream_stream* stream,
                                                                lungstream_stream_info* info);
/* The triangle list (3 * triangle_count indices), valid until released. */
LUNGSTREAM_SDK_API lungstream_result lungstream_stream_topology(const lungstream_stream* stream,
                                                                const uint32_t** indices,
                                                                size_t* index_count);
LUNGSTREAM_SDK_API lungstream_result lungstream_stream_fiducial(const lungstream_stream* stream,
                                                                uint32_t index,
                                                                lungstream_fiducial* out);
LUNGSTREAM_SDK_API void lungstream_stream_release(lungstream_stream* stream);

typedef struct lungstream_stats {
  uint32_t struct_size;
  uint64_t frames_received, frames_decoded, frames_verified, checksum_failures, decode_errors,
      gaps, keyframe_requests, rejected_messages, stream_changes, bytes_received,
      internal_errors, foreign_samples, stale_periods;
  /* Added in 0.3 (as lungstream::sdk::Stats): StreamInfos from a rival writer
   * of the stream id while the followed one is live, replays refused (a
   * start not newer than the followed one's), frames too far ahead of the
   * stream's rate, frames that did not chain (a seq another frame won),
   * samples DDS dropped under another stream id or beyond max_stream_ids. */
  uint64_t rival_stream_infos, replays_refused, frames_too_far_ahead, frames_unchained,
      keys_refused;
} lungstream_stats;

LUNGSTREAM_SDK_API lungstream_result lungstream_client_stats(lungstream_client* client,
                                                             lungstream_stats* stats);
LUNGSTREAM_SDK_API lungstream_result lungstream_client_state(lungstream_client* client,
                                                             lungstream_connection_state* state);

/* ---- The server's clock ------------------------------------------------
 * Added in 0.4, as lungstream::sdk::ClockEstimate: the server's clock (the
 * one of depicts_time_ns and published_time_ns) relative to the client's,
 * from time exchanges with the server, refreshed about once a second. */
typedef struct lungstream_clock_estimate {
  uint32_t struct_size;
  int32_t valid;            /* 0 until enough exchanges agree (offset provisional) */
  int64_t offset_ns;        /* server clock minus client clock */
  double drift_ppm;         /* how much faster the server's clock runs */
  int64_t round_trip_ns;    /* the lowest round trip in the window */
  int64_t uncertainty_ns;   /* bound on the offset's error */
  uint64_t exchanges;       /* replies accepted */
  uint64_t clock_jumps;     /* times the client's clock was seen to jump */
  uint64_t replies_refused; /* impostor, unknown seq, absurd times */
} lungstream_clock_estimate;

LUNGSTREAM_SDK_API lungstream_result lungstream_client_clock(lungstream_client* client,
                                                             lungstream_clock_estimate* estimate);
/* A client-clock time as the server's clock shows it at that instant, and
 * back, drift applied (offset 0 before any exchange). */
LUNGSTREAM_SDK_API lungstream_result lungstream_client_to_server_time(lungstream_client* client,
                                                                      int64_t client_ns,
                                                                      int64_t* server_ns);
LUNGSTREAM_SDK_API lungstream_result lungstream_client_to_client_time(lungstream_client* client,
                                                                      int64_t server_ns,
                                                                      int64_t* client_ns);

/* ---- Presentation -----------------------------------------------------
 * Added in 0.4, as lungstream::sdk::Client::sample (presentation.h): the
 * mesh as it depicts a display time (the client's clock), into buffers the
 * caller owns: interpolated between the frames around the display time on
 * the server's clock minus the playout delay, extrapolated by at most one
 * frame interval, or held; never two stream generations. */
typedef enum lungstream_vertex_convention {
  LUNGSTREAM_CONVENTION_STREAM_LPS_MM = 0, /* mm, DICOM LPS: +x left, +y posterior, +z superior */
  LUNGSTREAM_CONVENTION_OPENXR = 1,        /* m, right-handed, +Y up: (x, z, -y), anterior +Z */
  LUNGSTREAM_CONVENTION_UNITY = 2          /* m, left-handed, +Y up: (x, z, y); winding reversed */
} lungstream_vertex_convention;

typedef enum lungstream_sample_mode {
  LUNGSTREAM_SAMPLE_INTERPOLATED = 0,
  LUNGSTREAM_SAMPLE_EXTRAPOLATED = 1,
  LUNGSTREAM_SAMPLE_HELD = 2
} lungstream_sample_mode;

/* Added in 0.5: world = scale * rotation * model + translation_mm (model:
 * LPS mm; world: mm, right-handed), as lungstream::sdk::RigidTransform.
 * rotation is rows first and proper (orthonormal, determinant +1). */
typedef struct lungstream_rigid_transform {
  double rotation[9];
  double translation_mm[3];
  double scale;
} lungstream_rigid_transform;

typedef struct lungstream_sample_target {
  uint32_t struct_size;
  uint32_t convention;      /* a lungstream_vertex_convention */
  float* positions;         /* 3 floats a vertex */
  size_t position_capacity; /* in floats */
  float* normals;           /* NULL: none; else unit area-weighted vertex normals */
  size_t normal_capacity;   /* in floats */
  /* Added in 0.5: NULL, or the registration: vertices are placed in the
   * world (mm, right-handed), written in the convention's units (Unity's Z
   * flipped); read during the call only. */
  const lungstream_rigid_transform* model_to_world;
} lungstream_sample_target;

LUNGSTREAM_SDK_API void lungstream_sample_target_init(lungstream_sample_target* target);

typedef struct lungstream_sample_result {
  uint32_t struct_size;
  uint32_t mode;            /* a lungstream_sample_mode */
  double fraction;          /* 0..1 from seq_before to seq_after; > 1 extrapolated */
  int64_t extrapolated_ns;  /* past the newest frame (extrapolated only) */
  int64_t stream_time_ns;   /* server clock: the instant shown */
  int64_t delay_ns;         /* the playout delay used */
  uint64_t seq_before;      /* the frames used (equal when held) */
  uint64_t seq_after;
  uint64_t generation;      /* of the stream the vertices belong to */
  uint64_t vertex_count;    /* written */
  double volume_ml;         /* the stream's breathing volume, blended the same way */
  uint32_t frames_behind;   /* frames kept that depict a later instant */
  uint32_t reserved;
} lungstream_sample_result;

/* LUNGSTREAM_ERROR_NO_DATA before the first frame; INVALID_ARGUMENT for a
 * NULL or too small buffer, an unknown convention or a model_to_world that
 * is not finite, proper and of positive scale (nothing written). */
LUNGSTREAM_SDK_API lungstream_result lungstream_client_sample(lungstream_client* client,
                                                              int64_t display_time_ns,
                                                              const lungstream_sample_target* target,
                                                              lungstream_sample_result* result);
/* The stream's triangle list wound for the convention (reversed for Unity);
 * *written gets the index count. INVALID_ARGUMENT if out is too small. */
LUNGSTREAM_SDK_API lungstream_result lungstream_stream_triangle_indices(const lungstream_stream* stream,
                                                                        uint32_t convention,
                                                                        uint32_t* out, size_t capacity,
                                                                        size_t* written);

typedef struct lungstream_presentation_stats {
  uint32_t struct_size;
  uint32_t reserved;
  double delay_ms; /* the playout delay in use */
  uint64_t samples;
  uint64_t interpolated;
  uint64_t extrapolated;
  uint64_t held;
  uint64_t late_frames;     /* arrived after a display time that needed them */
  int64_t extrapolated_ns;  /* summed over extrapolated samples */
  uint64_t refused_samples; /* calls that returned an error */
} lungstream_presentation_stats;

LUNGSTREAM_SDK_API lungstream_result lungstream_client_presentation(lungstream_client* client,
                                                                    lungstream_presentation_stats* stats);

/* ---- Callbacks (on the client's worker thread) ------------------------- */
/* For each verified frame, in seq order; info and its positions are valid
 * during the call only. NULL removes it; once this returns, the previous
 * callback is not running and will not be called again. */
typedef void (*lungstream_frame_callback)(const lungstream_frame_info* info, void* user);
LUNGSTREAM_SDK_API lungstream_result lungstream_client_set_frame_callback(
    lungstream_client* client, lungstream_frame_callback callback, void* user);

typedef struct lungstream_state_event {
  uint32_t struct_size;
  lungstream_connection_state state;
  lungstream_connection_state previous;
  uint64_t generation;
  const char* reason; /* one line, valid during the call */
  /* Added in 0.3: as lungstream_frame_info::contested. An event also comes
   * when only this changes (state equals previous then). */
  int32_t contested;
  uint32_t reserved; /* zero; keeps the struct free of tail padding */
} lungstream_state_event;
typedef void (*lungstream_state_callback)(const lungstream_state_event* event, void* user);
/* Called on every change of state; the same rules as the frame callback. */
LUNGSTREAM_SDK_API lungstream_result lungstream_client_set_state_callback(
    lungstream_client* client, lungstream_state_callback callback, void* user);

/* ---- Registration -----------------------------------------------------
 * Added in 0.5, as lungstream::sdk::register_fiducials, status_of and
 * RegistrationTracker (registration.h; the method, the formulas and what to
 * measure are in docs/registration.md): the transform from the model (LPS
 * mm) to the world (mm, right-handed) that lungstream_sample_target's
 * model_to_world takes. */
typedef struct lungstream_registration lungstream_registration;
typedef struct lungstream_registration_tracker lungstream_registration_tracker;

typedef struct lungstream_registration_options {
  uint32_t struct_size;
  int32_t estimate_scale; /* nonzero: a uniform scale as well (Umeyama); rigid otherwise */
  const double* weights;  /* NULL (all 1), or weight_count == measured_count weights, finite, >= 0 */
  size_t weight_count;
  double fle_rms_mm;      /* the tracker's RMS localization error (3D); 0: estimated from the FRE */
  double outlier_sigmas;  /* leave-one-out threshold (N >= 5); init: 3 */
  double outlier_min_mm;  /* and at least this far off; init: 1 */
} lungstream_registration_options;

LUNGSTREAM_SDK_API void lungstream_registration_options_init(lungstream_registration_options* options);

/* The least-squares transform taking the model fiducials to the measured
 * ones (world), matched by name. Both arrays hold count structs of the
 * caller's sizeof lungstream_fiducial, each with struct_size set and a
 * non-NULL name; read during the call only. options may be NULL (the
 * defaults). On success *out must be freed with lungstream_registration_free.
 * INVALID_ARGUMENT (nothing allocated) for: fewer than three pairs, more
 * than 1024 fiducials, a measured name the model lacks, a name given twice,
 * a non-finite coordinate or weight, a negative weight, coincident or
 * collinear fiducials, a reflection, an option out of range. */
LUNGSTREAM_SDK_API lungstream_result lungstream_register_fiducials(
    const lungstream_fiducial* model, size_t model_count, const lungstream_fiducial* measured,
    size_t measured_count, const lungstream_registration_options* options,
    lungstream_registration** out);
LUNGSTREAM_SDK_API void lungstream_registration_free(lungstream_registration* registration);

typedef struct lungstream_registration_info {
  uint32_t struct_size;
  uint32_t fiducials_used; /* residuals available by index */
  lungstream_rigid_transform model_to_world;
  double fre_mm;           /* RMS of the residuals (weighted when weights were given) */
  double fle_rms_mm;       /* the FLE the TRE is predicted with */
  int32_t fle_estimated;   /* nonzero: from the FRE, not given */
  uint32_t outlier_count;
} lungstream_registration_info;

LUNGSTREAM_SDK_API lungstream_result lungstream_registration_get_info(
    const lungstream_registration* registration, lungstream_registration_info* info);

typedef struct lungstream_fiducial_residual {
  uint32_t struct_size;
  int32_t outlier;          /* nonzero: flagged by leave-one-out */
  const char* name;         /* valid as long as the registration */
  double residual_mm;       /* |T(model) - measured| with every fiducial used */
  double leave_one_out_mm;  /* the same with T fitted without it; -1 when N < 5 */
} lungstream_fiducial_residual;

/* The residual of fiducial index (measured order, below fiducials_used). */
LUNGSTREAM_SDK_API lungstream_result lungstream_registration_residual(
    const lungstream_registration* registration, uint32_t index, lungstream_fiducial_residual* out);
/* The RMS target registration error expected at a model point (mm). */
LUNGSTREAM_SDK_API lungstream_result lungstream_registration_predicted_tre(
    const lungstream_registration* registration, const double target_model_mm[3], double* tre_mm);

typedef enum lungstream_registration_quality {
  LUNGSTREAM_REGISTRATION_NOT_REGISTERED = 1,
  LUNGSTREAM_REGISTRATION_POOR = 2,
  LUNGSTREAM_REGISTRATION_GOOD = 3
} lungstream_registration_quality;

typedef struct lungstream_registration_status {
  uint32_t struct_size;
  uint32_t quality; /* a lungstream_registration_quality */
  double fre_mm;
  uint32_t fiducials_used;
  uint32_t reserved; /* zero; keeps the struct free of tail padding */
} lungstream_registration_status;

/* GOOD when no fiducial is an outlier and the predicted TRE at the
 * fiducials' centroid is at most good_tre_mm (> 0); POOR otherwise. */
LUNGSTREAM_SDK_API lungstream_result lungstream_registration_get_status(
    const lungstream_registration* registration, double good_tre_mm,
    lungstream_registration_status* status);
/* What the client's status topic reports from now on (ClientStatus
 * .registration): the status of registration at good_tre_mm, or
 * NOT_REGISTERED when registration is NULL. */
LUNGSTREAM_SDK_API lungstream_result lungstream_client_set_registration(
    lungstream_client* client, const lungstream_registration* registration, double good_tre_mm);

/* The registration over time: a tracked patient marker's poses (marker to
 * world, scale 1) move it; at a time t the model maps to the world by
 * marker(t) * marker(t_registration)^-1 * registration, poses interpolated
 * (linear translation, slerp rotation). Times are the caller's clock, the
 * one display times are on. One caller at a time per tracker. */
typedef struct lungstream_registration_tracker_options {
  uint32_t struct_size;
  uint32_t history;    /* poses kept, 2..65536; init: 64 */
  int64_t max_hold_ns; /* past the newest pose it is held this long, >= 0; init: 100 ms */
} lungstream_registration_tracker_options;

LUNGSTREAM_SDK_API void lungstream_registration_tracker_options_init(
    lungstream_registration_tracker_options* options);
/* options may be NULL (the defaults). Free with
 * lungstream_registration_tracker_free. */
LUNGSTREAM_SDK_API lungstream_result lungstream_registration_tracker_create(
    const lungstream_registration_tracker_options* options, lungstream_registration_tracker** out);
LUNGSTREAM_SDK_API void lungstream_registration_tracker_free(lungstream_registration_tracker* tracker);
/* INVALID_ARGUMENT (counted in poses_rejected, history unchanged) for a
 * non-finite or non-rigid pose or a time not after the newest. */
LUNGSTREAM_SDK_API lungstream_result lungstream_registration_tracker_add_pose(
    lungstream_registration_tracker* tracker, int64_t time_ns,
    const lungstream_rigid_transform* marker_to_world);
/* The registration was measured at time_ns. INVALID_ARGUMENT when no pose
 * covers that time or the transform is not finite, proper and of positive
 * scale. */
LUNGSTREAM_SDK_API lungstream_result lungstream_registration_tracker_set_registration(
    lungstream_registration_tracker* tracker, const lungstream_rigid_transform* model_to_world,
    int64_t time_ns);
/* Model to world at a display time, for lungstream_sample_target.
 * INVALID_ARGUMENT before a registration, and for a time before the history
 * or more than max_hold_ns after its newest pose. */
LUNGSTREAM_SDK_API lungstream_result lungstream_registration_tracker_model_to_world(
    const lungstream_registration_tracker* tracker, int64_t time_ns, lungstream_rigid_transform* out);
LUNGSTREAM_SDK_API lungstream_result lungstream_registration_tracker_poses_rejected(
    const lungstream_registration_tracker* tracker, uint64_t* count);

#ifdef __cplusplus
}
#endif

#endif /* LUNGSTREAM_SDK_H */
