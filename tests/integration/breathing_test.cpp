// Live breathing end to end: a trace the test writes drives lungstream-server
// (--breathing replay:FILE, or --breathing dds fed by lungstream-breath
// publish), and lungstream-client --trace-csv shows what each verified frame
// depicts and what its decoded mesh encloses. Real processes, real Cyclone
// DDS on the loopback profile, a domain per test (141-149).
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <thread>

#include "lungstream/proto/dds.h"
#include "loopback_test.h"
#include "process.h"

namespace lungstream {
namespace {

using namespace std::chrono_literals;
using testing::Process;
using Json = nlohmann::json;

constexpr double kFrc = 2400.0;
// 500 ml at 15 breaths a minute above end-expiration (0), and its flow.
double volume_ml(double t) { return 250.0 * (1.0 - std::cos(2 * std::numbers::pi * t / 4.0)); }
double flow_ml_s(double t) {
  return 250.0 * 2 * std::numbers::pi / 4.0 * std::sin(2 * std::numbers::pi * t / 4.0);
}

struct TraceRow {
  std::uint64_t seq = 0;
  double depicts_s = 0, volume_ml = 0, mesh_ml = 0;
  int phase = -1;
};

std::vector<TraceRow> read_trace(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "seq,depicts_time_s,volume_ml,phase,mesh_volume_ml");
  std::vector<TraceRow> rows;
  while (std::getline(in, line)) {
    TraceRow r;
    char c = 0;
    std::istringstream s(line);
    s >> r.seq >> c >> r.depicts_s >> c >> r.volume_ml >> c >> r.phase >> c >> r.mesh_ml;
    if (s) rows.push_back(r);
  }
  return rows;
}

// The shift of the trace's clock against the frames' that fits them best
// (10 ms steps over one breath, then 1 ms), and the RMS difference there,
// over the rows that depict from_s (server clock) on.
std::pair<double, double> fit_to_trace(const std::vector<TraceRow>& rows, double from_s) {
  auto rms = [&](double shift) {
    double sum = 0;
    int n = 0;
    for (const TraceRow& r : rows) {
      if (r.depicts_s < from_s) continue;
      const double d = r.volume_ml - kFrc - volume_ml(r.depicts_s - from_s + shift);
      sum += d * d;
      ++n;
    }
    return n == 0 ? std::numeric_limits<double>::infinity() : std::sqrt(sum / n);
  };
  double best = 0;
  for (double s = 0; s < 4.0; s += 0.01)
    if (rms(s) < rms(best)) best = s;
  const double coarse = best;
  for (double s = coarse - 0.01; s <= coarse + 0.01; s += 0.001)
    if (rms(s) < rms(best)) best = s;
  return {best, rms(best)};
}

class Breathing : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto test = testing::start_loopback_test(
        LUNGSTREAM_LOOPBACK_PROFILE, LUNGSTREAM_TEST_OUT,
        {{"AReplayedVolumeTraceIsWhatTheMeshEncloses", 141},
         {"AReplayedFlowTraceIsIntegratedToTheVolume", 142},
         {"TheGatewayDrivesTheServerOverDds", 143},
         {"HostileSamplesAreCountedAndADropoutHandsOverSmoothly", 144},
         {"ALoopedReplayIsPredictedRefittedAndRepublished", 145}});
    ASSERT_TRUE(test);
    out_ = test->out;
    domain_ = test->domain;
  }

  std::string path(const std::string& name) const { return (out_ / name).string(); }

  std::string write_trace(const std::string& column, double (*signal)(double), double seconds) {
    const std::string file = path(column + ".csv");
    std::ofstream out(file);
    out << "time_s," << column << "\n";
    for (int i = 0; i < seconds * 100; ++i) out << i / 100.0 << "," << signal(i / 100.0) << "\n";
    return file;
  }

  Process server(const std::string& breathing, double seconds,
                 std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {LUNGSTREAM_SERVER_BIN, "--domain", std::to_string(domain_),
                                     "--stream-id", "lung", "--mesh", "builtin:20000",
                                     "--breathing", breathing, "--duration-s",
                                     std::to_string(seconds), "--stats-json", path("server.json")};
    args.insert(args.end(), extra.begin(), extra.end());
    return Process::spawn(args, path("server.log"));
  }

  Process client(double seconds) {
    return Process::spawn({LUNGSTREAM_CLIENT_BIN, "--domain", std::to_string(domain_),
                           "--stream-id", "lung", "--duration-s", std::to_string(seconds),
                           "--trace-csv", path("trace.csv"), "--stats-json", path("client.json")},
                          path("client.log"));
  }

  Json json(const std::string& name) const {
    const std::string text = testing::read_file(path(name + ".json"));
    EXPECT_FALSE(text.empty()) << "no " << path(name + ".json");
    return text.empty() ? Json::object() : Json::parse(text);
  }

  static void expect_exit_ok(Process& p) {
    EXPECT_EQ(p.wait(120s), std::optional<int>(0)) << testing::read_file(p.log_path());
  }

  // Every verified frame's mesh encloses the volume it says (0.1%), and from
  // 8 s on (the tracker follows from the first end-expiration, at 4 s, and
  // the start-up model's difference fades out in a few seconds) that volume is
  // FRC plus the trace's above end-expiration, within `tolerance_ml` RMS.
  static void expect_follows_trace(const std::vector<TraceRow>& rows, double tolerance_ml) {
    ASSERT_GT(rows.size(), 300u);
    for (const TraceRow& r : rows)
      ASSERT_NEAR(r.mesh_ml, r.volume_ml, 0.001 * r.volume_ml) << "seq " << r.seq;
    const auto [shift, rms] = fit_to_trace(rows, rows.front().depicts_s + 8.0);
    EXPECT_LT(rms, tolerance_ml) << "shift " << shift;
    for (std::size_t i = 1; i < rows.size(); ++i)
      EXPECT_GE(rows[i].depicts_s, rows[i - 1].depicts_s) << "seq " << rows[i].seq;
  }

  static void expect_breathing_stats(const Json& b, const std::string& source) {
    EXPECT_EQ(b["source"], source) << b.dump();
    EXPECT_GE(b["breaths_detected"].get<int>(), 2) << b.dump();
    EXPECT_NEAR(b["tidal_ml_last"].get<double>(), 500.0, 15.0) << b.dump();
    EXPECT_NEAR(b["rate_bpm_last"].get<double>(), 15.0, 0.45) << b.dump();
    EXPECT_EQ(b["samples_rejected"], 0) << b.dump();
    EXPECT_GT(b["sample_to_publish_ms"]["p50"].get<double>(), 0.0) << b.dump();
  }

  // A trace of `column` replayed by the server, through the client's trace.
  void replay(const std::string& column, double (*signal)(double), double tolerance_ml) {
    const std::string trace = write_trace(column, signal, 30);
    Process s = server("replay:" + trace, 20);
    Process c = client(18);
    expect_exit_ok(c);
    expect_exit_ok(s);
    expect_follows_trace(read_trace(path("trace.csv")), tolerance_ml);
    expect_breathing_stats(json("server")["breathing"], "replay");
  }

  std::filesystem::path out_;
  std::uint32_t domain_ = 0;
};

TEST_F(Breathing, AReplayedVolumeTraceIsWhatTheMeshEncloses) {
  replay("volume_ml", volume_ml, 1.0);
}

// Integrating 100 Hz samples of the flow, with the tracker's leak term.
TEST_F(Breathing, AReplayedFlowTraceIsIntegratedToTheVolume) {
  replay("flow_ml_s", flow_ml_s, 10.0);
}

// Three breaths looped for 26 s with the lung shown 40 ms ahead: the tracker
// sees more breaths than the file holds, the predictions are checked against
// the samples that arrive, the PV shape is refitted from the breaths, and the
// clients get the estimates in a republished StreamInfo.
TEST_F(Breathing, ALoopedReplayIsPredictedRefittedAndRepublished) {
  const std::string trace = write_trace("volume_ml", volume_ml, 12);
  Process s = server("replay:" + trace, 26, {"--replay-loop", "--predict-ms", "40"});
  Process c = client(24);
  expect_exit_ok(c);
  expect_exit_ok(s);
  const Json b = json("server")["breathing"];
  expect_breathing_stats(b, "replay");
  EXPECT_GE(b["breaths_detected"].get<int>(), 4) << "more than the file's three: " << b.dump();
  EXPECT_GT(b["samples_received"].get<int>(), 2000) << b.dump();
  // Linear extrapolation of a 500 ml, 4 s sine 40 ms ahead: about a ml, more
  // across the baseline resets at end-expiration.
  EXPECT_GT(b["prediction_error_ml"]["p50"].get<double>(), 0.0) << b.dump();
  EXPECT_LT(b["prediction_error_ml"]["p50"].get<double>(), 5.0) << b.dump();
  EXPECT_LT(b["prediction_error_ml"]["p99"].get<double>(), 30.0) << b.dump();
  EXPECT_GE(b["pv_fit"]["fits"].get<int>(), 1) << b.dump();
  EXPECT_EQ(b["pv_fit"]["weights"].size(), 1u) << b.dump();
  // A sine exhales unlike a passive lung: the PV model fits it to about 10% of TV.
  EXPECT_LT(b["pv_fit"]["rms_ml"].get<double>(), 100.0) << b.dump();
  EXPECT_NE(testing::read_file(path("client.log")).find("republished its description"),
            std::string::npos);
  expect_follows_trace(read_trace(path("trace.csv")), 3.0);
}

TEST_F(Breathing, TheGatewayDrivesTheServerOverDds) {
  const std::string trace = write_trace("volume_ml", volume_ml, 30);
  Process s = server("dds", 26);
  Process c = client(24);
  // The gateway waits for nothing: started once the server is up, it plays
  // in real time as a sensor would.
  for (int i = 0; i < 600 && testing::read_file(path("server.log")).find("streaming") ==
                                 std::string::npos;
       ++i)
    std::this_thread::sleep_for(50ms);
  const double gateway_start_s =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  Process g = Process::spawn({LUNGSTREAM_BREATH_BIN, "publish", trace, "--stream-id", "lung",
                              "--domain", std::to_string(domain_)},
                             path("gateway.log"));
  expect_exit_ok(c);
  expect_exit_ok(s);
  g.signal(SIGTERM);
  expect_exit_ok(g);
  std::vector<TraceRow> rows = read_trace(path("trace.csv"));
  const Json b = json("server")["breathing"];
  expect_breathing_stats(b, "dds");
  EXPECT_GT(b["samples_received"].get<int>(), 1000) << b.dump();
  ASSERT_GT(rows.size(), 300u);
  for (const TraceRow& r : rows) ASSERT_NEAR(r.mesh_ml, r.volume_ml, 0.001 * r.volume_ml);
  // From 8 s after the gateway's start (as for a replay); batches of 20 ms,
  // so a frame shows the newest sample of the newest batch.
  const auto [shift, rms] = fit_to_trace(rows, gateway_start_s + 8.0);
  EXPECT_LT(rms, 3.0) << "shift " << shift;
}

// A hostile or broken sensor, played from this process: NaN, duplicates and
// times going backwards in every message, a flood of 20 full messages in
// one burst, then a second and a half of silence.
TEST_F(Breathing, HostileSamplesAreCountedAndADropoutHandsOverSmoothly) {
  Process s = server("dds", 26);
  Process c = client(24);
  auto participant = dds::Participant::create({domain_, {}, {}}).value();
  auto writer = dds::Writer::create(participant, proto::kBreathTopic).value();
  std::uint64_t seq = 0;
  auto send = [&](const std::vector<std::pair<double, double>>& samples) {
    v1::BreathSamples m;
    m.set_stream_id("lung");
    m.set_protocol_version(proto::kProtocolVersion);
    m.set_sensor_id("hostile");
    for (const auto& [t, v] : samples) {
      v1::BreathSample* b = m.add_samples();
      b->set_sensor_time_s(t);
      b->set_volume_ml(v);
    }
    const std::string bytes = m.SerializeAsString();
    ASSERT_TRUE(writer.write("lung", ++seq,
                             {reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()}));
  };
  for (int i = 0; i < 600 && testing::read_file(path("server.log")).find("streaming") ==
                                 std::string::npos;
       ++i)
    std::this_thread::sleep_for(50ms);
  const auto start = std::chrono::steady_clock::now();
  const double start_s =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int hostile_messages = 0;
  bool flooded = false;
  double t = 0;  // the sensor's clock: 100 Hz, ten samples a message
  for (; t < 19.0; t += 0.1) {
    if (t >= 10.0 && t < 11.5) continue;  // the dropout
    std::this_thread::sleep_until(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                              std::chrono::duration<double>(t)));
    std::vector<std::pair<double, double>> batch;
    for (int k = 0; k < 10; ++k) batch.emplace_back(t + k * 0.01, volume_ml(t + k * 0.01));
    if (t > 5.0 && t < 6.0) {  // ten messages each with one of every bad kind
      batch.emplace_back(t + 0.091, nan);
      batch.emplace_back(t + 0.09, volume_ml(t + 0.09));  // duplicate of the last good one
      batch.emplace_back(t + 0.05, volume_ml(t + 0.05));  // backwards
      ++hostile_messages;
    }
    send(batch);
    if (t > 8.0 && !flooded) {  // 20480 samples 10 ns apart, all valid
      flooded = true;
      for (int m = 0; m < 20; ++m) {
        std::vector<std::pair<double, double>> flood;
        for (int k = 0; k < 1024; ++k) {
          const double ft = t + 0.095 + (m * 1024 + k) * 1e-8;
          flood.emplace_back(ft, volume_ml(ft));
        }
        send(flood);
      }
    }
  }
  expect_exit_ok(c);
  expect_exit_ok(s);
  const Json server_stats = json("server");
  const Json b = server_stats["breathing"];
  EXPECT_GE(hostile_messages, 9);
  // Best effort over loopback: nearly every hostile message arrives.
  EXPECT_GE(b["rejected"]["not_finite"].get<int>(), hostile_messages - 2) << b.dump();
  EXPECT_GE(b["rejected"]["duplicate"].get<int>(), hostile_messages - 2) << b.dump();
  EXPECT_GE(b["rejected"]["backwards"].get<int>(), hostile_messages - 2) << b.dump();
  EXPECT_GT(b["queue_dropped"].get<int>(), 0) << b.dump();
  EXPECT_GE(b["dropouts"].get<int>(), 1) << b.dump();
  EXPECT_GE(b["resumed"].get<int>(), 2) << b.dump();
  // The stream kept its slots: a flood costs the frame loop one drain.
  EXPECT_LT(server_stats["frames_skipped"].get<double>(),
            0.05 * server_stats["frames_published"].get<double>())
      << server_stats.dump();
  // The hand-overs (silence from 10 s, detected 0.5 s later; samples back at
  // 11.5 s, followed from the end-expiration at 12 s) change the volume by no more than a frame's normal change: the
  // signal's (a 500 ml sine of 4 s at 60 Hz: 6.5 ml) or the model's own,
  // measured in the middle of the silence.
  const std::vector<TraceRow> rows = read_trace(path("trace.csv"));
  ASSERT_GT(rows.size(), 600u);
  auto max_step = [&](double from_s, double to_s) {
    double worst = 0;
    for (std::size_t i = 1; i < rows.size(); ++i)
      if (rows[i].seq == rows[i - 1].seq + 1 && rows[i].depicts_s >= start_s + from_s &&
          rows[i].depicts_s < start_s + to_s)
        worst = std::max(worst, std::abs(rows[i].volume_ml - rows[i - 1].volume_ml));
    return worst;
  };
  const double signal_step = max_step(8.0, 9.9), model_step = max_step(10.8, 11.9);
  EXPECT_GT(signal_step, 5.0);
  EXPECT_GT(model_step, 0.0);
  const double normal = std::max(signal_step, model_step);
  EXPECT_LE(max_step(9.9, 10.8), 1.1 * normal);
  EXPECT_LE(max_step(11.9, 18.0), 1.1 * normal);
}

}  // namespace
}  // namespace lungstream
