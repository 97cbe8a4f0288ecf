// lungstream-pv as a user meets it: files it writes, exit codes, error lines.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

namespace {

namespace fs = std::filesystem;

struct CommandResult {
  int exit_code;
  std::string out, err;
};

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class PvCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("lungstream-pv-cli-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  CommandResult run(const std::string& args) {
    const std::string command = std::string(LUNGSTREAM_PV_BIN) + " " + args + " > " +
                                (dir_ / "stdout").string() + " 2> " + (dir_ / "stderr").string();
    const int status = std::system(command.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir_ / "stdout"),
            slurp(dir_ / "stderr")};
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
  }
  static std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
  }
  static bool is_png(const std::string& file) {
    return slurp(file).rfind("\x89PNG\r\n\x1a\n", 0) == 0;
  }
  static std::vector<std::string> error_lines(const std::string& err) {
    std::vector<std::string> out;
    for (const auto& line : lines(err))
      if (line.find(": error: ") != std::string::npos) out.push_back(line);
    return out;
  }
  // A refusal is one error line on stderr, naming the problem, with exit code 2.
  void expect_refused(const CommandResult& r, const std::string& words) {
    EXPECT_EQ(r.exit_code, 2) << r.err;
    const auto errors = error_lines(r.err);
    ASSERT_EQ(errors.size(), 1u) << r.err;
    EXPECT_NE(errors[0].find(words), std::string::npos) << r.err;
  }
  // The time_s,volume_ml rows of `timeline ARGS`, as a measured trace has
  // them, with `offset_s` added to the times; the header when asked.
  std::string trace_rows(const std::string& args, double offset_s, bool header) {
    EXPECT_EQ(run("timeline " + args + " --csv " + path("t.csv")).exit_code, 0);
    std::ostringstream trace;
    const auto rows = lines(slurp(path("t.csv")));
    for (std::size_t i = header ? 0 : 1; i < rows.size(); ++i) {
      std::istringstream cells(rows[i]);
      std::string t, v;
      std::getline(cells, t, ',');
      std::getline(cells, v, ',');
      if (i > 0) t = std::to_string(std::stod(t) + offset_s);
      trace << t << ',' << v << '\n';
    }
    return trace.str();
  }
  fs::path dir_;
};

TEST_F(PvCli, CurveWritesTheDocumentedCsvAndBothPlots) {
  const CommandResult r = run("curve --preset paper --csv " + path("c.csv") + " --png " +
                              path("c.png") + " --pv-png " + path("pv.png"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = lines(slurp(path("c.csv")));
  ASSERT_EQ(rows.size(), 201u);  // header + steps 0..199
  EXPECT_EQ(rows[0], "step,inhale_ml,exhale_ml,inhale_damping,exhale_damping");
  EXPECT_EQ(rows[1], "0,2400,2400,1,0.9");
  EXPECT_EQ(rows[200].rfind("199,2900,2900,", 0), 0u) << rows[200];
  EXPECT_TRUE(is_png(path("c.png")));
  EXPECT_TRUE(is_png(path("pv.png")));
  EXPECT_NE(r.err.find("0 crossings"), std::string::npos) << r.err;
}

TEST_F(PvCli, CurveHonoursItsParameters) {
  const CommandResult r =
      run("curve --frc 3000 --tidal 400 --steps 50 --weights 1,0.2 --levels 1,2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = lines(r.out);
  ASSERT_EQ(rows.size(), 52u);
  EXPECT_EQ(rows[51].rfind("50,3400,3400,", 0), 0u) << rows[51];
}

TEST_F(PvCli, RefusesInvalidParametersWithOneLine) {
  expect_refused(run("curve --steps 1"), "steps N");
  expect_refused(run("curve --tidal 0"), "tidal volume");
  expect_refused(run("curve --tidal nan"), "tidal");
  expect_refused(run("curve --weights 3,3"), "damping D/M");
  expect_refused(run("curve --preset asthma"), "unknown preset");
  expect_refused(run("timeline --ie 1-2"), "--ie");
  expect_refused(run("timeline --hz 0"), "--hz");
  expect_refused(run("curve --steps ten"), "steps");
}

TEST_F(PvCli, FigureRebuildsAllFourFigures) {
  const CommandResult r = run("figure all --out " + path("figs"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name : {"2a", "2b", "3a", "3b"}) {
    EXPECT_TRUE(is_png(path(std::string("figs/figure-") + name + ".png"))) << name;
    EXPECT_TRUE(fs::exists(path(std::string("figs/figure-") + name + ".csv"))) << name;
  }
  const auto fig2a = lines(slurp(path("figs/figure-2a.csv")));
  EXPECT_EQ(fig2a[0],
            "step,inhale_l2_0.05_ml,exhale_l2_0.05_ml,inhale_l2_0.1_ml,exhale_l2_0.1_ml,"
            "inhale_l2_0.2_ml,exhale_l2_0.2_ml");
  const auto fig3a = lines(slurp(path("figs/figure-3a.csv")));
  EXPECT_EQ(fig3a.size(), 201u);
  EXPECT_EQ(fig3a[200].rfind("199,,,", 0), 0u) << "N = 189 ends before 199";
}

TEST_F(PvCli, TimelineGivesTheDocumentedColumns) {
  const CommandResult r =
      run("timeline --breaths-per-min 12 --ie 1:2 --hz 50 --seconds 10 --csv " + path("t.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = lines(slurp(path("t.csv")));
  ASSERT_EQ(rows.size(), 502u);
  EXPECT_EQ(rows[0], "time_s,volume_ml,flow_ml_s,phase,phase_fraction,pressure_cmh2o");
  EXPECT_EQ(rows[1].rfind("0,2400,0,0,0,0", 0), 0u) << rows[1];
}

TEST_F(PvCli, PresetsApplyToEveryCommand) {
  CommandResult r = run("timeline --preset obstructive --seconds 1 --hz 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines(r.out)[1].rfind("0,3500,", 0), 0u) << r.out;
  r = run("curve --preset restrictive");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines(r.out)[1].rfind("0,1700,1700,", 0), 0u);
  r = run("figure 3b --preset restrictive --out " + path("f"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST_F(PvCli, FitPrintsTheDocumentedJson) {
  write("trace.csv", trace_rows("--hz 25 --seconds 24 --breaths-per-min 18", 0.0, true));
  const CommandResult r = run("fit --csv " + path("trace.csv") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"frc_ml", "tidal_ml", "weights", "levels", "steps", "breaths_per_min",
                          "ie_ratio", "rms_ml", "rms_percent_tv", "fit", "breaths"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NEAR(j["breaths_per_min"].get<double>(), 18.0, 0.05);
  EXPECT_NEAR(j["ie_ratio"].get<double>(), 2.0, 0.05);
  EXPECT_NEAR(j["frc_ml"].get<double>(), 2400.0, 1.0);
  EXPECT_LT(j["rms_ml"].get<double>(), 1.0);
  // 24 s at 18/min from the start of a breath: 7 whole breaths.
  ASSERT_EQ(j["breaths"].size(), 7u);
  for (const auto& b : j["breaths"]) {
    for (const char* key : {"start_s", "duration_s", "inspiratory_s", "tidal_ml", "rms_ml"})
      EXPECT_TRUE(b.contains(key)) << key;
    EXPECT_NEAR(b["duration_s"].get<double>(), 60.0 / 18, 0.05);
    EXPECT_NEAR(b["tidal_ml"].get<double>(), 500.0, 5.0);
  }
}

TEST_F(PvCli, FitAcceptsExactlyTwoWholeBreaths) {
  write("two.csv", trace_rows("--hz 25 --seconds 8", 0.0, true));
  const CommandResult r = run("fit --csv " + path("two.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("breaths_per_min 15.00"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("breath  start_s  duration_s"), std::string::npos) << r.out;
  const auto rows = lines(r.out);
  ASSERT_GE(rows.size(), 2u);
  EXPECT_EQ(rows[rows.size() - 2].rfind("     1  ", 0), 0u) << r.out;
  EXPECT_EQ(rows.back().rfind("     2  ", 0), 0u) << r.out;
}

TEST_F(PvCli, FitReportsAnIrregularTraceBreathByBreath) {
  // 15/min, 20/min, a deep 8/min breath, then 15/min again.
  std::string trace = trace_rows("--hz 50 --seconds 4", 0.0, true);
  trace += trace_rows("--hz 50 --seconds 3 --breaths-per-min 20", 4.02, false);
  trace += trace_rows("--hz 50 --seconds 7.5 --breaths-per-min 8 --tidal 1000", 7.04, false);
  trace += trace_rows("--hz 50 --seconds 8 --breaths-per-min 15", 14.56, false);
  write("irregular.csv", trace);
  const CommandResult r = run("fit --csv " + path("irregular.csv") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["fit"], "per_breath");
  ASSERT_EQ(j["breaths"].size(), 5u) << r.out;
  const double durations[] = {4.0, 3.0, 7.5, 4.0, 4.0}, tidal[] = {500, 500, 1000, 500, 500};
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_NEAR(j["breaths"][k]["duration_s"].get<double>(), durations[k], 0.1) << k;
    EXPECT_NEAR(j["breaths"][k]["tidal_ml"].get<double>(), tidal[k], 0.03 * tidal[k]) << k;
    EXPECT_LT(j["breaths"][k]["rms_ml"].get<double>(), 0.02 * tidal[k]) << k;
  }
}

// Label `untrusted`: these feed hostile files to the CSV reader and the fit.
TEST_F(PvCli, FitRefusesMalformedFilesWithOneLine) {
  write("empty.csv", "");
  expect_refused(run("fit --csv " + path("empty.csv")), "empty file");
  write("text.csv", "time_s,volume_ml\n0,2400\n0.1,lots\n");
  expect_refused(run("fit --csv " + path("text.csv")), "text.csv:3");
  write("ragged.csv", "time_s,volume_ml\n0,2400\n0.1\n");
  expect_refused(run("fit --csv " + path("ragged.csv")), "expected 2 cells");
  write("columns.csv", "a,b\n1,2\n");
  expect_refused(run("fit --csv " + path("columns.csv")), "needs columns");
  write("short.csv", "time_s,volume_ml\n0,1\n1,2\n");
  expect_refused(run("fit --csv " + path("short.csv")), "at least 20 samples");
  write("huge.csv", "time_s,volume_ml\n0,1e999\n");
  expect_refused(run("fit --csv " + path("huge.csv")), "not a number");
  std::mt19937 rng(3);
  std::string noise(4096, '\0');
  for (char& c : noise) c = static_cast<char>(rng());
  write("random.csv", noise);
  const CommandResult r = run("fit --csv " + path("random.csv"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(error_lines(r.err).size(), 1u) << r.err;
  const CommandResult missing = run("fit --csv " + path("nothing-here.csv"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("cannot open"), std::string::npos);
  const CommandResult folder = run("fit --csv " + dir_.string());
  EXPECT_EQ(folder.exit_code, 1);
  EXPECT_NE(folder.err.find("is a directory"), std::string::npos);
}

TEST_F(PvCli, HelpListsTheCommands) {
  const CommandResult r = run("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* command : {"curve", "figure", "timeline", "fit"})
    EXPECT_NE(r.out.find(command), std::string::npos) << command;
  EXPECT_EQ(run("").exit_code, 2);
}

}  // namespace
