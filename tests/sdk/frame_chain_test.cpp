// The chain's policy on real coded frames: out-of-order arrival, loss,
// corruption, late join and restarts.
#include "frame_chain.h"

#include <gtest/gtest.h>

#include <random>

namespace lungstream::sdk {
namespace {

using namespace std::chrono_literals;
using Clock = FrameChain::Clock;

// A small stream: a random walk of positions on the grid, keyframe every
// `key_every` frames, each predicted frame from the one before it.
struct Stream {
  static constexpr std::uint32_t kVertices = 300;
  std::vector<std::uint32_t> indices;
  std::unique_ptr<proto::StreamDecoder> decoder;
  std::vector<v1::Frame> frames;
  std::vector<std::vector<std::int32_t>> truth;

  explicit Stream(std::size_t count, std::size_t key_every = 10) {
    for (std::uint32_t t = 0; t + 2 < kVertices; ++t) indices.insert(indices.end(), {t, t + 1, t + 2});
    proto::StreamSetup setup;
    setup.stream_id = "lung";
    setup.vertex_count = kVertices;
    setup.indices = indices;
    v1::StreamInfo info = proto::describe_stream(setup).value();
    decoder = std::make_unique<proto::StreamDecoder>(proto::StreamDecoder::create(info).value());
    proto::StreamEncoder encoder("lung", kVertices, nullptr);
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> step(-3, 3);
    std::vector<std::int32_t> q(3 * kVertices);
    for (auto& v : q) v = step(rng) * 100;
    for (std::size_t k = 0; k < count; ++k) {
      for (auto& v : q) v += step(rng);
      const bool key = k % key_every == 0;
      frames.push_back(key ? encoder.encode(k, q).value()
                           : encoder.encode(k, q, truth.back(), k - 1).value());
      truth.push_back(q);
    }
  }
};

struct Delivered {
  std::vector<std::uint64_t> seqs;
  bool exact = true;
};

FrameChain::Deliver collect(Delivered& d, const Stream& s) {
  return [&d, &s](const v1::Frame& f, std::span<const std::int32_t> q) {
    d.seqs.push_back(f.seq());
    d.exact = d.exact && f.seq() < s.truth.size() &&
              std::equal(q.begin(), q.end(), s.truth[f.seq()].begin());
  };
}

TEST(FrameChain, DecodesAStreamInOrderBitExact) {
  Stream s(40);
  FrameChain chain(60ms);
  chain.reset(s.decoder.get());
  Delivered d;
  const auto now = Clock::now();
  for (const v1::Frame& f : s.frames) {
    chain.offer(f);
    chain.drain(now, collect(d, s));
  }
  ASSERT_EQ(d.seqs.size(), 40u);
  EXPECT_TRUE(d.exact);
  EXPECT_EQ(chain.counters().gaps, 0u);
  EXPECT_FALSE(chain.keyframe_needed());
}

TEST(FrameChain, WaitsForAReferenceThatArrivesLate) {
  Stream s(5);
  FrameChain chain(60ms);
  chain.reset(s.decoder.get());
  Delivered d;
  const auto now = Clock::now();
  // Frame 2 (predicted from 1) overtakes frame 1.
  for (std::size_t k : {0u, 2u, 1u, 3u, 4u}) {
    chain.offer(s.frames[k]);
    chain.drain(now, collect(d, s));
  }
  EXPECT_EQ(d.seqs, (std::vector<std::uint64_t>{0, 1, 2, 3, 4}));
  EXPECT_TRUE(d.exact);
  EXPECT_EQ(chain.counters().gaps, 0u);
}

TEST(FrameChain, ALostFrameBreaksTheChainUntilTheNextKeyframe) {
  Stream s(25, 10);
  FrameChain chain(60ms);
  chain.reset(s.decoder.get());
  Delivered d;
  auto now = Clock::now();
  for (std::size_t k = 0; k < 25; ++k) {
    now += 16ms;
    if (k == 4) continue;  // lost
    chain.offer(s.frames[k]);
    chain.drain(now, collect(d, s));
    if (k >= 5 && k < 10) {
      // After the reorder wait the chain gives up and wants a keyframe.
      chain.drain(now + 100ms, collect(d, s));
      EXPECT_EQ(chain.keyframe_needed(), v1::KeyframeRequest::REASON_MISSING_FRAME);
    }
  }
  std::vector<std::uint64_t> expected{0, 1, 2, 3};
  for (std::uint64_t k = 10; k < 25; ++k) expected.push_back(k);
  EXPECT_EQ(d.seqs, expected);
  EXPECT_TRUE(d.exact);
  EXPECT_EQ(chain.counters().gaps, 1u);
  EXPECT_FALSE(chain.keyframe_needed());
}

TEST(FrameChain, AKeyframeBeforeTheStreamInfoIsKeptForALateJoiner) {
  Stream s(3);
  FrameChain chain(60ms);
  Delivered d;
  const auto now = Clock::now();
  chain.offer(s.frames[0]);
  chain.drain(now, collect(d, s));
  EXPECT_TRUE(d.seqs.empty());
  chain.reset(s.decoder.get());  // the StreamInfo arrives
  chain.offer(s.frames[1]);
  chain.drain(now, collect(d, s));
  EXPECT_EQ(d.seqs, (std::vector<std::uint64_t>{0, 1}));
}

TEST(FrameChain, ALateJoinerWithoutAKeyframeAsksForOne) {
  Stream s(12, 10);
  FrameChain chain(60ms);
  chain.reset(s.decoder.get());
  Delivered d;
  const auto now = Clock::now();
  for (std::size_t k = 3; k < 7; ++k) chain.offer(s.frames[k]);
  chain.drain(now + 1s, collect(d, s));
  EXPECT_TRUE(d.seqs.empty());
  EXPECT_EQ(chain.keyframe_needed(), v1::KeyframeRequest::REASON_LATE_JOIN);
  chain.offer(s.frames[10]);
  chain.offer(s.frames[11]);
  chain.drain(now + 1s, collect(d, s));
  EXPECT_EQ(d.seqs, (std::vector<std::uint64_t>{10, 11}));
  EXPECT_EQ(chain.counters().gaps, 0u);  // nothing was reconstructed before
}

TEST(FrameChain, CorruptPayloadsAndChecksumsAreCountedNotShown) {
  Stream s(6);
  FrameChain chain(60ms);
  chain.reset(s.decoder.get());
  Delivered d;
  const auto now = Clock::now();
  v1::Frame bad_checksum = s.frames[2];
  bad_checksum.set_checksum(bad_checksum.checksum() ^ 1);
  v1::Frame bad_payload = s.frames[0];
  bad_payload.mutable_payload()->resize(bad_payload.payload().size() / 2);
  chain.offer(bad_payload);  // seq 0: refused, and the real keyframe behind it still counts
  chain.drain(now, collect(d, s));
  EXPECT_EQ(chain.counters().decode_errors, 1u);
  EXPECT_EQ(chain.keyframe_needed(), v1::KeyframeRequest::REASON_DECODE_ERROR);
  chain.offer(bad_payload);
  chain.offer(s.frames[0]);
  chain.drain(now, collect(d, s));
  EXPECT_EQ(chain.counters().decode_errors, 2u);
  EXPECT_EQ(d.seqs, (std::vector<std::uint64_t>{0}));
  EXPECT_FALSE(chain.keyframe_needed());

  FrameChain fresh(60ms);
  fresh.reset(s.decoder.get());
  Delivered e;
  for (const v1::Frame& f : {s.frames[0], s.frames[1], bad_checksum})
    fresh.offer(f);
  fresh.drain(now, collect(e, s));
  EXPECT_EQ(e.seqs, (std::vector<std::uint64_t>{0, 1}));
  EXPECT_EQ(fresh.counters().checksum_failures, 1u);
  EXPECT_EQ(fresh.keyframe_needed(), v1::KeyframeRequest::REASON_CHECKSUM_MISMATCH);
  EXPECT_TRUE(e.exact);
}

TEST(FrameChain, StaleAndFarAheadFramesAreRefused) {
  Stream s(4);
  FrameChain chain(60ms);
  chain.reset(s.decoder.get());
  Delivered d;
  const auto now = Clock::now();
  for (std::size_t k = 0; k < 3; ++k) chain.offer(s.frames[k]);
  chain.drain(now, collect(d, s));
  chain.offer(s.frames[1]);  // a duplicate
  v1::Frame far = s.frames[3];
  far.set_seq(far.seq() + 10 * FrameChain::kMaxAhead);
  chain.offer(far);
  chain.offer(s.frames[3]);
  chain.drain(now, collect(d, s));
  EXPECT_EQ(d.seqs, (std::vector<std::uint64_t>{0, 1, 2, 3}));
  EXPECT_EQ(chain.counters().stale, 1u);
  EXPECT_EQ(chain.counters().too_far_ahead, 1u);
}

TEST(FrameChain, AFarAheadFrameFromBeforeTheStartIsDroppedOnceTheChainStarts) {
  Stream s(4);
  FrameChain chain(60ms);
  chain.reset(s.decoder.get());
  Delivered d;
  const auto now = Clock::now();
  v1::Frame far = s.frames[1];  // predicted: it would wait for a reference forever
  far.set_seq(far.seq() + 10 * FrameChain::kMaxAhead);
  far.set_predicted_from(far.seq() - 1);
  chain.offer(far);
  for (std::size_t k = 0; k < 4; ++k) chain.offer(s.frames[k]);
  chain.drain(now, collect(d, s));
  chain.drain(now + 1s, collect(d, s));
  EXPECT_EQ(d.seqs, (std::vector<std::uint64_t>{0, 1, 2, 3}));
  EXPECT_EQ(chain.counters().too_far_ahead, 1u);
  EXPECT_TRUE(chain.has_reference());  // the stray frame did not break the chain
}

TEST(FrameChain, ARestartedServerStartsANewChain) {
  Stream s(5);
  FrameChain chain(60ms);
  chain.reset(s.decoder.get());
  Delivered d;
  const auto now = Clock::now();
  for (std::size_t k = 0; k < 5; ++k) chain.offer(s.frames[k]);
  chain.drain(now, collect(d, s));
  chain.reset(s.decoder.get());  // new StreamInfo: seqs start at 0 again
  chain.offer(s.frames[0]);
  chain.offer(s.frames[1]);
  chain.drain(now, collect(d, s));
  EXPECT_EQ(d.seqs, (std::vector<std::uint64_t>{0, 1, 2, 3, 4, 0, 1}));
  EXPECT_EQ(chain.counters().gaps, 0u);
}

TEST(FrameChain, PendingFramesAreBounded) {
  Stream s(40, 100);
  FrameChain chain(60ms);
  chain.reset(s.decoder.get());
  const auto now = Clock::now();
  Delivered d;
  // Everything but the keyframe: nothing decodes, at most kMaxPending wait.
  for (std::size_t k = 1; k < 40; ++k) chain.offer(s.frames[k]);
  chain.drain(now, collect(d, s));
  EXPECT_TRUE(d.seqs.empty());
  chain.offer(s.frames[0]);  // too old now to help the frames still held
  chain.drain(now, collect(d, s));
  EXPECT_EQ(d.seqs, (std::vector<std::uint64_t>{0}));
}

// A chain of a 60 Hz stream that has verified frame 0 of s at `now`.
struct Started {
  FrameChain chain{60ms};
  Delivered delivered;
  Started(const Stream& s, Clock::time_point now) {
    chain.reset(s.decoder.get(), 60.0);
    chain.offer(s.frames[0], now);
    chain.drain(now, collect(delivered, s));
  }
};

v1::Frame with_wrong_checksum(v1::Frame f) {
  f.set_checksum(f.checksum() ^ 1);
  return f;
}

// A keyframe that decodes and verifies but lies far ahead of what the
// stream's rate allows since the last verified frame: taken, it would make
// every real frame after it stale for minutes.
TEST(FrameChain, AFarAheadKeyframeIsDroppedAndTheRealFramesGoOn) {
  Stream s(10, 100);
  const auto now = Clock::now();
  Started started(s, now);
  FrameChain& chain = started.chain;
  proto::StreamEncoder forger("lung", Stream::kVertices, nullptr);
  chain.offer(forger.encode(5000, s.truth[0]).value(), now + 20ms);
  chain.drain(now + 20ms, collect(started.delivered, s));
  for (std::size_t k = 1; k < 10; ++k) chain.offer(s.frames[k], now + 40ms);
  chain.drain(now + 40ms, collect(started.delivered, s));
  EXPECT_EQ(started.delivered.seqs, (std::vector<std::uint64_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_TRUE(started.delivered.exact);
  EXPECT_EQ(chain.counters().too_far_ahead, 1u);
  EXPECT_EQ(chain.counters().stale, 0u);
}

TEST(FrameChain, TheWindowAheadGrowsWithTheTimeSinceTheLastVerifiedFrame) {
  Stream s(2, 100);
  const auto now = Clock::now();
  Started started(s, now);
  // 10 s without a frame (a paused app, a lossy link): the server's keyframe
  // of 600 frames later is the stream going on, not an attack.
  proto::StreamEncoder encoder("lung", Stream::kVertices, nullptr);
  started.chain.offer(encoder.encode(600, s.truth[1]).value(), now + 10s);
  std::vector<std::uint64_t> seqs;  // collect() knows the truth of seqs 0 and 1 only
  started.chain.drain(now + 10s, [&](const v1::Frame& f, std::span<const std::int32_t> q) {
    seqs.push_back(f.seq());
    EXPECT_TRUE(std::equal(q.begin(), q.end(), s.truth[1].begin()));
  });
  EXPECT_EQ(seqs, (std::vector<std::uint64_t>{600}));
  EXPECT_EQ(started.chain.counters().too_far_ahead, 0u);
}

// Frames that claim the next seq and are predicted from the newest verified
// frame, but are not the server's (their reconstruction fails its checksum),
// each arriving before the real one: the real frames still verify.
TEST(FrameChain, ForgedNextSeqFramesDoNotStarveTheRealOnes) {
  Stream s(30, 100);
  auto now = Clock::now();
  Started started(s, now);
  FrameChain& chain = started.chain;
  for (std::size_t k = 1; k < 30; ++k) {
    now += 16ms;
    chain.offer(with_wrong_checksum(s.frames[k]), now);
    chain.offer(s.frames[k], now);
    chain.drain(now, collect(started.delivered, s));
  }
  ASSERT_EQ(started.delivered.seqs.size(), 30u);
  EXPECT_EQ(started.delivered.seqs.back(), 29u);
  EXPECT_TRUE(started.delivered.exact);
  EXPECT_EQ(chain.counters().checksum_failures, 29u);  // each forgery counted
  EXPECT_EQ(chain.counters().gaps, 0u);
  EXPECT_FALSE(chain.keyframe_needed());
}

TEST(FrameChain, AFewFramesAreKeptPerSeqAndTheRestCounted) {
  Stream s(2, 100);
  const auto now = Clock::now();
  Started started(s, now);
  for (std::size_t k = 0; k < FrameChain::kMaxCandidates + 3; ++k)
    started.chain.offer(with_wrong_checksum(s.frames[1]), now);
  started.chain.drain(now, collect(started.delivered, s));
  EXPECT_EQ(started.chain.counters().unchained, 3u);
  EXPECT_EQ(started.chain.counters().checksum_failures, FrameChain::kMaxCandidates);
}

}  // namespace
}  // namespace lungstream::sdk
