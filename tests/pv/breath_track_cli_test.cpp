// lungstream-pv track end to end: a trace written as CSV in, one row per
// breath out, and its refusals as a user sees them (exit code, one error line).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "breath_recorded_csv.h"
#include "breath_scratch_dir.h"

namespace {

namespace fs = std::filesystem;
using namespace lungstream::pv::testing;

std::vector<std::string> read_lines(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

class TrackCommand : public ::testing::Test {
 protected:
  // Runs lungstream-pv with `args`; returns the exit code, stderr's lines in `err`.
  int pv(const std::string& args) {
    const std::string command = std::string(LUNGSTREAM_PV_BIN) + " " + args + " > " +
                                path("stdout").string() + " 2> " + path("stderr").string();
    const int status = std::system(command.c_str());
    err = read_lines(path("stderr"));
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::vector<std::string> error_lines() const {
    std::vector<std::string> errors;
    for (const auto& line : err)
      if (line.find(": error: ") != std::string::npos) errors.push_back(line);
    return errors;
  }
  fs::path path(const std::string& name) const { return dir_ / name; }

  ScratchDir dir_{"lungstream-pv-track"};
  std::vector<std::string> err;
};

TEST_F(TrackCommand, WritesOneRowPerBreathOfARecordedTrace) {
  const SyntheticTrace made = recorded_style_trace(9);
  write_recorded_csv(path("trace.csv"), made);
  ASSERT_EQ(
      pv("track --csv " + path("trace.csv").string() + " --out " + path("breaths.csv").string()),
      0);
  const auto rows = read_lines(path("breaths.csv"));
  ASSERT_EQ(rows.size(), made.breaths.size() + 1);
  EXPECT_EQ(rows[0], "breath,start_s,inhale_s,exhale_s,tidal_ml,rate_bpm");
  for (std::size_t i = 0; i < made.breaths.size(); ++i) {
    SCOPED_TRACE(rows[i + 1]);
    int breath = 0;
    double start = 0, inhale = 0, exhale = 0, tidal = 0, rate = 0;
    ASSERT_EQ(std::sscanf(rows[i + 1].c_str(), "%d,%lf,%lf,%lf,%lf,%lf", &breath, &start, &inhale,
                          &exhale, &tidal, &rate),
              6);
    const MadeBreath& m = made.breaths[i];
    EXPECT_EQ(breath, static_cast<int>(i + 1));
    EXPECT_NEAR(start, m.start_s, 0.15);
    EXPECT_NEAR(tidal, m.tidal_ml, 0.03 * m.tidal_ml);
    EXPECT_NEAR(rate, 60.0 / (m.inhale_s + m.exhale_s), 0.03 * 60.0 / (m.inhale_s + m.exhale_s));
    EXPECT_NEAR(rate, 60.0 / (inhale + exhale), 1e-6 * rate);
  }
  // The summary line says what was found.
  const std::string summary = std::to_string(made.breaths.size()) + " breaths, 0 dropouts";
  bool summarised = false;
  for (const auto& line : err) summarised = summarised || line.find(summary) != std::string::npos;
  EXPECT_TRUE(summarised) << summary;
}

TEST_F(TrackCommand, RefusesABadRowWithItsLineNumber) {
  std::ofstream(path("bad.csv")) << "time_s,volume_ml\n0,2400\n0.1,nan\n";
  EXPECT_EQ(pv("track --csv " + path("bad.csv").string() + " --out " + path("o.csv").string()), 2);
  const auto errors = error_lines();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("bad.csv:3: volume_ml 'nan' is not a finite number"), std::string::npos)
      << errors[0];
  EXPECT_FALSE(fs::exists(path("o.csv")));
}

TEST_F(TrackCommand, RefusesAnUnknownColumn) {
  std::ofstream(path("bad.csv")) << "time_s,flow_lpm\n0,1\n";
  EXPECT_EQ(pv("track --csv " + path("bad.csv").string()), 2);
  const auto errors = error_lines();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("unknown column 'flow_lpm'"), std::string::npos) << errors[0];
}

TEST_F(TrackCommand, ReportsAMissingFileAsAnIoFailure) {
  EXPECT_EQ(pv("track --csv " + path("absent.csv").string()), 1);
  ASSERT_EQ(error_lines().size(), 1u);
  EXPECT_NE(error_lines()[0].find("cannot open for reading"), std::string::npos);
}

TEST_F(TrackCommand, RefusesANonPositiveGap) {
  std::ofstream(path("t.csv")) << "time_s,volume_ml\n0,2400\n";
  EXPECT_EQ(pv("track --csv " + path("t.csv").string() + " --max-gap-s 0"), 2);
  ASSERT_EQ(error_lines().size(), 1u);
  EXPECT_NE(error_lines()[0].find("max_gap_s must be > 0"), std::string::npos);
}

TEST_F(TrackCommand, HelpDocumentsTheInputAndTheColumns) {
  ASSERT_EQ(pv("track --help"), 0);
  std::ifstream in(path("stdout"));
  std::stringstream help;
  help << in.rdbuf();
  for (const char* words : {"time_s", "volume_ml", "flow_ml_s", "flow_l_min", "pressure_cmh2o",
                            "breath,start_s,inhale_s,exhale_s,tidal_ml,rate_bpm", "tidal_ml",
                            "rate_bpm", "--max-gap-s"})
    EXPECT_NE(help.str().find(words), std::string::npos) << words;
}

}  // namespace
