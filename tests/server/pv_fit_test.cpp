// --pv-fit: the JSON of `lungstream-pv fit --json`, strictly read, and
// explicit patient flags over it.
#include "pv_fit.h"

#include <gtest/gtest.h>

#include <sstream>
#include <vector>

#include "config.h"
#include "test_files.h"

namespace lungstream::server {
namespace {

using testing::scratch_dir;
using testing::write_file;

// What `lungstream-pv fit --csv trace.csv --json` prints for a volume trace.
constexpr const char* kFitJson = R"({
  "frc_ml": 2612.5, "tidal_ml": 430.25, "weights": [0.9, 0.15], "levels": [1.0, 2.0],
  "steps": 180, "rms_ml": 1.5, "rms_percent_tv": 0.3, "samples": 1200,
  "breaths_per_min": 12.5, "ie_ratio": 2.5
})";

TEST(PvFit, ReadsWhatLungstreamPvFitPrints) {
  auto fit = parse_pv_fit(kFitJson, "fit.json");
  ASSERT_TRUE(fit) << fit.error().message;
  EXPECT_DOUBLE_EQ(fit->frc_ml, 2612.5);
  EXPECT_DOUBLE_EQ(fit->tidal_ml, 430.25);
  EXPECT_EQ(fit->weights, (std::vector<double>{0.9, 0.15}));
  EXPECT_EQ(fit->levels, (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(fit->steps, 180);
  EXPECT_EQ(fit->breaths_per_min, 12.5);
  EXPECT_EQ(fit->ie_ratio, 2.5);
}

TEST(PvFit, NullTimingFromPvSamplesKeepsThePattern) {
  auto fit = parse_pv_fit(R"({"frc_ml": 2500, "tidal_ml": 450, "breaths_per_min": null,
                              "ie_ratio": null, "compliance_ml_per_cmh2o": 80})",
                          "pv.json");
  ASSERT_TRUE(fit) << fit.error().message;
  EXPECT_FALSE(fit->breaths_per_min);
  EXPECT_FALSE(fit->ie_ratio);
  pv::Patient patient;
  apply_pv_fit(
      *fit, [](std::string_view) { return false; }, patient);
  EXPECT_DOUBLE_EQ(patient.pv.frc_ml, 2500);
  EXPECT_DOUBLE_EQ(patient.pattern.breaths_per_min, 15.0);
}

TEST(PvFit, MalformedFilesAreRejectedNamingTheFileAndKey) {
  const std::vector<std::pair<const char*, const char*>> cases = {
      {"", "not valid JSON"},
      {"{", "not valid JSON"},
      {"[1, 2]", "one JSON object"},
      {R"({"tidal_ml": 500})", "frc_ml"},
      {R"({"frc_ml": 2400})", "tidal_ml"},
      {R"({"frc_ml": "2400", "tidal_ml": 500})", "frc_ml"},
      {R"({"frc_ml": 2400, "tidal_ml": 500, "weights": 1})", "weights"},
      {R"({"frc_ml": 2400, "tidal_ml": 500, "weights": []})", "weights"},
      {R"({"frc_ml": 2400, "tidal_ml": 500, "weights": [1, "a"]})", "weights"},
      {R"({"frc_ml": 2400, "tidal_ml": 500, "steps": 10.5})", "steps"},
      {R"({"frc_ml": 2400, "tidal_ml": 500, "steps": -3})", "steps"},
      {R"({"frc_ml": 2400, "tidal_ml": 500, "ie_ratio": 0})", "ie_ratio"},
      {R"({"frc_ml": 2400, "tidal_ml": 500, "breaths_per_min": true})", "breaths_per_min"},
      {R"({"frc_ml": 1e999, "tidal_ml": 500})", "not valid JSON"},
  };
  for (const auto& [text, expected] : cases) {
    auto fit = parse_pv_fit(text, "fit.json");
    ASSERT_FALSE(fit) << text;
    EXPECT_NE(fit.error().message.find("fit.json"), std::string::npos) << fit.error().message;
    EXPECT_NE(fit.error().message.find(expected), std::string::npos) << fit.error().message;
  }
}

TEST(PvFit, MissingAndOversizedFilesAreRejected) {
  const auto dir = scratch_dir();
  auto missing = read_pv_fit(dir / "none.json");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("none.json"), std::string::npos);
  auto folder = read_pv_fit(dir);
  EXPECT_FALSE(folder);
  const auto big = write_file(dir / "big.json", std::string(kMaxPvFitBytes + 1, ' '));
  EXPECT_FALSE(read_pv_fit(big));
  const auto good = write_file(dir / "good.json", kFitJson);
  EXPECT_TRUE(read_pv_fit(good));
}

Result<std::optional<ServerConfig>> parse(std::vector<std::string> args) {
  std::vector<std::string> argv{"lungstream-server"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::ostringstream help;
  return parse_command_line(argv, help);
}

TEST(PvFit, TheFitSetsThePatientAndExplicitFlagsOverrideIt) {
  const auto dir = scratch_dir();
  const auto fit = write_file(dir / "fit.json", kFitJson);
  auto plain = parse({"--pv-fit", fit.string()});
  ASSERT_TRUE(plain) << plain.error().message;
  const pv::Patient& p = (*plain)->patient;
  EXPECT_DOUBLE_EQ(p.pv.frc_ml, 2612.5);
  EXPECT_DOUBLE_EQ(p.pv.tidal_ml, 430.25);
  EXPECT_EQ(p.pv.steps, 180);
  EXPECT_EQ(p.pv.weights, (std::vector<double>{0.9, 0.15}));
  EXPECT_DOUBLE_EQ(p.pattern.breaths_per_min, 12.5);
  EXPECT_DOUBLE_EQ(p.pattern.expiratory_ratio / p.pattern.inspiratory_ratio, 2.5);
  EXPECT_EQ((*plain)->preset, "");

  const auto config = write_file(dir / "server.toml", "tidal = 480\n");
  auto overridden = parse(
      {"--pv-fit", fit.string(), "--frc", "2450", "--config", config.string(), "--ie", "1:2"});
  ASSERT_TRUE(overridden) << overridden.error().message;
  const pv::Patient& q = (*overridden)->patient;
  EXPECT_DOUBLE_EQ(q.pv.frc_ml, 2450);   // flag over fit
  EXPECT_DOUBLE_EQ(q.pv.tidal_ml, 480);  // config file over fit
  EXPECT_EQ(q.pv.steps, 180);            // fit over preset
  EXPECT_DOUBLE_EQ(q.pattern.expiratory_ratio / q.pattern.inspiratory_ratio, 2.0);
}

TEST(PvFit, BadFilesFailTheCommandLine) {
  const auto dir = scratch_dir();
  auto missing = parse({"--pv-fit", (dir / "none.json").string()});
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("none.json"), std::string::npos);
  const auto broken = write_file(dir / "broken.json", "{\"frc_ml\": ");
  EXPECT_FALSE(parse({"--pv-fit", broken.string()}));
  // Well-formed but physiologically impossible: caught by pv::validate.
  const auto absurd = write_file(dir / "absurd.json", R"({"frc_ml": -5, "tidal_ml": 500})");
  auto rejected = parse({"--pv-fit", absurd.string()});
  ASSERT_FALSE(rejected);
  EXPECT_NE(rejected.error().message.find("absurd.json"), std::string::npos);
}

}  // namespace
}  // namespace lungstream::server
