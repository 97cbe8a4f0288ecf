// The server's answers to hostile TimeRequests and its rate limits, on a
// fake clock. Labelled `untrusted`: CI runs it again under ASan and UBSan.
#include "time_answers.h"

#include <gtest/gtest.h>

#include <string>

namespace lungstream::server {
namespace {

using Clock = TimeAnswers::Clock;

std::string request(const std::string& client, std::uint64_t seq, std::int64_t t1 = 5,
                    const std::string& stream = "lung") {
  v1::TimeRequest r;
  r.set_stream_id(stream);
  r.set_protocol_version(proto::kProtocolVersion);
  r.set_client_id(client);
  r.set_request_seq(seq);
  r.set_client_send_ns(t1);
  return r.SerializeAsString();
}

std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(TimeAnswers, EchoesTheRequestWithTheReceiveTime) {
  const auto now = Clock::now();
  TimeAnswers answers("lung", now);
  const auto reply = answers.answer(proto::kProtocolVersion, bytes_of(request("hs", 7, 123)),
                                    "w1", 456, now);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->stream_id(), "lung");
  EXPECT_EQ(reply->client_id(), "hs");
  EXPECT_EQ(reply->request_seq(), 7u);
  EXPECT_EQ(reply->client_send_ns(), 123);
  EXPECT_EQ(reply->server_receive_ns(), 456);
  EXPECT_EQ(answers.counters().replied, 1u);
}

TEST(TimeAnswers, MalformedRequestsAreCountedAndUnanswered) {
  const auto now = Clock::now();
  TimeAnswers answers("lung", now);
  const std::string garbage = "\xff\xff\xff\xff";
  EXPECT_FALSE(answers.answer(proto::kProtocolVersion, bytes_of(garbage), "w", 0, now));
  EXPECT_FALSE(answers.answer(1, bytes_of(request("hs", 1)), "w", 0, now));  // envelope version
  EXPECT_FALSE(answers.answer(proto::kProtocolVersion, bytes_of(request("hs", 1, 5, "other")),
                              "w", 0, now));
  EXPECT_FALSE(answers.answer(proto::kProtocolVersion, bytes_of(request("", 1)), "w", 0, now));
  EXPECT_FALSE(answers.answer(proto::kProtocolVersion,
                              bytes_of(request(std::string(129, 'x'), 1)), "w", 0, now));
  EXPECT_FALSE(answers.answer(proto::kProtocolVersion, bytes_of(request("hs", 0)), "w", 0, now));
  const TimeCounters c = answers.counters();
  EXPECT_EQ(c.received, 6u);
  EXPECT_EQ(c.rejected, 6u);
  EXPECT_EQ(c.replied, 0u);
  EXPECT_EQ(c.writers, 0u);  // a refused request costs no bucket
}

TEST(TimeAnswers, AWritersFloodGetsItsBurstThenItsRate) {
  const auto now = Clock::now();
  TimeAnswers answers("lung", now);
  int replied = 0;
  for (std::uint64_t seq = 1; seq <= 1000; ++seq)
    replied += answers.answer(proto::kProtocolVersion, bytes_of(request("hs", seq)), "w", 0, now)
                   ? 1
                   : 0;
  EXPECT_EQ(replied, static_cast<int>(TimeAnswers::kPerWriterBurst));
  // A second later: the rate's worth, capped at the burst.
  replied = 0;
  for (std::uint64_t seq = 1001; seq <= 2000; ++seq)
    replied += answers.answer(proto::kProtocolVersion, bytes_of(request("hs", seq)), "w", 0,
                              now + std::chrono::seconds(1))
                   ? 1
                   : 0;
  EXPECT_EQ(replied, static_cast<int>(TimeAnswers::kPerWriterBurst));
  EXPECT_EQ(answers.counters().rate_limited, 2000u - 2u * static_cast<unsigned>(replied));
}

TEST(TimeAnswers, AnotherWriterClaimingAClientIdDoesNotSpendItsTokens) {
  const auto now = Clock::now();
  TimeAnswers answers("lung", now);
  for (std::uint64_t seq = 1; seq <= 100; ++seq)
    answers.answer(proto::kProtocolVersion, bytes_of(request("victim", seq)), "attacker", 0, now);
  EXPECT_TRUE(
      answers.answer(proto::kProtocolVersion, bytes_of(request("victim", 1)), "victim", 0, now));
}

TEST(TimeAnswers, ManyWritersTogetherAreBoundedByTheStreamsBucket) {
  const auto now = Clock::now();
  TimeAnswers answers("lung", now);
  int replied = 0;
  for (int w = 0; w < 1000; ++w)
    replied += answers.answer(proto::kProtocolVersion, bytes_of(request("hs", 1)),
                              "w" + std::to_string(w), 0, now)
                   ? 1
                   : 0;
  EXPECT_EQ(replied, static_cast<int>(TimeAnswers::kTotalBurst));
  EXPECT_LE(answers.counters().writers, TimeAnswers::kMaxWriters);
  EXPECT_GT(answers.counters().writers_evicted, 0u);
}

}  // namespace
}  // namespace lungstream::server
