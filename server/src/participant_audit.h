// On a secured domain, counts and logs the remote participants Cyclone never
// authenticated (see participant_ledger.h for how they are told apart),
// from the DCPSParticipant, DCPSPublication and DCPSSubscription builtin
// topics, on a thread of its own so the frame loop never waits on it.
//
// Contract: start returns an io Error when Cyclone refuses a builtin reader.
// counts() is thread-safe. The destructor stops and joins the thread.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>

#include "lungstream/proto/dds.h"
#include "lungstream/result.h"
#include "participant_ledger.h"
#include "token_bucket.h"

namespace lungstream::server {

class ParticipantAudit {
 public:
  static Result<std::unique_ptr<ParticipantAudit>> start(const dds::Participant& participant);
  ~ParticipantAudit();
  ParticipantAudit(const ParticipantAudit&) = delete;
  ParticipantAudit& operator=(const ParticipantAudit&) = delete;

  ParticipantCounts counts() const;

 private:
  ParticipantAudit(dds::Entity participants, dds::Entity publications, dds::Entity subscriptions,
                   std::string own_key);
  void run();
  void poll();
  void take_endpoints(const dds::Entity& reader);
  void take_participants();
  void report_refused(const std::string& participant, std::string_view how);

  dds::Entity participants_, publications_, subscriptions_;
  std::string own_key_;
  mutable std::mutex mutex_;
  ParticipantLedger ledger_;  // guarded by mutex_
  TokenBucket log_budget_;    // the audit's thread only
  std::uint64_t unlogged_ = 0;
  std::condition_variable wake_;
  bool stopping_ = false;  // guarded by mutex_
  std::thread thread_;
};

}  // namespace lungstream::server
