// Answers the clients' TimeRequests on a thread of its own, at once, so the
// server's receive and send times (t2, t3) are read next to the DDS take and
// write, and the frame loop never waits on them. What to answer is
// TimeAnswers' decision; replies go on lungstream/v1/time_reply keyed by the
// asker's client id.
//
// Contract: start returns an io Error when Cyclone refuses an endpoint.
// counters() is thread-safe; the destructor stops and joins the thread.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "lungstream/proto/dds.h"
#include "time_answers.h"

namespace lungstream::server {

class TimeResponder {
 public:
  static Result<std::unique_ptr<TimeResponder>> start(const dds::Participant& participant,
                                                      const std::string& stream_id);
  ~TimeResponder();
  TimeResponder(const TimeResponder&) = delete;
  TimeResponder& operator=(const TimeResponder&) = delete;

  TimeCounters counters() const;
  void stop();

 private:
  TimeResponder(dds::Reader requests, dds::Writer replies, dds::WaitSet waitset,
                const std::string& stream_id);
  void run();
  void take_all();

  dds::Reader requests_;
  dds::Writer replies_;
  dds::WaitSet waitset_;
  mutable std::mutex mutex_;  // guards answers_
  TimeAnswers answers_;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace lungstream::server
