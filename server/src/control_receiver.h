// The client-to-server topics (control, breathing control, status), taken on
// a thread of their own, so the frame loop never waits on a control message:
// it only asks the ControlHandler what was decided. The readers drop samples
// of other stream ids inside Cyclone (before they make an instance), keep a
// deeper history than writers so a burst is taken rather than overwritten,
// and their SmallEnvelope type bounds every payload. What a flood overwrites
// in the control history anyway is counted (DdsRefusals::unseen).
//
// Contract: start returns an io Error when Cyclone refuses a reader. The
// handler and the board must outlive the receiver; the destructor stops and
// joins the thread after one last take. refusals() is thread-safe.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "control.h"
#include "lungstream/proto/dds.h"
#include "status_board.h"

namespace lungstream::server {

// What Cyclone dropped before the handler saw it, all three readers together.
struct DdsRefusals {
  std::uint64_t other_streams = 0;  // samples keyed with another stream id (filtered)
  std::uint64_t rejected = 0;       // refused by resource limits
  std::uint64_t lost = 0;           // Cyclone's SAMPLE_LOST: never delivered to the reader
  // Control samples the handler never saw though their writer sent them (the
  // gaps in each writer's envelope seq): overwritten in the KEEP_LAST history
  // all writers share, which Cyclone does not report, or dropped by the writer.
  std::uint64_t unseen = 0;
};

class ControlReceiver {
 public:
  static Result<std::unique_ptr<ControlReceiver>> start(const dds::Participant& participant,
                                                        const std::string& stream_id,
                                                        ControlHandler& control,
                                                        StatusBoard& status);
  ~ControlReceiver();
  ControlReceiver(const ControlReceiver&) = delete;
  ControlReceiver& operator=(const ControlReceiver&) = delete;

  DdsRefusals refusals() const;
  // Stops and joins the thread after one last take (the destructor does it
  // too); the readers stay, so refusals() still answers.
  void stop();

 private:
  ControlReceiver(dds::Reader control, dds::Reader breathing, dds::Reader status,
                  dds::WaitSet waitset, ControlHandler& handler, StatusBoard& board);
  void run();
  void take_all();
  // Counts the gap before this sample in its writer's envelope seqs.
  void count_unseen(const dds::EnvelopeView& e);

  dds::Reader control_reader_, breathing_reader_, status_reader_;
  dds::WaitSet waitset_;
  ControlHandler& handler_;
  StatusBoard& board_;
  BoundedTable<std::uint64_t> last_seq_;  // per writer; the receiver's thread only
  std::atomic<std::uint64_t> unseen_{0};
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace lungstream::server
