// Plays a breathing trace onto lungstream/v1/breath in real time, as a sensor
// gateway would: sample i is due at the start plus (t_i - t_0) / speed, and
// every batch interval the samples due are sent as one BreathSamples message,
// each stamped with the instant it fell due on this machine's monotonic
// clock (the sensor's clock; the server maps it to its own). With loop, the
// trace starts over one mean sample interval after its last sample.
//
// Contract: run returns an io Error when DDS refuses an entity or a write;
// it stops early when `stop` becomes true. Allocates one message per batch.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "lungstream/proto/dds.h"
#include "lungstream/pv/breath_trace.h"

namespace lungstream::breath {

struct PublishOptions {
  std::string stream_id = "lung";
  std::string sensor_id = "lungstream-breath";
  std::uint32_t domain = dds::kDefaultDomain;
  std::string dds_config;
  std::string security_dir;
  double speed = 1.0;
  bool loop = false;
  double batch_ms = 20.0;
};

struct PublishCounts {
  std::uint64_t samples = 0, messages = 0, loops = 0;
};

Result<PublishCounts> publish_trace(const std::vector<pv::BreathSample>& trace,
                                    const PublishOptions& options, const std::atomic<bool>& stop);

}  // namespace lungstream::breath
