// --breathing replay:FILE.csv: a recorded trace (pv::read_breath_trace_csv)
// played in real time, as if a sensor sent it: a sample is due at the run's
// start plus its time since the trace's first sample, and the frame loop
// hands every due sample to the live breathing before each frame. With
// --replay-loop the trace starts over one mean sample interval after its
// last sample; without it the source falls silent at its end (a dropout:
// the model carries on).
//
// Contract: open returns the reader's Error (the file, the line, the
// problem). Allocates the trace (56 bytes a sample). Not thread-safe.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "breath_queue.h"
#include "lungstream/pv/breath_trace.h"
#include "lungstream/result.h"

namespace lungstream::server {

class ReplayFeed {
 public:
  static Result<ReplayFeed> open(const std::string& path, bool loop);

  // Starts the trace's first sample at start_ns (server wall clock).
  void start(std::int64_t start_ns);
  // The samples due by now_ns, in order, into out (cleared first).
  void due(std::int64_t now_ns, std::vector<TimedSample>& out);

  std::size_t size() const { return samples_.size(); }
  double duration_s() const { return samples_.back().time_s - samples_.front().time_s; }
  std::uint64_t loops() const { return loops_; }
  // Server time minus trace time, in s (the clock mapping, for the stats).
  double offset_s() const;

 private:
  ReplayFeed(std::vector<pv::BreathSample> samples, bool loop);
  std::int64_t due_ns(std::size_t index) const;

  std::vector<pv::BreathSample> samples_;
  bool loop_ = false;
  double period_s_ = 0.0;  // one pass of the loop
  std::int64_t start_ns_ = 0;
  std::size_t next_ = 0;
  std::uint64_t loops_ = 0;
};

}  // namespace lungstream::server
