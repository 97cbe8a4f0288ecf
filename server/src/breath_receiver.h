// The reader of lungstream/v1/breath (BreathSamples from a sensor gateway),
// taken on a thread of its own so the frame loop never waits on a sensor:
// every sample is checked (SampleCheck), its time mapped to the server's
// clock (SensorClock) and queued (BreathQueue: bounded, the oldest dropped).
// The reader drops samples keyed with another stream id inside Cyclone
// (before they make an instance), holds few instances, and its
// SmallEnvelope type bounds every message at 64 KiB.
//
// Contract: start returns an io Error when Cyclone refuses the reader. The
// queue must outlive the receiver; the destructor stops and joins the thread.
// counts() is thread-safe.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "breath_queue.h"
#include "breath_sample_check.h"
#include "lungstream/proto/dds.h"
#include "sensor_clock.h"

namespace lungstream::server {

// A message carries at most this many samples; the rest are rejected.
inline constexpr std::size_t kMaxSamplesPerMessage = 1024;

struct BreathReceiverCounts {
  std::uint64_t messages = 0;           // BreathSamples for our stream id
  std::uint64_t messages_rejected = 0;  // malformed, another version or stream id
  std::uint64_t samples = 0;            // samples in the accepted messages
  SampleRejections rejected;            // samples refused by SampleCheck
  std::uint64_t over_message_limit = 0;  // beyond kMaxSamplesPerMessage in one message
  std::uint64_t other_streams = 0;       // dropped by the stream-id filter in Cyclone
  std::uint64_t dds_lost = 0;            // Cyclone's lost and rejected samples
  double sensor_clock_offset_s = 0.0;    // server clock minus the sensor's
};

class BreathReceiver {
 public:
  static Result<std::unique_ptr<BreathReceiver>> start(const dds::Participant& participant,
                                                       const std::string& stream_id,
                                                       BreathQueue& queue);
  ~BreathReceiver();
  BreathReceiver(const BreathReceiver&) = delete;
  BreathReceiver& operator=(const BreathReceiver&) = delete;

  BreathReceiverCounts counts() const;
  void stop();

 private:
  BreathReceiver(dds::Reader reader, dds::WaitSet waitset, std::string stream_id,
                 BreathQueue& queue);
  void run();
  void take_all();
  void handle(const dds::EnvelopeView& envelope);

  dds::Reader reader_;
  dds::WaitSet waitset_;
  const std::string stream_id_;
  BreathQueue& queue_;
  SampleCheck check_;  // the receiver's thread only
  SensorClock clock_;  // the receiver's thread only
  mutable std::mutex counts_mutex_;
  BreathReceiverCounts counts_;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace lungstream::server
