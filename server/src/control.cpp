#include "control.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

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
                               Breathing breathing, BreathingCheck check)
    : stream_id_(std::move(stream_id)),
      allow_breathing_changes_(allow_breathing_changes),
      breathing_(std::move(breathing)),
      check_(std::move(check)) {}

namespace {

// Rejection reasons can quote the sender's strings: keep the log one line.
std::string printable(std::string_view text, std::size_t max_chars = 200) {
  std::string out;
  for (const char ch : text.substr(0, max_chars)) out += (ch >= 32 && ch < 127) ? ch : '?';
  if (text.size() > max_chars) out += "...";
  return out;
}

}  // namespace

void ControlHandler::reject(const std::string& why) {
  ++counters_.rejected;
  ++unlogged_rejections_;
  last_rejection_ = printable(why);
}

void ControlHandler::handle(std::string_view envelope_stream_id,
                            std::uint32_t envelope_protocol_version,
                            std::span<const std::uint8_t> payload, Clock::time_point now) {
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
  else if (control->has_keyframe_request()) {
    ++counters_.keyframe_requests;
    ++unlogged_requests_;
    keyframe_requested_ = true;
  } else if (control->has_breathing_change()) {
    if (!allow_breathing_changes_)
      reject("breathing change refused (start with --allow-breathing-changes to permit them)");
    else if (auto next = apply_breathing_change(breathing_, control->breathing_change()); !next)
      reject("breathing change rejected: " + next.error().message);
    else if (auto checked = check_ ? check_(*next) : Status(Ok{}); !checked)
      reject("breathing change rejected: " + checked.error().message);
    else {
      ++counters_.breathing_changes;
      breathing_ = *next;
      pending_change_ = std::move(next).value();
    }
  } else {
    reject("control message with no request");
  }
  flush_log(now);
}

bool ControlHandler::take_keyframe_request() { return std::exchange(keyframe_requested_, false); }

std::optional<Breathing> ControlHandler::take_breathing_change() {
  return std::exchange(pending_change_, std::nullopt);
}

void ControlHandler::flush_log(Clock::time_point now, bool force) {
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
