// What the SDK's DDS tests share: a server in miniature that publishes a
// coded stream over real Cyclone DDS, and waits on conditions.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <thread>

#include "lungstream/proto/dds.h"
#include "lungstream/proto/stream_codec.h"
#include "lungstream/sdk/client.h"

namespace lungstream::sdk {

using namespace std::chrono_literals;

inline std::string loopback_config() { return std::string("file://") + LUNGSTREAM_LOOPBACK_PROFILE; }

inline std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

// A server in miniature: StreamInfo once, then frames with a keyframe every
// ten, each predicted from the one before; answers keyframe requests.
class Publisher {
 public:
  static constexpr std::uint32_t kVertices = 500;

  Publisher(std::uint32_t domain, std::string id, std::int64_t start_ns = 1)
      : participant_(dds::Participant::create({domain, {}, {}}).value()),
        stream_(dds::Writer::create(participant_, proto::kStreamTopic).value()),
        keyframes_(dds::Writer::create(participant_, proto::kKeyframeTopic).value()),
        frames_(dds::Writer::create(participant_, proto::kFrameTopic).value()),
        control_(dds::Reader::create(participant_, proto::kControlTopic).value()),
        id_(std::move(id)),
        encoder_(id_, kVertices, nullptr),
        q_(3 * kVertices) {
    for (std::uint32_t t = 0; t + 2 < kVertices; ++t) indices_.insert(indices_.end(), {t, t + 1, t + 2});
    proto::StreamSetup setup;
    setup.stream_id = id_;
    setup.vertex_count = kVertices;
    setup.indices = indices_;
    v1::StreamInfo info = proto::describe_stream(setup).value();
    info.set_stream_start_time_ns(start_ns);
    v1::Fiducial* apex = info.add_fiducials();
    apex->set_name("apex_left");
    apex->set_x_mm(80.0);
    apex->set_y_mm(10.0);
    apex->set_z_mm(120.0);
    info.mutable_breathing()->set_breaths_per_min(15.0);
    info_bytes_ = info.SerializeAsString();
    EXPECT_TRUE(stream_.write(id_, 0, bytes_of(info_bytes_)));
  }

  // Publishes frame `seq_`; `drop` skips the write (a lost frame).
  void step(bool drop = false) {
    control_.take([&](const dds::EnvelopeView& e) {
      if (auto c = proto::parse_control(e.payload, id_); c && c->has_keyframe_request()) {
        ++requests_;
      }
    });
    for (auto& v : q_) v += static_cast<std::int32_t>(rng_() % 7) - 3;
    const bool key = seq_ % 10 == 0 || requests_ > answered_;
    if (requests_ > answered_) answered_ = requests_;
    v1::Frame f = key ? encoder_.encode(seq_, q_).value() : encoder_.encode(seq_, q_, previous_, seq_ - 1).value();
    f.set_server_time_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count());
    f.set_depicts_time_ns(static_cast<std::int64_t>(seq_) * 16'666'667);
    f.set_volume_ml(2400.0 + static_cast<double>(seq_));
    const std::string bytes = f.SerializeAsString();
    if (!drop) {
      EXPECT_TRUE((key ? keyframes_ : frames_).write(id_, seq_, bytes_of(bytes)));
    }
    previous_ = q_;
    ++seq_;
  }

  // A keyframe of the current positions under another seq, written by this
  // server's own keyframe writer (as a peer spoofing its identity would).
  void publish_keyframe_at(std::uint64_t seq) {
    const v1::Frame f = encoder_.encode(seq, q_).value();
    EXPECT_TRUE(keyframes_.write(id_, seq, bytes_of(f.SerializeAsString())));
  }

  // A predicted frame claiming the next seq, predicted from the newest one
  // as a forger sees it (not the stream's own reconstruction), so on the
  // real chain it decodes and fails its checksum. Written by this server's
  // own frame writer.
  void forge_next() {
    if (previous_.empty()) return;
    std::vector<std::int32_t> forged_reference = previous_, forged = previous_;
    for (auto& v : forged_reference) v += static_cast<std::int32_t>(rng_() % 5) - 2;
    for (auto& v : forged) v += static_cast<std::int32_t>(rng_() % 5) - 2;
    proto::StreamEncoder forger(id_, kVertices, nullptr);
    const v1::Frame f = forger.encode(seq_, forged, forged_reference, seq_ - 1).value();
    EXPECT_TRUE(frames_.write(id_, seq_, bytes_of(f.SerializeAsString())));
  }

  // The StreamInfo again with another breathing rate, as a server does after
  // a breathing change.
  void republish(double breaths_per_min) {
    v1::StreamInfo info;
    ASSERT_TRUE(info.ParseFromString(info_bytes_));
    info.mutable_breathing()->set_breaths_per_min(breaths_per_min);
    info_bytes_ = info.SerializeAsString();
    EXPECT_TRUE(stream_.write(id_, 1, bytes_of(info_bytes_)));
  }

  const dds::Participant& participant() const { return participant_; }
  dds::Writer& stream_writer() { return stream_; }
  dds::Writer& frame_writer() { return frames_; }
  std::uint64_t requests() const { return requests_; }
  std::uint64_t seq() const { return seq_; }
  const std::vector<std::uint32_t>& indices() const { return indices_; }

 private:
  dds::Participant participant_;
  dds::Writer stream_, keyframes_, frames_;
  dds::Reader control_;
  std::string id_;
  proto::StreamEncoder encoder_;
  std::vector<std::uint32_t> indices_;
  std::vector<std::int32_t> q_, previous_;
  std::string info_bytes_;
  std::mt19937 rng_{3};
  std::uint64_t seq_ = 0, requests_ = 0, answered_ = 0;
};

// Triangles with their smallest corner first: the index codec may rotate
// the corners of a triangle (winding kept).
inline std::vector<std::uint32_t> canonical(std::vector<std::uint32_t> indices) {
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    const auto first = indices.begin() + static_cast<std::ptrdiff_t>(t);
    std::rotate(first, std::min_element(first, first + 3), first + 3);
  }
  return indices;
}

inline ClientOptions options_for(std::uint32_t domain, std::string id = "lung") {
  ClientOptions o;
  o.domain = domain;
  o.stream_id = std::move(id);
  return o;
}

// Polls until `done` or a generous deadline (discovery over loopback takes
// a few hundred milliseconds); returns done().
template <typename Done>
bool eventually(Done done, std::chrono::seconds limit = 20s) {
  // done() is not called again once it held: it may acquire something.
  const auto deadline = std::chrono::steady_clock::now() + limit;
  for (;;) {
    if (done()) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(10ms);
  }
}

inline void run_frames(Publisher& p, int count, int drop_at = -1) {
  for (int k = 0; k < count; ++k) {
    p.step(k == drop_at);
    std::this_thread::sleep_for(5ms);
  }
}

}  // namespace lungstream::sdk
