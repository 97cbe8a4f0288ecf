// Headsets in step: lungstream-client's display loop (--present-hz) against
// a real server over loopback DDS. Three clients whose clocks run off the
// system clock show one 60 Hz stream at 90, 72 and 60 Hz: at equal true
// instants they show the same stream time, which is the true display time
// minus the common playout delay. A 30 Hz stream shown at 90 Hz moves
// smoothly: the volume shown follows the server's breathing model between
// frames, never stepping, monotone within each inhalation and exhalation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "lungstream/pv/pv.h"
#include "process.h"

namespace lungstream {
namespace {

using namespace std::chrono_literals;
using testing::Process;
constexpr double kNsPerMs = 1e6;

std::filesystem::path out_dir(const std::string& name) {
  const auto dir = std::filesystem::path(LUNGSTREAM_TEST_OUT) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A CSV file's rows after its header (checked), split at commas.
std::vector<std::vector<std::string>> read_csv(const std::string& path, const std::string& header) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, header) << path;
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::vector<std::string>& row = rows.emplace_back();
    for (std::string field; std::getline(fields, field, ',');) row.push_back(field);
  }
  return rows;
}

// One row of --present-trace.
struct Shown {
  std::int64_t display_ns = 0;  // client clock
  std::int64_t depicts_ns = 0;  // server clock
  double volume_ml = 0;
  std::string mode;
};

std::vector<Shown> read_present_trace(const std::string& path) {
  std::vector<Shown> rows;
  for (const auto& f : read_csv(path, "display_time_ns,depicts_time_ns,volume_ml,mode,frames_behind"))
    rows.push_back({std::stoll(f.at(0)), std::stoll(f.at(1)), std::stod(f.at(2)), f.at(3)});
  return rows;
}

// One row of --trace-csv: a frame as the server sent it.
struct Sent {
  std::int64_t depicts_ns = 0;
  double volume_ml = 0;
  int phase = -1;
};

std::vector<Sent> read_frame_trace(const std::string& path) {
  std::vector<Sent> rows;
  for (const auto& f : read_csv(path, "seq,depicts_time_s,volume_ml,phase,mesh_volume_ml"))
    rows.push_back({std::llround(std::stod(f.at(1)) * 1e9), std::stod(f.at(2)), std::stoi(f.at(3))});
  return rows;
}

double percentile(std::vector<double> v, std::size_t percent) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, v.size() * percent / 100)];
}
double p99(std::vector<double> v) { return percentile(std::move(v), 99); }

// The rows whose true display instant lies in [from_ns, to_ns).
std::vector<Shown> between(const std::vector<Shown>& rows, std::int64_t offset_ns, std::int64_t from_ns,
                           std::int64_t to_ns) {
  std::vector<Shown> out;
  for (const Shown& r : rows)
    if (r.display_ns - offset_ns >= from_ns && r.display_ns - offset_ns < to_ns) out.push_back(r);
  return out;
}

// The stream time `rows` showed at true instant t, linear between the rows
// around it (each is a display instant; in between the display would show
// time running at the same rate).
std::optional<double> shown_at(const std::vector<Shown>& rows, std::int64_t offset_ns, double t) {
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const double t0 = double(rows[k - 1].display_ns - offset_ns), t1 = double(rows[k].display_ns - offset_ns);
    if (t0 <= t && t <= t1)
      return double(rows[k - 1].depicts_ns) +
             (t - t0) / (t1 - t0) * double(rows[k].depicts_ns - rows[k - 1].depicts_ns);
  }
  return std::nullopt;
}

struct Headset {
  double hz;
  int clock_offset_ms;
};

TEST(Presentation, BadDisplayOptionsAreOneLineErrors) {
  const auto dir = out_dir("PresentationBadOptions");
  const std::string log = (dir / "out.log").string();
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--present-hz", "-1"}, {"--present-hz", "90", "--display-latency-ms", "-3"},
        {"--present-trace", (dir / "t.csv").string()}, {"--target-delay-ms", "-5"}}) {
    std::vector<std::string> argv = {LUNGSTREAM_CLIENT_BIN, "--duration-s", "1"};
    argv.insert(argv.end(), args.begin(), args.end());
    Process p = Process::spawn(argv, log);
    EXPECT_EQ(p.wait(30s), std::optional<int>(2)) << args.front();
    EXPECT_NE(testing::read_file(log).find("lungstream-client: error: --"), std::string::npos) << args.front();
  }
}

TEST(Presentation, HeadsetsWithOffClocksShowTheSameStreamTime) {
  setenv("CYCLONEDDS_URI", (std::string("file://") + LUNGSTREAM_LOOPBACK_PROFILE).c_str(), 1);
  const auto dir = out_dir("PresentationAgreement");
  constexpr int kDelayMs = 100;  // room for a loaded 2-core CI machine
  const std::vector<Headset> headsets = {{90, -120}, {72, 0}, {60, 37}};
  Process server = Process::spawn({LUNGSTREAM_SERVER_BIN, "--mesh", "builtin:4000", "--domain", "175",
                                   "--stream-id", "agree", "--rate-hz", "60"},
                                  (dir / "server.log").string());
  std::vector<Process> clients;
  for (std::size_t i = 0; i < headsets.size(); ++i)
    clients.push_back(Process::spawn(
        {LUNGSTREAM_CLIENT_BIN, "--domain", "175", "--stream-id", "agree", "--duration-s", "7",
         "--present-hz", std::to_string(headsets[i].hz), "--target-delay-ms", std::to_string(kDelayMs),
         "--clock-offset-ms", std::to_string(headsets[i].clock_offset_ms), "--present-trace",
         (dir / ("shown-" + std::to_string(i) + ".csv")).string()},
        (dir / ("client-" + std::to_string(i) + ".log")).string()));
  for (Process& c : clients) EXPECT_EQ(c.wait(60s), std::optional<int>(0)) << testing::read_file(c.log_path());
  server.signal(SIGTERM);
  EXPECT_EQ(server.wait(30s), std::optional<int>(0));

  std::vector<std::vector<Shown>> rows;
  for (std::size_t i = 0; i < headsets.size(); ++i)
    rows.push_back(read_present_trace((dir / ("shown-" + std::to_string(i) + ".csv")).string()));
  for (const auto& r : rows) ASSERT_GT(r.size(), 60u);
  // The last 3 s that all three displayed (the clock estimates settle first).
  std::int64_t end_ns = std::numeric_limits<std::int64_t>::max();
  for (std::size_t i = 0; i < rows.size(); ++i)
    end_ns = std::min(end_ns, rows[i].back().display_ns - std::int64_t{headsets[i].clock_offset_ms} * 1'000'000);
  const std::int64_t begin_ns = end_ns - 3'000'000'000;
  std::vector<double> vs_display, vs_others;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::int64_t offset_ns = std::int64_t{headsets[i].clock_offset_ms} * 1'000'000;
    const std::vector<Shown> mine = between(rows[i], offset_ns, begin_ns, end_ns);
    ASSERT_GT(mine.size(), std::size_t(headsets[i].hz * 2.5)) << "headset " << i;
    std::size_t interpolated = 0;
    for (const Shown& r : mine) {
      interpolated += r.mode == "interpolated";
      // The server's clock is the system clock here: the true display time.
      const double wanted = double(r.display_ns - offset_ns) - kDelayMs * kNsPerMs;
      vs_display.push_back(std::abs(double(r.depicts_ns) - wanted) / kNsPerMs);
      for (std::size_t j = 0; j < rows.size(); ++j) {
        if (j == i) continue;
        const std::int64_t other_offset_ns = std::int64_t{headsets[j].clock_offset_ms} * 1'000'000;
        const std::optional<double> other = shown_at(rows[j], other_offset_ns, double(r.display_ns - offset_ns));
        if (other) vs_others.push_back(std::abs(double(r.depicts_ns) - *other) / kNsPerMs);
      }
    }
    // The delay leaves every frame time to arrive on loopback.
    EXPECT_GE(double(interpolated), 0.95 * double(mine.size())) << "headset " << i;
  }
  ASSERT_GT(vs_others.size(), 300u);
  EXPECT_LE(p99(vs_display), 2.0) << "shown stream time minus (true display time - delay), ms";
  EXPECT_LE(p99(vs_others), 2.0) << "stream times shown at one true instant, between headsets, ms";
  // For lungstream-bench present --agreement-json.
  std::ofstream(dir / "spread.json") << nlohmann::json{{"between_headsets_p50_ms", percentile(vs_others, 50)},
                                                       {"between_headsets_p99_ms", p99(vs_others)},
                                                       {"vs_display_p50_ms", percentile(vs_display, 50)},
                                                       {"vs_display_p99_ms", p99(vs_display)}}
                                            .dump(2);
}

// The server's breathing model as the frames show it: the default patient's
// timeline, at an origin found from the frames themselves (the server starts
// its breath at a moment of its own).
struct ModelAtStreamTime {
  pv::BreathingTimeline timeline;
  std::int64_t origin_ns = 0;
  double volume_ml(std::int64_t stream_ns) const {
    return timeline.sample(double(stream_ns - origin_ns) / 1e9).volume_ml;
  }
};

ModelAtStreamTime fit_model(const std::vector<Sent>& frames) {
  ModelAtStreamTime m{pv::BreathingTimeline::create(pv::Patient{}).value(), 0};
  const double period_s = m.timeline.patient().pattern.period_s();
  const auto misfit = [&](std::int64_t origin_ns) {
    ModelAtStreamTime t{m.timeline, origin_ns};
    double sum = 0;
    for (const Sent& f : frames) sum += std::abs(t.volume_ml(f.depicts_ns) - f.volume_ml);
    return sum;
  };
  const std::int64_t first = frames.front().depicts_ns;
  std::int64_t best = first;
  double best_misfit = misfit(first);
  for (std::int64_t step_ns : {std::int64_t{1'000'000}, std::int64_t{1'000}}) {
    const std::int64_t from = step_ns == 1'000'000 ? first - std::llround(period_s * 1e9) : best - 1'000'000;
    const std::int64_t to = step_ns == 1'000'000 ? first : best + 1'000'000;
    for (std::int64_t o = from; o <= to; o += step_ns)
      if (const double e = misfit(o); e < best_misfit) best_misfit = e, best = o;
  }
  m.origin_ns = best;
  return m;
}

TEST(Presentation, ThirtyHertzShownAtNinetyFollowsTheModelWithoutSteps) {
  setenv("CYCLONEDDS_URI", (std::string("file://") + LUNGSTREAM_LOOPBACK_PROFILE).c_str(), 1);
  const auto dir = out_dir("PresentationSmooth");
  Process server = Process::spawn({LUNGSTREAM_SERVER_BIN, "--mesh", "builtin:4000", "--domain", "176",
                                   "--stream-id", "smooth", "--rate-hz", "30"},
                                  (dir / "server.log").string());
  const std::string shown_csv = (dir / "shown.csv").string(), frames_csv = (dir / "frames.csv").string();
  Process client = Process::spawn({LUNGSTREAM_CLIENT_BIN, "--domain", "176", "--stream-id", "smooth",
                                   "--duration-s", "7", "--present-hz", "90", "--present-trace", shown_csv,
                                   "--trace-csv", frames_csv, "--stats-json", (dir / "client.json").string()},
                                  (dir / "client.log").string());
  EXPECT_EQ(client.wait(60s), std::optional<int>(0)) << testing::read_file(client.log_path());
  server.signal(SIGTERM);
  EXPECT_EQ(server.wait(30s), std::optional<int>(0));

  const std::vector<Sent> frames = read_frame_trace(frames_csv);
  ASSERT_GT(frames.size(), 100u);
  const ModelAtStreamTime model = fit_model(frames);
  double largest_step_ml = 0, frame_misfit_ml = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    frame_misfit_ml = std::max(frame_misfit_ml, std::abs(model.volume_ml(frames[k].depicts_ns) - frames[k].volume_ml));
    if (k > 0) largest_step_ml = std::max(largest_step_ml, std::abs(frames[k].volume_ml - frames[k - 1].volume_ml));
  }
  ASSERT_LT(frame_misfit_ml, 0.01) << "the frames are not the default patient's model";

  // After the first second (the adaptive delay settles on the first frames).
  const std::vector<Shown> all = read_present_trace(shown_csv);
  ASSERT_GT(all.size(), 400u);
  const std::vector<Shown> rows(all.begin() + 90, all.end());
  // Which way the frames around t move: +1 inhaling, -1 exhaling (0
  // outside them). Within a run of one sign the volume shown must move
  // that way at every tick.
  const auto direction_at = [&](std::int64_t t) {
    const auto after = std::upper_bound(frames.begin(), frames.end(), t,
                                        [](std::int64_t x, const Sent& f) { return x < f.depicts_ns; });
    if (after == frames.begin() || after == frames.end()) return 0;
    const double change = after->volume_ml - (after - 1)->volume_ml;
    return change > 0 ? 1 : change < 0 ? -1 : 0;
  };
  std::size_t interpolated = 0, monotone_pairs = 0;
  double worst_error_ml = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (rows[k].mode != "interpolated") continue;
    ++interpolated;
    worst_error_ml = std::max(worst_error_ml, std::abs(rows[k].volume_ml - model.volume_ml(rows[k].depicts_ns)));
    if (k == 0 || rows[k - 1].mode != "interpolated") continue;
    const int direction = direction_at(rows[k].depicts_ns);
    if (direction == 0 || direction != direction_at(rows[k - 1].depicts_ns)) continue;
    ++monotone_pairs;
    const double rise = rows[k].volume_ml - rows[k - 1].volume_ml;
    const double model_rise = model.volume_ml(rows[k].depicts_ns) - model.volume_ml(rows[k - 1].depicts_ns);
    EXPECT_GE(rise * direction, -1e-6) << (direction > 0 ? "inhaling" : "exhaling") << ", row " << k;
    // No steps: where the model moves, the volume shown moves with it (a
    // held frame would repeat its volume).
    if (std::abs(model_rise) > 0.01) {
      EXPECT_GT(rise * model_rise, 0.0) << "row " << k;
    }
  }
  EXPECT_GE(double(interpolated), 0.95 * double(rows.size()));
  EXPECT_GT(monotone_pairs, rows.size() / 2);
  // Linear between frames 33 ms apart stays within a tenth of one frame's
  // change (holding a frame would miss by up to a whole one).
  EXPECT_LE(worst_error_ml, 0.1 * largest_step_ml) << "largest step " << largest_step_ml << " ml";
  const auto stats = nlohmann::json::parse(testing::read_file((dir / "client.json").string()));
  EXPECT_GT(stats["presentation"]["samples"].get<std::uint64_t>(), 400u);
}

}  // namespace
}  // namespace lungstream
