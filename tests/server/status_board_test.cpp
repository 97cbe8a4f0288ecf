// The status aggregate against hostile ClientStatus values. Labelled
// `untrusted`: CI runs it again under ASan and UBSan.
#include "status_board.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "lungstream/proto/proto.h"
#include "lungstream/v1/control.pb.h"

namespace lungstream::server {
namespace {

void report(StatusBoard& board, const std::string& client, std::uint64_t checksum_failures,
            double delay_ms, StatusBoard::Clock::time_point now) {
  v1::ClientStatus s;
  s.set_stream_id("lung");
  s.set_protocol_version(proto::kProtocolVersion);
  s.set_client_id(client);
  s.set_checksum_failures(checksum_failures);
  s.set_presentation_delay_ms(delay_ms);
  std::vector<std::uint8_t> bytes(s.ByteSizeLong());
  s.SerializeToArray(bytes.data(), static_cast<int>(bytes.size()));
  board.handle("lung", proto::kProtocolVersion, bytes, now);
}

TEST(StatusBoard, AbsurdClientValuesAreBoundedAndTheSumNeverWraps) {
  StatusBoard board("lung");
  const auto now = StatusBoard::Clock::now();
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  report(board, "honest", 3, 12.5, now);
  report(board, "liar-1", kMax, 1e300, now);
  report(board, "liar-2", kMax, std::numeric_limits<double>::infinity(), now);
  const StatusSummary s = board.summary(now);
  EXPECT_EQ(s.clients_reporting, 3u);
  // Two liars at uint64 max would wrap the sum to 1 below the honest count.
  EXPECT_GE(s.checksum_failures, 3u);
  EXPECT_LE(s.checksum_failures, 3u + 2'000'000'000u);
  EXPECT_LE(s.presentation_delay_ms_max, 3'600'000.0);
  EXPECT_GE(s.presentation_delay_ms_max, 12.5);
}

v1::ClientStatus presenting(const std::string& client, double offset_ms, double uncertainty_ms,
                            std::uint64_t late, double delay_ms) {
  v1::ClientStatus s;
  s.set_stream_id("lung");
  s.set_protocol_version(proto::kProtocolVersion);
  s.set_client_id(client);
  s.set_clock_offset_ms(offset_ms);
  s.set_clock_uncertainty_ms(uncertainty_ms);
  s.set_late_frames(late);
  s.set_presentation_delay_ms(delay_ms);
  return s;
}

void send(StatusBoard& board, const v1::ClientStatus& s, StatusBoard::Clock::time_point now) {
  const std::string bytes = s.SerializeAsString();
  board.handle("lung", proto::kProtocolVersion,
               {reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()}, now);
}

TEST(StatusBoard, ListsEachClientsNewestPresentation) {
  StatusBoard board("lung");
  const auto now = StatusBoard::Clock::now();
  send(board, presenting("a", 5, 1, 2, 80), now);
  send(board, presenting("b", -120.25, 0.4, 0, 75), now);
  send(board, presenting("a", 37, 0.3, 4, 90), now);  // a's newer report replaces its older
  const std::vector<ClientPresentation> clients = board.clients(now);
  ASSERT_EQ(clients.size(), 2u);
  EXPECT_EQ(clients[0].client_id, "a");
  EXPECT_EQ(clients[0].clock_offset_ms, 37);
  EXPECT_EQ(clients[0].clock_uncertainty_ms, 0.3);
  EXPECT_EQ(clients[0].late_frames, 4u);
  EXPECT_EQ(clients[0].presentation_delay_ms, 90);
  EXPECT_EQ(clients[1].client_id, "b");
  EXPECT_EQ(clients[1].clock_offset_ms, -120.25);
  // A client silent for longer than the window is not listed.
  EXPECT_TRUE(board.clients(now + std::chrono::seconds(11)).empty());
}

TEST(StatusBoard, AbsurdClockValuesAreBoundedAndAMissingEstimateStaysMissing) {
  StatusBoard board("lung");
  const auto now = StatusBoard::Clock::now();
  send(board, presenting("nan", std::numeric_limits<double>::quiet_NaN(),
                         std::numeric_limits<double>::infinity(), ~std::uint64_t{0}, 1),
       now);
  send(board, presenting("huge", 1e300, 1e300, 0, 1), now);
  send(board, presenting("unsynced", 0, -1, 0, 1), now);
  const std::vector<ClientPresentation> clients = board.clients(now);
  ASSERT_EQ(clients.size(), 3u);
  EXPECT_LE(clients[0].clock_offset_ms, 3.2e13);  // "huge"
  EXPECT_LE(clients[0].clock_uncertainty_ms, 3'600'000.0);
  EXPECT_EQ(clients[1].clock_offset_ms, 0);  // "nan"
  EXPECT_EQ(clients[1].clock_uncertainty_ms, -1);
  EXPECT_LE(clients[1].late_frames, 1'000'000'000u);
  EXPECT_EQ(clients[2].clock_uncertainty_ms, -1);  // "unsynced"
}

TEST(StatusBoard, TheClientListIsBoundedByTheTable) {
  StatusBoard board("lung", 4);
  const auto now = StatusBoard::Clock::now();
  for (int i = 0; i < 100; ++i) send(board, presenting("c" + std::to_string(i), 1, 1, 0, 1), now);
  EXPECT_EQ(board.clients(now).size(), 4u);
  EXPECT_EQ(board.summary(now).clients_evicted, 96u);
}

}  // namespace
}  // namespace lungstream::server
