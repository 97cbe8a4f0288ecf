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
  latest.presentation_delay_ms =
      std::isfinite(delay) ? std::clamp(delay, 0.0, kMaxPresentationDelayMs) : 0.0;
  latest.checksum_failures = std::min(status->checksum_failures(), kMaxChecksumFailures);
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
