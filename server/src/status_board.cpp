#include "status_board.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "lungstream/proto/proto.h"

namespace lungstream::server {

namespace {

// What a client states is bounded before it is aggregated: a delay beyond an
// hour or a count beyond a billion is no measurement, and must not push the
// gauges (or a sum) to absurd values.
constexpr double kMaxPresentationDelayMs = 3'600'000.0;
constexpr std::uint64_t kMaxChecksumFailures = 1'000'000'000;
constexpr std::uint64_t kMaxLateFrames = 1'000'000'000;
// A client's clock may be on any epoch (an XrTime is 55 years off the Unix
// epoch): an offset is bounded only at a thousand years.
constexpr double kMaxClockOffsetMs = 3.2e13;
constexpr double kMaxClockUncertaintyMs = 3'600'000.0;

double bounded(double value, double lo, double hi, double otherwise) {
  return std::isfinite(value) ? std::clamp(value, lo, hi) : otherwise;
}

std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b) {
  return b > std::numeric_limits<std::uint64_t>::max() - a ? std::numeric_limits<std::uint64_t>::max()
                                                           : a + b;
}

}  // namespace

StatusBoard::StatusBoard(std::string stream_id, std::size_t max_clients, std::chrono::seconds window)
    : stream_id_(std::move(stream_id)), window_(window), clients_(max_clients) {}

void StatusBoard::handle(std::string_view envelope_stream_id,
                         std::uint32_t envelope_protocol_version,
                         std::span<const std::uint8_t> payload, Clock::time_point now) {
  if (envelope_stream_id != stream_id_) return;  // the reader's filter drops these already
  const std::lock_guard lock(mutex_);
  ++received_;
  auto status = proto::parse_client_status(payload, stream_id_);
  if (envelope_protocol_version != proto::kProtocolVersion || !status ||
      status->client_id().empty() || status->client_id().size() > 128) {
    ++rejected_;
    return;
  }
  Latest& latest = clients_.find_or_add(status->client_id(), now, [] { return Latest{}; }).value;
  const double delay = status->presentation_delay_ms();
  latest.presentation_delay_ms = bounded(delay, 0.0, kMaxPresentationDelayMs, 0.0);
  latest.checksum_failures = std::min(status->checksum_failures(), kMaxChecksumFailures);
  latest.clock_offset_ms =
      bounded(status->clock_offset_ms(), -kMaxClockOffsetMs, kMaxClockOffsetMs, 0.0);
  latest.clock_uncertainty_ms =
      status->clock_uncertainty_ms() < 0
          ? -1.0
          : bounded(status->clock_uncertainty_ms(), 0.0, kMaxClockUncertaintyMs, -1.0);
  latest.late_frames = std::min(status->late_frames(), kMaxLateFrames);
}

std::vector<ClientPresentation> StatusBoard::clients(Clock::time_point now) const {
  const std::lock_guard lock(mutex_);
  std::vector<ClientPresentation> out;
  for (const auto& [id, entry] : clients_.entries()) {
    if (now - entry.last_seen > window_) continue;
    const Latest& l = entry.value;
    out.push_back({id, l.presentation_delay_ms, l.clock_offset_ms, l.clock_uncertainty_ms,
                   l.late_frames});
  }
  return out;
}

StatusSummary StatusBoard::summary(Clock::time_point now) const {
  const std::lock_guard lock(mutex_);
  StatusSummary s;
  s.received = received_;
  s.rejected = rejected_;
  s.clients = clients_.size();
  s.clients_evicted = clients_.evicted();
  for (const auto& [id, entry] : clients_.entries()) {
    if (now - entry.last_seen > window_) continue;
    ++s.clients_reporting;
    s.presentation_delay_ms_max = std::max(s.presentation_delay_ms_max, entry.value.presentation_delay_ms);
    s.checksum_failures = saturating_add(s.checksum_failures, entry.value.checksum_failures);
  }
  return s;
}

}  // namespace lungstream::server
