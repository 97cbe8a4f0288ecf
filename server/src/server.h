// The server: builds the stream (model, pipeline, DDS endpoints, metrics),
// publishes StreamInfo once, then produces one frame per scheduler slot until
// --duration-s has passed or a stop is requested, and writes --stats-json.
//
// Contract: returns the process exit code (program::kExitOk when stopped
// cleanly, kExitBadInput for an unusable mesh or breathing, kExitFailure for
// I/O or DDS failures), each failure logged in one line. A stop requested
// while the model is being built is honoured before the first frame; one
// requested during a frame takes effect after that frame is published.
#pragma once

#include "config.h"
#include "stop_signal.h"

namespace lungstream::server {

int run_server(const ServerConfig& config, StopSignal& stop);

}  // namespace lungstream::server
