#include "participant_ledger.h"

#include <algorithm>

namespace lungstream::server {

ParticipantLedger::ParticipantLedger(Clock::duration grace, std::size_t capacity)
    : grace_(grace), capacity_(std::max<std::size_t>(capacity, 1)) {}

ParticipantLedger::Entry& ParticipantLedger::entry(const std::string& participant,
                                                   Clock::time_point now) {
  auto it = entries_.find(participant);
  if (it == entries_.end()) {
    if (entries_.size() >= capacity_) evict_stalest();
    it = entries_.emplace(participant, Entry{State::pending, now, now}).first;
    ++counts_.discovered;
  }
  it->second.last_seen = now;
  return it->second;
}

void ParticipantLedger::evict_stalest() {
  auto stalest = entries_.begin();
  for (auto it = entries_.begin(); it != entries_.end(); ++it)
    if (it->second.last_seen < stalest->second.last_seen) stalest = it;
  if (stalest == entries_.end()) return;
  if (stalest->second.state == State::pending) ++counts_.refused;
  entries_.erase(stalest);
  ++counts_.evicted;
}

void ParticipantLedger::discovered(const std::string& participant, Clock::time_point now) {
  entry(participant, now);
}

void ParticipantLedger::endpoint_seen(const std::string& participant, Clock::time_point now) {
  Entry& e = entry(participant, now);
  // A participant judged refused that shows an endpoint after all (a handshake
  // slower than the grace period) is moved, so the counts stay true.
  if (e.state == State::refused) --counts_.refused;
  if (e.state != State::authenticated) ++counts_.authenticated;
  e.state = State::authenticated;
}

bool ParticipantLedger::left(const std::string& participant) {
  const auto it = entries_.find(participant);
  if (it == entries_.end()) return false;
  const bool refused_now = it->second.state == State::pending;
  if (refused_now) ++counts_.refused;
  entries_.erase(it);
  return refused_now;
}

std::vector<std::string> ParticipantLedger::expire(Clock::time_point now) {
  std::vector<std::string> refused;
  for (auto& [participant, e] : entries_) {
    if (e.state != State::pending || now - e.first_seen < grace_) continue;
    e.state = State::refused;
    ++counts_.refused;
    refused.push_back(participant);
  }
  return refused;
}

}  // namespace lungstream::server
