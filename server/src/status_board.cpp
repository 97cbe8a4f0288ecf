#include "status_board.h"

#include <algorithm>
#include <cmath>

#include "lungstream/proto/proto.h"

namespace lungstream::server {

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
  latest.presentation_delay_ms = std::isfinite(delay) ? std::max(0.0, delay) : 0.0;
  latest.checksum_failures = status->checksum_failures();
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
    s.checksum_failures += entry.value.checksum_failures;
  }
  return s;
}

}  // namespace lungstream::server
