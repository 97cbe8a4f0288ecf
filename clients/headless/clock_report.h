// The SDK's clock estimate as lungstream-client reports it: a fragment of
// the once-a-second log line and the `clock` object of --stats-json.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "lungstream/sdk/client.h"

namespace lungstream::client {

// ", clock offset +12.345 ms +/- 0.210 ms (round trip 0.400 ms)", or
// ", clock not estimated yet".
std::string clock_line(const sdk::ClockEstimate& clock);
// {valid, offset_ms, drift_ppm, round_trip_ms, uncertainty_ms, exchanges,
// clock_jumps, replies_refused}.
nlohmann::ordered_json clock_summary(const sdk::ClockEstimate& clock);

}  // namespace lungstream::client
