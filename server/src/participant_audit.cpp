#include "participant_audit.h"

#include <dds/dds.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <chrono>

namespace lungstream::server {
namespace {

using namespace std::chrono_literals;

// A handshake on a busy network takes well under a second; a participant
// with no endpoint this long after it appeared was refused.
constexpr auto kGrace = 10s;
// Participants followed at once (a flood of discovery messages with new
// GUIDs evicts the stalest, counted as refused).
constexpr std::size_t kCapacity = 1024;
constexpr auto kPollEvery = 200ms;
// Refusals logged one by one, a second; the rest are counted in the next line.
constexpr double kLogsPerSecond = 1.0, kLogBurst = 10.0;
constexpr int kTakeBatch = 64;

std::string guid_text(const dds_guid_t& guid) {
  std::string out;
  for (std::size_t i = 0; i < sizeof guid.v; ++i) {
    if (i > 0 && i % 4 == 0) out += ':';
    out += fmt::format("{:02x}", guid.v[i]);
  }
  return out;
}

Result<dds::Entity> builtin_reader(const dds::Participant& participant, dds_entity_t topic,
                                   const char* name) {
  const dds_entity_t reader = dds_create_reader(participant.handle(), topic, nullptr, nullptr);
  if (reader < 0)
    return io_error(
        fmt::format("DDS: cannot read the {} builtin topic: {}", name, dds_strretcode(reader)));
  return dds::Entity(reader);
}

// Takes up to a batch of builtin-topic samples and hands each to visit
// (the sample, or nullptr for one that says the instance is gone).
template <typename Sample, typename Visit>
void take_batch(const dds::Entity& reader, Visit visit) {
  std::array<void*, kTakeBatch> samples{};
  std::array<dds_sample_info_t, kTakeBatch> infos{};
  const dds_return_t n = dds_take(reader.handle(), samples.data(), infos.data(), kTakeBatch,
                                  static_cast<std::uint32_t>(kTakeBatch));
  for (dds_return_t i = 0; i < n; ++i)
    visit(*static_cast<const Sample*>(samples[static_cast<std::size_t>(i)]),
          infos[static_cast<std::size_t>(i)]);
  if (n > 0) dds_return_loan(reader.handle(), samples.data(), n);
}

}  // namespace

Result<std::unique_ptr<ParticipantAudit>> ParticipantAudit::start(
    const dds::Participant& participant) {
  auto participants =
      builtin_reader(participant, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, "DCPSParticipant");
  if (!participants) return participants.error();
  auto publications =
      builtin_reader(participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, "DCPSPublication");
  if (!publications) return publications.error();
  auto subscriptions =
      builtin_reader(participant, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, "DCPSSubscription");
  if (!subscriptions) return subscriptions.error();
  dds_guid_t own{};
  if (const dds_return_t rc = dds_get_guid(participant.handle(), &own); rc != DDS_RETCODE_OK)
    return io_error(fmt::format("DDS: no GUID for the participant: {}", dds_strretcode(rc)));
  return std::unique_ptr<ParticipantAudit>(new ParticipantAudit(
      std::move(participants).value(), std::move(publications).value(),
      std::move(subscriptions).value(), guid_text(own)));
}

ParticipantAudit::ParticipantAudit(dds::Entity participants, dds::Entity publications,
                                   dds::Entity subscriptions, std::string own_key)
    : participants_(std::move(participants)),
      publications_(std::move(publications)),
      subscriptions_(std::move(subscriptions)),
      own_key_(std::move(own_key)),
      ledger_(kGrace, kCapacity),
      log_budget_(kLogsPerSecond, kLogBurst, ParticipantLedger::Clock::now()) {
  thread_ = std::thread([this] { run(); });
}

ParticipantAudit::~ParticipantAudit() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

ParticipantCounts ParticipantAudit::counts() const {
  const std::lock_guard lock(mutex_);
  return ledger_.counts();
}

void ParticipantAudit::run() {
  std::unique_lock lock(mutex_);
  while (!wake_.wait_for(lock, kPollEvery, [this] { return stopping_; })) {
    lock.unlock();
    poll();
    lock.lock();
  }
}

void ParticipantAudit::poll() {
  // Endpoints first: a participant that appears and announces its endpoints
  // between two polls is never judged pending.
  take_endpoints(publications_);
  take_endpoints(subscriptions_);
  take_participants();
  std::vector<std::string> expired;
  {
    const std::lock_guard lock(mutex_);
    expired = ledger_.expire(ParticipantLedger::Clock::now());
  }
  for (const std::string& p : expired)
    report_refused(p, fmt::format("has not authenticated {} s after it appeared",
                                  std::chrono::duration_cast<std::chrono::seconds>(kGrace).count()));
}

void ParticipantAudit::take_endpoints(const dds::Entity& reader) {
  const auto now = ParticipantLedger::Clock::now();
  take_batch<dds_builtintopic_endpoint_t>(reader, [&](const auto& endpoint, const auto& info) {
    if (!info.valid_data) return;
    const std::string key = guid_text(endpoint.participant_key);
    if (key == own_key_) return;
    const std::lock_guard lock(mutex_);
    ledger_.endpoint_seen(key, now);
  });
}

void ParticipantAudit::take_participants() {
  const auto now = ParticipantLedger::Clock::now();
  take_batch<dds_builtintopic_participant_t>(
      participants_, [&](const auto& participant, const auto& info) {
        const std::string key = guid_text(participant.key);
        if (key == own_key_) return;
        bool refused = false;
        {
          const std::lock_guard lock(mutex_);
          // One sample may say both (it appeared and left between two polls).
          if (info.valid_data) ledger_.discovered(key, now);
          if (info.instance_state != DDS_IST_ALIVE) refused = ledger_.left(key);
        }
        if (refused) report_refused(key, "left without having authenticated");
      });
}

void ParticipantAudit::report_refused(const std::string& participant, std::string_view how) {
  if (!log_budget_.take(ParticipantLedger::Clock::now())) {
    ++unlogged_;
    return;
  }
  spdlog::warn(
      "DDS Security: participant {} {}: refused (no certificate, a foreign CA, or permissions "
      "that fail){}",
      participant, how,
      unlogged_ > 0 ? fmt::format("; {} more refused since the last such line", unlogged_) : "");
  unlogged_ = 0;
}

}  // namespace lungstream::server
