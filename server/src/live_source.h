// The live breathing sources of --breathing: replay:FILE.csv (ReplayFeed,
// fed on the frame loop) or dds (BreathReceiver on its own thread, through
// the bounded BreathQueue), both into one LiveBreathing. next() is what the
// frame loop calls once per frame: it takes what arrived and says what the
// frame depicts; it never blocks on the sensor.
//
// Contract: create returns the trace reader's Error (replay), or an io
// Error when Cyclone refuses the reader (dds). The participant must outlive
// the source. Not thread-safe but for the receiver inside it.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "breath_queue.h"
#include "breath_receiver.h"
#include "breathing_stats.h"
#include "config.h"
#include "live_breathing.h"
#include "lungstream/deform/deform.h"
#include "lungstream/proto/dds.h"
#include "replay_feed.h"

namespace lungstream::server {

class LiveSource {
 public:
  static Result<std::unique_ptr<LiveSource>> create(const ServerConfig& config,
                                                    const dds::Participant& participant,
                                                    const deform::DeformationModel& model);
  // Starts the clock: the replay's first sample is due at start_ns.
  void start(std::int64_t start_ns);
  DepictedBreath next(std::int64_t now_ns);

  // Whether a breath completed since the last call (its estimates are new).
  bool take_new_breath();
  pv::BreathEstimates estimates() const { return live_->tracker().estimates(); }
  // The configured patient with the newest PV shape fitted to the breaths.
  const pv::Patient& patient() const { return live_->patient(); }
  const std::optional<PatientShape>& fitted_shape() const { return live_->fitted_shape(); }
  // Everything counted so far; sample_to_publish_ms is the caller's to fill.
  BreathingStats stats() const;

 private:
  LiveSource() = default;
  std::string source_name_;
  LiveBreathingOptions options_;
  std::optional<ReplayFeed> replay_;
  std::unique_ptr<BreathQueue> queue_;
  std::unique_ptr<BreathReceiver> receiver_;  // after the queue it fills
  std::unique_ptr<LiveBreathing> live_;
  std::vector<TimedSample> arrived_;
  std::uint64_t replayed_ = 0;
  std::uint64_t breaths_seen_ = 0;
};

// The PV volumes (ml) whose scalar the model finds, from FRC down and up in
// 1% steps of FRC: what depicted volumes are clamped to.
std::pair<double, double> reachable_volumes(const deform::DeformationModel& model, double frc_ml);

}  // namespace lungstream::server
