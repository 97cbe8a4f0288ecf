// The C API over real DDS: frames that outlive newer ones, the stream and
// its topology, discovery, errors with codes and messages.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <map>
#include <mutex>
#include <thread>

#include "lungstream/sdk/lungstream_sdk.h"
#include "publisher.h"

namespace lungstream::sdk {
namespace {

class CApi : public ::testing::Test {
 protected:
  void SetUp() override { setenv("CYCLONEDDS_URI", loopback_config().c_str(), 1); }
};

lungstream_client* create_client(std::uint32_t domain, double target_delay_ms = 0) {
  lungstream_client_options o;
  lungstream_client_options_init(&o);
  o.stream_id = "lung";
  o.domain = domain;
  o.target_delay_ms = target_delay_ms;
  o.client_id = "c-api-test";
  lungstream_client* client = nullptr;
  EXPECT_EQ(lungstream_client_create(&o, &client), LUNGSTREAM_OK) << lungstream_last_error();
  return client;
}

TEST_F(CApi, HandsOutFramesThatOutliveNewerOnes) {
  Publisher p(217, "lung");
  lungstream_client* client = create_client(217);
  ASSERT_NE(client, nullptr);
  std::atomic<int> calls{0};
  ASSERT_EQ(lungstream_client_set_frame_callback(
                client,
                [](const lungstream_frame_info* info, void* user) {
                  if (info->vertex_count == Publisher::kVertices)
                    ++*static_cast<std::atomic<int>*>(user);
                },
                &calls),
            LUNGSTREAM_OK);
  run_frames(p, 10);
  lungstream_frame* frame = nullptr;
  lungstream_frame_info info{};
  info.struct_size = sizeof info;
  ASSERT_TRUE(eventually([&] {
    return lungstream_client_acquire_latest(client, 0, 0, &frame, &info) == LUNGSTREAM_OK;
  }));
  EXPECT_EQ(info.generation, 1u);
  EXPECT_EQ(info.state, LUNGSTREAM_STATE_FOLLOWING);
  EXPECT_EQ(info.depicts_time_ns, static_cast<std::int64_t>(info.seq) * 16'666'667);
  EXPECT_GT(info.published_time_ns, 0);
  const std::vector<float> held(info.positions_mm, info.positions_mm + 3 * info.vertex_count);
  run_frames(p, 10);
  ASSERT_TRUE(eventually([&] { return calls >= 15; }));
  EXPECT_TRUE(std::equal(held.begin(), held.end(), info.positions_mm));  // unchanged under the app

  // The newest frame, once it is the last one published.
  lungstream_frame* newer = nullptr;
  lungstream_frame_info newer_info{};
  newer_info.struct_size = sizeof newer_info;
  ASSERT_TRUE(eventually([&] {
    lungstream_frame_release(newer);
    newer = nullptr;
    return lungstream_client_acquire_latest(client, info.generation, info.seq, &newer,
                                            &newer_info) == LUNGSTREAM_OK &&
           newer_info.seq + 1 == p.seq();
  }));
  EXPECT_GT(newer_info.seq, info.seq);
  EXPECT_GT(newer_info.depicts_time_ns, info.depicts_time_ns);
  // Asking with the frame one holds: nothing new, since nothing was published.
  lungstream_frame* same = nullptr;
  EXPECT_EQ(lungstream_client_acquire_latest(client, newer_info.generation, newer_info.seq, &same,
                                             nullptr),
            LUNGSTREAM_ERROR_NO_DATA);
  EXPECT_EQ(same, nullptr);
  EXPECT_STREQ(lungstream_last_error(), "no frame newer than the one held");

  // The frame's stream: its topology matches its positions.
  lungstream_stream* stream = nullptr;
  ASSERT_EQ(lungstream_frame_acquire_stream(newer, &stream), LUNGSTREAM_OK);
  lungstream_stream_info si{};
  si.struct_size = sizeof si;
  ASSERT_EQ(lungstream_stream_get_info(stream, &si), LUNGSTREAM_OK);
  EXPECT_STREQ(si.stream_id, "lung");
  EXPECT_EQ(si.vertex_count, Publisher::kVertices);
  EXPECT_EQ(si.generation, 1u);
  EXPECT_EQ(std::strlen(si.server_id), 32u);
  ASSERT_EQ(si.fiducial_count, 1u);
  const std::uint32_t* indices = nullptr;
  std::size_t index_count = 0;
  ASSERT_EQ(lungstream_stream_topology(stream, &indices, &index_count), LUNGSTREAM_OK);
  EXPECT_EQ(index_count, p.indices().size());
  EXPECT_EQ(canonical({indices, indices + index_count}), canonical(p.indices()));
  lungstream_fiducial f{};
  f.struct_size = sizeof f;
  ASSERT_EQ(lungstream_stream_fiducial(stream, 0, &f), LUNGSTREAM_OK);
  EXPECT_STREQ(f.name, "apex_left");
  EXPECT_EQ(lungstream_stream_fiducial(stream, 1, &f), LUNGSTREAM_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::strstr(lungstream_last_error(), "fiducial"), nullptr);
  lungstream_stream_release(stream);

  lungstream_frame_release(newer);
  lungstream_frame_release(frame);
  lungstream_stats stats{};
  stats.struct_size = sizeof stats;
  EXPECT_EQ(lungstream_client_stats(client, &stats), LUNGSTREAM_OK);
  EXPECT_GE(stats.frames_verified, 15u);
  lungstream_connection_state state = LUNGSTREAM_STATE_WAITING;
  EXPECT_EQ(lungstream_client_state(client, &state), LUNGSTREAM_OK);
  lungstream_client_destroy(client);
}

// Every frame's positions as the frame callback saw them, by seq.
struct SeenFrames {
  std::mutex mutex;
  std::map<std::uint64_t, std::pair<std::int64_t, std::vector<float>>> by_seq;  // depicts, positions
  static void add(const lungstream_frame_info* info, void* user) {
    auto* seen = static_cast<SeenFrames*>(user);
    const std::lock_guard lock(seen->mutex);
    seen->by_seq[info->seq] = {info->depicts_time_ns,
                               std::vector<float>(info->positions_mm, info->positions_mm + 3 * info->vertex_count)};
  }
};

// lungstream_client_sample over DDS: halfway between two received frames at
// a fixed 40 ms delay it writes their mean, in the stream's frame and, with
// a registration, in the world in OpenXR's metres; the result says what it
// did; a bad target is refused with nothing written.
TEST_F(CApi, SamplesTheStreamAtADisplayTimeIntoTheCallersBuffer) {
  Publisher p(220, "lung");
  lungstream_client* client = create_client(220, 40);
  ASSERT_NE(client, nullptr);
  SeenFrames seen;
  ASSERT_EQ(lungstream_client_set_frame_callback(client, &SeenFrames::add, &seen), LUNGSTREAM_OK);
  run_frames(p, 12);
  ASSERT_TRUE(eventually([&] {
    const std::lock_guard lock(seen.mutex);
    return seen.by_seq.size() >= 10;
  }));
  ASSERT_EQ(lungstream_client_set_frame_callback(client, nullptr, nullptr), LUNGSTREAM_OK);
  // Two frames well inside the history; no time responder, so the clock
  // offset is 0 and a display time maps to itself.
  const auto& [depicts_a, a] = seen.by_seq.at(seen.by_seq.rbegin()->first - 3);
  const auto& [depicts_b, b] = seen.by_seq.at(seen.by_seq.rbegin()->first - 2);
  const std::int64_t display_ns = (depicts_a + depicts_b) / 2 + 40'000'000;

  std::vector<float> out(a.size(), -1.0f);
  lungstream_sample_target target;
  lungstream_sample_target_init(&target);
  target.positions = out.data();
  target.position_capacity = out.size();
  lungstream_sample_result r{};
  r.struct_size = sizeof r;
  ASSERT_EQ(lungstream_client_sample(client, display_ns, &target, &r), LUNGSTREAM_OK) << lungstream_last_error();
  EXPECT_EQ(r.mode, LUNGSTREAM_SAMPLE_INTERPOLATED);
  EXPECT_NEAR(r.fraction, 0.5, 1e-6);
  EXPECT_EQ(r.delay_ns, 40'000'000);
  EXPECT_EQ(r.vertex_count, Publisher::kVertices);
  EXPECT_EQ(r.seq_after, r.seq_before + 1);
  for (std::size_t k = 0; k < out.size(); ++k) ASSERT_NEAR(out[k], 0.5f * (a[k] + b[k]), 1e-3f) << k;

  // Registered: turned 90 degrees about superior and moved 100 mm along x,
  // the world is (100 - y, x, z) mm; OpenXR writes it in metres (the
  // registration's world is right-handed already: only the unit changes).
  const lungstream_rigid_transform turn{{0, -1, 0, 1, 0, 0, 0, 0, 1}, {100, 0, 0}, 1};
  target.model_to_world = &turn;
  target.convention = LUNGSTREAM_CONVENTION_OPENXR;
  ASSERT_EQ(lungstream_client_sample(client, display_ns, &target, &r), LUNGSTREAM_OK) << lungstream_last_error();
  for (std::size_t v = 0; v < Publisher::kVertices; ++v) {
    const float x = 0.5f * (a[3 * v] + b[3 * v]), y = 0.5f * (a[3 * v + 1] + b[3 * v + 1]),
                z = 0.5f * (a[3 * v + 2] + b[3 * v + 2]);
    ASSERT_NEAR(out[3 * v + 0], (100 - y) / 1000, 1e-6f) << v;
    ASSERT_NEAR(out[3 * v + 1], x / 1000, 1e-6f) << v;
    ASSERT_NEAR(out[3 * v + 2], z / 1000, 1e-6f) << v;
  }

  // Refused, nothing written: a mirror, a buffer too small, an unknown convention.
  const std::vector<float> before = out;
  const lungstream_rigid_transform mirror{{1, 0, 0, 0, 1, 0, 0, 0, -1}, {0, 0, 0}, 1};
  target.model_to_world = &mirror;
  EXPECT_EQ(lungstream_client_sample(client, display_ns, &target, &r), LUNGSTREAM_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::strstr(lungstream_last_error(), "not proper"), nullptr) << lungstream_last_error();
  target.model_to_world = nullptr;
  target.position_capacity = out.size() - 1;
  EXPECT_EQ(lungstream_client_sample(client, display_ns, &target, &r), LUNGSTREAM_ERROR_INVALID_ARGUMENT);
  target.position_capacity = out.size();
  target.convention = 7;
  EXPECT_EQ(lungstream_client_sample(client, display_ns, &target, &r), LUNGSTREAM_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(out, before);

  lungstream_presentation_stats stats{};
  stats.struct_size = sizeof stats;
  ASSERT_EQ(lungstream_client_presentation(client, &stats), LUNGSTREAM_OK);
  EXPECT_EQ(stats.samples, 2u);
  EXPECT_EQ(stats.interpolated, 2u);
  EXPECT_EQ(stats.refused_samples, 2u);  // the unknown convention never reaches the presenter
  EXPECT_DOUBLE_EQ(stats.delay_ms, 40.0);
  lungstream_client_destroy(client);
}

// A second writer claiming the stream id shows in the C structs too: frames
// and a state event marked contested, and the followed server kept.
TEST_F(CApi, AnImpostorMarksFramesAndEventsContested) {
  Publisher server(83, "lung", 100);
  lungstream_client* client = create_client(83);
  ASSERT_NE(client, nullptr);
  std::atomic<int> contested_events{0};
  ASSERT_EQ(lungstream_client_set_state_callback(
                client,
                [](const lungstream_state_event* e, void* user) {
                  if (e->contested != 0) ++*static_cast<std::atomic<int>*>(user);
                },
                &contested_events),
            LUNGSTREAM_OK);
  run_frames(server, 10);
  Publisher impostor(83, "lung", 200);
  lungstream_frame_info info{};
  info.struct_size = sizeof info;
  ASSERT_TRUE(eventually([&] {
    server.step();
    impostor.step();
    std::this_thread::sleep_for(5ms);
    lungstream_frame* frame = nullptr;
    const bool got = lungstream_client_acquire_latest(client, 0, 0, &frame, &info) == LUNGSTREAM_OK;
    lungstream_frame_release(frame);
    return got && info.contested != 0;
  })) << "no frame marked contested";
  EXPECT_EQ(info.generation, 1u);  // still the first server's stream
  EXPECT_GE(contested_events.load(), 1);
  lungstream_stats stats{};
  stats.struct_size = sizeof stats;
  ASSERT_EQ(lungstream_client_stats(client, &stats), LUNGSTREAM_OK);
  EXPECT_GE(stats.rival_stream_infos, 1u);
  lungstream_client_destroy(client);
}

TEST_F(CApi, DiscoversStreamsWithTheirFiducials) {
  Publisher a(209, "left"), b(209, "right");
  lungstream_discovery_options o;
  lungstream_discovery_options_init(&o);
  o.domain = 209;
  o.wait_ms = 3000;
  lungstream_stream_list* list = nullptr;
  ASSERT_EQ(lungstream_discover(&o, &list), LUNGSTREAM_OK) << lungstream_last_error();
  ASSERT_EQ(lungstream_stream_list_count(list), 2u);
  std::vector<std::string> ids;
  for (std::size_t i = 0; i < 2; ++i) {
    lungstream_stream_info info{};
    info.struct_size = sizeof info;
    ASSERT_EQ(lungstream_stream_list_get(list, i, &info), LUNGSTREAM_OK);
    ids.emplace_back(info.stream_id);
    EXPECT_EQ(info.vertex_count, Publisher::kVertices);
    EXPECT_EQ(info.generation, 0u);
    ASSERT_EQ(info.fiducial_count, 1u);
    lungstream_fiducial f{};
    f.struct_size = sizeof f;
    ASSERT_EQ(lungstream_stream_list_fiducial(list, i, 0, &f), LUNGSTREAM_OK);
    EXPECT_EQ(f.position_mm[0], 80.0);
  }
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<std::string>{"left", "right"}));
  lungstream_stream_info past{};
  past.struct_size = sizeof past;
  EXPECT_EQ(lungstream_stream_list_get(list, 2, &past), LUNGSTREAM_ERROR_INVALID_ARGUMENT);
  lungstream_stream_list_free(list);
}

TEST_F(CApi, EveryFailingCallSaysWhyWithACodeAndAMessage) {
  lungstream_client* client = nullptr;
  EXPECT_EQ(lungstream_client_create(nullptr, nullptr), LUNGSTREAM_ERROR_INVALID_ARGUMENT);
  EXPECT_STREQ(lungstream_last_error(), "out is NULL");
  lungstream_client_options o{};  // struct_size never set
  EXPECT_EQ(lungstream_client_create(&o, &client), LUNGSTREAM_ERROR_STRUCT_SIZE);
  EXPECT_NE(std::strstr(lungstream_last_error(), "struct_size"), nullptr);
  EXPECT_EQ(client, nullptr);
  lungstream_client_options_init(&o);
  o.max_vertices = 1u << 30;
  EXPECT_EQ(lungstream_client_create(&o, &client), LUNGSTREAM_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::strstr(lungstream_last_error(), "max_vertices"), nullptr);
  lungstream_client_options_init(&o);
  o.max_triangles = 1u << 30;
  EXPECT_EQ(lungstream_client_create(&o, &client), LUNGSTREAM_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::strstr(lungstream_last_error(), "max_triangles"), nullptr);
  lungstream_client_options_init(&o);
  o.frame_delivery = 7;
  EXPECT_EQ(lungstream_client_create(&o, &client), LUNGSTREAM_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::strstr(lungstream_last_error(), "frame_delivery"), nullptr);
  lungstream_client_options_init(&o);
  o.frame_history = 129;
  EXPECT_EQ(lungstream_client_create(&o, &client), LUNGSTREAM_ERROR_INVALID_ARGUMENT);
  EXPECT_STREQ(lungstream_last_error(), "frame_history must be in [1, 128]");
  lungstream_client_options_init(&o);
  o.domain = 210;
  o.dds_config = "<CycloneDDS><Domain><Oops/></Domain></CycloneDDS>";
  EXPECT_EQ(lungstream_client_create(&o, &client), LUNGSTREAM_ERROR_IO);
  EXPECT_NE(std::strstr(lungstream_last_error(), "Oops"), nullptr) << lungstream_last_error();
  lungstream_stats stats{};
  stats.struct_size = sizeof stats;
  EXPECT_EQ(lungstream_client_stats(nullptr, &stats), LUNGSTREAM_ERROR_INVALID_ARGUMENT);
  EXPECT_STREQ(lungstream_last_error(), "client is NULL");
  int not_a_level = 9;
  lungstream_log_level level{};
  std::memcpy(&level, &not_a_level, sizeof level);  // what a careless C caller can pass
  EXPECT_EQ(lungstream_set_log_callback(nullptr, nullptr, level), LUNGSTREAM_ERROR_INVALID_ARGUMENT);
  EXPECT_STREQ(lungstream_result_name(LUNGSTREAM_ERROR_IO), "LUNGSTREAM_ERROR_IO");
  lungstream_result not_a_result{};
  std::memcpy(&not_a_result, &not_a_level, sizeof not_a_result);
  EXPECT_STREQ(lungstream_result_name(not_a_result), "LUNGSTREAM_ERROR_UNKNOWN");
  EXPECT_EQ(lungstream_version(), static_cast<std::uint32_t>(LUNGSTREAM_SDK_VERSION));
}

}  // namespace
}  // namespace lungstream::sdk
