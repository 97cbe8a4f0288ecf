#include "control.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>

#include "lungstream/proto/proto.h"

namespace lungstream::server {

Result<Breathing> apply_breathing_change(const Breathing& current,
                                         const v1::BreathingChange& change) {
  Breathing next = current;
  if (!change.preset().empty()) {
    // The preset's name comes from the network: keep it out of the log if absurd.
    if (change.preset().size() > 64) return invalid_argument("preset name too long");
    auto preset = pv::find_preset(change.preset());
    if (!preset) return preset.error();
    next.patient = *preset;
    next.preset = change.preset();
  }
  bool one_by_one = false;
  if (change.has_breaths_per_min()) {
    next.patient.pattern.breaths_per_min = change.breaths_per_min();
    one_by_one = true;
  }
  if (change.has_inspiratory_expiratory_ratio()) {
    // I:E as one number, inhalation time over exhalation time.
    next.patient.pattern.inspiratory_ratio = change.inspiratory_expiratory_ratio();
    next.patient.pattern.expiratory_ratio = 1.0;
    one_by_one = true;
  }
  if (change.has_tidal_volume_ml()) {
    next.patient.pv.tidal_ml = change.tidal_volume_ml();
    one_by_one = true;
  }
  if (!one_by_one && change.preset().empty()) return invalid_argument("the change changes nothing");
  if (one_by_one) next.preset.clear();
  if (auto status = pv::validate(next.patient); !status) return status.error();
  return next;
}

ControlHandler::ControlHandler(std::string stream_id, bool allow_breathing_changes,
                               Breathing breathing, BreathingCheck check, ControlLimits limits)
    : stream_id_(std::move(stream_id)),
      allow_breathing_changes_(allow_breathing_changes),
      limits_(limits),
      check_(std::move(check)),
      breathing_(std::move(breathing)),
      clients_(limits.max_clients),
      total_bucket_(limits.total_rate_per_s, limits.total_burst, Clock::now()),
      keyframe_bucket_(limits.keyframe_rate_per_s, limits.keyframe_burst, Clock::now()) {}

namespace {

// Rejection reasons can quote the sender's strings: keep the log one line.
std::string printable(std::string_view text, std::size_t max_chars = 200) {
  std::string out;
  for (const char ch : text.substr(0, max_chars)) out += (ch >= 32 && ch < 127) ? ch : '?';
  if (text.size() > max_chars) out += "...";
  return out;
}

// Client ids key the per-client table and appear in logs and --stats-json.
bool valid_client_id(std::string_view id) {
  if (id.empty() || id.size() > 128) return false;
  for (const char ch : id)
    if (ch <= 32 || ch >= 127) return false;
  return true;
}

}  // namespace

void ControlHandler::reject(const std::string& why) {
  ++counters_.rejected;
  ++unlogged_rejections_;
  last_rejection_ = printable(why);
}

ControlHandler::Admission ControlHandler::admit(const v1::Control& control, std::uint64_t writer,
                                                Clock::time_point now) {
  BoundedTable<Client>::Entry& entry = clients_.find_or_add(std::to_string(writer), now, [&] {
    Client c{TokenBucket(limits_.client_rate_per_s, limits_.client_burst, now), 0, {}};
    c.counts.writer = writer;
    return c;
  });
  Client& client = entry.value;
  client.counts.client_id = control.client_id();
  if (control.request_seq() <= client.last_request_seq) {
    ++client.counts.duplicates;
    return Admission::duplicate;
  }
  client.last_request_seq = control.request_seq();
  if (!client.bucket.take(now)) {
    ++client.counts.rate_limited;
    return Admission::rate_limited;
  }
  if (!total_bucket_.take(now)) {
    ++client.counts.rate_limited;
    return Admission::total_rate_limited;
  }
  ++client.counts.accepted;
  return Admission::accepted;
}

void ControlHandler::handle(ControlTopic topic, std::string_view envelope_stream_id,
                            std::uint32_t envelope_protocol_version,
                            std::span<const std::uint8_t> payload, std::uint64_t writer,
                            Clock::time_point now) {
  const std::lock_guard lock(mutex_);
  if (envelope_stream_id != stream_id_) {
    ++counters_.other_streams;  // another stream's control: not ours to judge
    return;
  }
  ++counters_.received;
  if (envelope_protocol_version != proto::kProtocolVersion)
    reject(fmt::format("envelope protocol version {} (want {})", envelope_protocol_version,
                       proto::kProtocolVersion));
  else if (payload.size() > kMaxControlBytes)
    reject(fmt::format("{} bytes, more than a control message can be", payload.size()));
  else if (auto control = proto::parse_control(payload, stream_id_); !control)
    reject(control.error().message);
  else if (!valid_client_id(control->client_id()))
    reject("control message without a valid client_id (1 to 128 printable characters)");
  else if (topic == ControlTopic::control && control->has_keyframe_request())
    handle_keyframe_request(*control, writer, now);
  else if (topic == ControlTopic::control && control->has_breathing_change()) {
    ++counters_.breathing_on_control;
    reject("breathing change on the control topic refused (it belongs on " +
           std::string(proto::kBreathingControlTopic.name) + ")");
  } else if (topic == ControlTopic::breathing_control && control->has_breathing_change())
    handle_breathing_change(*control, writer, now);
  else
    reject(topic == ControlTopic::control ? "control message with no request"
                                          : "breathing control message without a change");
  counters_.clients = clients_.size();
  counters_.clients_evicted = clients_.evicted();
  flush_log_locked(now, false);
}

bool ControlHandler::admitted(const v1::Control& control, std::uint64_t writer,
                              Clock::time_point now, std::string_view what) {
  switch (admit(control, writer, now)) {
    case Admission::accepted:
      return true;
    case Admission::duplicate:
      ++counters_.duplicates;
      reject(fmt::format("duplicate request_seq {} from {}", control.request_seq(),
                         control.client_id()));
      return false;
    case Admission::rate_limited:
      ++counters_.rate_limited;
      reject(fmt::format("{} over the rate of client {}", what, control.client_id()));
      return false;
    case Admission::total_rate_limited:
      ++counters_.total_rate_limited;
      reject(fmt::format("{} over the rate of all clients together", what));
      return false;
  }
  return false;
}

void ControlHandler::handle_keyframe_request(const v1::Control& control, std::uint64_t writer,
                                             Clock::time_point now) {
  if (!admitted(control, writer, now, "keyframe request")) return;
  ++counters_.keyframe_requests;
  ++unlogged_requests_;
  keyframe_requested_ = true;
}

void ControlHandler::handle_breathing_change(const v1::Control& control, std::uint64_t writer,
                                             Clock::time_point now) {
  if (!allow_breathing_changes_) {
    ++counters_.breathing_refused;
    reject("breathing change refused (start with --allow-breathing-changes to permit them)");
    return;
  }
  if (!admitted(control, writer, now, "breathing change")) return;
  auto next = apply_breathing_change(breathing_, control.breathing_change());
  if (!next) {
    reject("breathing change rejected: " + next.error().message);
    return;
  }
  if (auto checked = check_ ? check_(*next) : Status(Ok{}); !checked) {
    reject("breathing change rejected: " + checked.error().message);
    return;
  }
  ++counters_.breathing_changes;
  if (pending_change_) ++counters_.breathing_coalesced;
  breathing_ = *next;
  pending_change_ = std::move(next).value();
}

bool ControlHandler::take_keyframe_request(Clock::time_point now) {
  const std::lock_guard lock(mutex_);
  if (!keyframe_requested_ || !keyframe_bucket_.take(now)) return false;
  keyframe_requested_ = false;
  return true;
}

std::optional<Breathing> ControlHandler::take_breathing_change(Clock::time_point now) {
  const std::lock_guard lock(mutex_);
  if (!pending_change_) return std::nullopt;
  if (last_change_applied_ && now - *last_change_applied_ < limits_.breathing_interval)
    return std::nullopt;
  last_change_applied_ = now;
  ++counters_.breathing_applied;
  return std::exchange(pending_change_, std::nullopt);
}

Breathing ControlHandler::breathing() const {
  const std::lock_guard lock(mutex_);
  return breathing_;
}

ControlCounters ControlHandler::counters() const {
  const std::lock_guard lock(mutex_);
  return counters_;
}

std::vector<ClientControlCounts> ControlHandler::clients() const {
  const std::lock_guard lock(mutex_);
  std::vector<ClientControlCounts> out;
  for (const auto& [id, entry] : clients_.entries()) out.push_back(entry.value.counts);
  std::sort(out.begin(), out.end(),
            [](const auto& a, const auto& b) { return a.client_id < b.client_id; });
  return out;
}

void ControlHandler::flush_log(Clock::time_point now, bool force) {
  const std::lock_guard lock(mutex_);
  flush_log_locked(now, force);
}

void ControlHandler::flush_log_locked(Clock::time_point now, bool force) {
  if (unlogged_requests_ == 0 && unlogged_rejections_ == 0) return;
  if (!force && now - last_log_ < std::chrono::seconds(1)) return;
  if (unlogged_requests_ > 0)
    spdlog::info("stream {}: {} keyframe request(s) since the last report", stream_id_,
                 unlogged_requests_);
  if (unlogged_rejections_ > 0)
    spdlog::warn(
        "stream {}: rejected {} control message(s) since the last report ({} in all); "
        "last: {}",
        stream_id_, unlogged_rejections_, counters_.rejected, last_rejection_);
  unlogged_requests_ = unlogged_rejections_ = 0;
  last_log_ = now;
}

}  // namespace lungstream::server
