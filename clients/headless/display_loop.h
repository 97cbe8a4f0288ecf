// --present-hz: the headless client as a headset's display. At each tick it
// samples the mesh at the tick's display time (the client's clock, plus
// --display-latency-ms) into its own buffer, as a headset would into its
// vertex buffer, and with --present-trace writes one row per displayed frame:
//   display_time_ns,depicts_time_ns,volume_ml,mode,frames_behind
// display_time_ns on the client's clock (ClientOptions::clock),
// depicts_time_ns the stream time shown (server clock), volume_ml the
// stream's breathing volume interpolated as the mesh, mode
// interpolated|extrapolated|held. With a moving registration
// (--marker-poses) each frame is sampled in the world at its display time
// and the row goes on with
//   pose_time_s,model_centroid_{x,y,z}_mm,world_centroid_{x,y,z}_mm
// the display time from the replay's start, and the mean vertex as the
// stream has it (LPS mm) and as the headset shows it (world mm); a tick
// before the registration displays nothing.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <stop_token>
#include <string>

#include "lungstream/result.h"
#include "lungstream/sdk/client.h"
#include "lungstream/sdk/registration.h"

namespace lungstream::client {

struct DisplayOptions {
  double hz = 0;  // 0: no display loop
  double display_latency_ms = 0;
  std::string trace_csv;  // empty: no trace
  // Empty: the model's frame. Else the registration at a display time.
  std::function<std::optional<sdk::RigidTransform>(std::int64_t display_ns)> model_to_world;
  std::int64_t pose_epoch_ns = 0;  // what pose_time_s counts from
};

// One-line invalid_argument for a rate outside (0, 1000] Hz or a latency
// outside [0, 1000] ms.
Status check(const DisplayOptions& options);

// Runs until a stop is requested; the trace file is opened first (an io Error names it).
// `now_ns` is the client's clock, the one the Client was given.
Status run_display_loop(sdk::Client& client, const sdk::ClientClock& now_ns,
                        const DisplayOptions& options, std::stop_token stop);

}  // namespace lungstream::client
