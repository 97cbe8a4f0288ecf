// Configuration: flag > environment > config file > default, per flag, and
// one clear error for every bad value.
#include "config.h"

#include <gtest/gtest.h>

#include <sstream>
#include <vector>

#include "test_files.h"

namespace lungstream::server {
namespace {

using testing::ScopedEnv;
using testing::scratch_dir;
using testing::write_file;

Result<std::optional<ServerConfig>> parse(std::vector<std::string> args,
                                          std::string* help = nullptr) {
  std::vector<std::string> argv{"lungstream-server"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::ostringstream out;
  auto result = parse_command_line(argv, out);
  if (help != nullptr) *help = out.str();
  return result;
}

ServerConfig parse_ok(std::vector<std::string> args) {
  auto result = parse(std::move(args));
  if (!result) ADD_FAILURE() << result.error().message;
  if (!result || !result->has_value()) return {};
  return **result;
}

std::string parse_error(std::vector<std::string> args) {
  auto result = parse(std::move(args));
  if (result) {
    ADD_FAILURE() << "parsed, expected an error";
    return {};
  }
  EXPECT_EQ(result.error().code, Error::Code::invalid_argument);
  return result.error().message;
}

TEST(ServerConfig, DefaultsAreTheDocumentedOnes) {
  const ServerConfig c = parse_ok({});
  EXPECT_EQ(c.mesh, "builtin:100000");
  EXPECT_DOUBLE_EQ(c.rate_hz, 60.0);
  EXPECT_DOUBLE_EQ(c.keyframe_interval_s, 1.0);
  EXPECT_EQ(c.keyframe_interval_frames(), 60u);
  EXPECT_DOUBLE_EQ(c.step_mm, codec::kDefaultStepMm);
  EXPECT_TRUE(c.use_basis);
  EXPECT_EQ(c.stream_id, "lung");
  EXPECT_FALSE(c.domain.has_value());
  EXPECT_EQ(c.deformer, deform::Backend::automatic);
  EXPECT_EQ(c.metrics_port, 0);
  EXPECT_EQ(c.metrics_address, "127.0.0.1");  // loopback unless asked otherwise
  EXPECT_DOUBLE_EQ(c.metrics_interval_s, 5.0);
  EXPECT_DOUBLE_EQ(c.duration_s, 0.0);
  EXPECT_FALSE(c.allow_breathing_changes);
  EXPECT_DOUBLE_EQ(c.breathing_change_interval_s, 1.0);
  EXPECT_EQ(c.preset, "normal");
  EXPECT_DOUBLE_EQ(c.patient.pattern.breaths_per_min, 15.0);
  EXPECT_EQ(c.frame_history, 4);
}

TEST(ServerConfig, FrameHistoryComesFromEverySourceAndIsDescribed) {
  const std::string config =
      write_file(scratch_dir() / "history.toml", "frame-history = 8\n").string();
  const ScopedEnv unset("LUNGSTREAM_FRAME_HISTORY", std::nullopt);
  EXPECT_EQ(parse_ok({"--config", config}).frame_history, 8);
  const ScopedEnv history("LUNGSTREAM_FRAME_HISTORY", "2");
  EXPECT_EQ(parse_ok({"--config", config}).frame_history, 2);  // environment over file
  EXPECT_EQ(parse_ok({"--frame-history", "1"}).frame_history, 1);
  const ServerConfig c = parse_ok({"--config", config, "--frame-history", "128"});
  EXPECT_EQ(c.frame_history, proto::kMaxFrameHistory);
  EXPECT_NE(describe(c).find("predicted frames reliable, history 128"), std::string::npos)
      << describe(c);
}

TEST(ServerConfig, FlagBeatsEnvironmentBeatsFileBeatsDefault) {
  const auto dir = scratch_dir();
  const auto file = write_file(dir / "server.toml",
                               "# a comment\nrate-hz = 30\nstream-id = \"from-file\"\n"
                               "keyframe-interval-s = 2\nmetrics-port = 9100\n");
  const ScopedEnv rate("LUNGSTREAM_RATE_HZ", "40");
  const ScopedEnv keyframes("LUNGSTREAM_KEYFRAME_INTERVAL_S", "3");
  const ScopedEnv id("LUNGSTREAM_STREAM_ID", std::nullopt);
  const ScopedEnv port("LUNGSTREAM_METRICS_PORT", std::nullopt);
  const ServerConfig c = parse_ok({"--config", file.string(), "--rate-hz", "50"});
  EXPECT_DOUBLE_EQ(c.rate_hz, 50.0);             // flag over environment and file
  EXPECT_DOUBLE_EQ(c.keyframe_interval_s, 3.0);  // environment over file
  EXPECT_EQ(c.stream_id, "from-file");           // file over default
  EXPECT_EQ(c.metrics_port, 9100);               // file over default
  EXPECT_EQ(c.metrics_address, "127.0.0.1");     // default
  EXPECT_EQ(c.mesh, "builtin:100000");           // default
}

TEST(ServerConfig, EachSourceAloneWins) {
  const auto dir = scratch_dir();
  const auto file = write_file(dir / "server.ini", "rate-hz = 30\n");
  const ScopedEnv unset("LUNGSTREAM_RATE_HZ", std::nullopt);
  EXPECT_DOUBLE_EQ(parse_ok({"--config", file.string()}).rate_hz, 30.0);
  {
    const ScopedEnv rate("LUNGSTREAM_RATE_HZ", "40");
    EXPECT_DOUBLE_EQ(parse_ok({"--config", file.string()}).rate_hz, 40.0);
    EXPECT_DOUBLE_EQ(parse_ok({}).rate_hz, 40.0);
  }
  EXPECT_DOUBLE_EQ(parse_ok({"--rate-hz", "25"}).rate_hz, 25.0);
}

TEST(ServerConfig, TheConfigFileItselfCanComeFromTheEnvironment) {
  const auto dir = scratch_dir();
  const auto file = write_file(dir / "server.toml", "stream-id = \"envfile\"\nno-basis = true\n");
  const ScopedEnv config("LUNGSTREAM_CONFIG", file.string());
  const ServerConfig c = parse_ok({});
  EXPECT_EQ(c.stream_id, "envfile");
  EXPECT_FALSE(c.use_basis);
}

TEST(ServerConfig, FlagsFromTheEnvironment) {
  {
    const ScopedEnv no_basis("LUNGSTREAM_NO_BASIS", "1");
    const ScopedEnv allow("LUNGSTREAM_ALLOW_BREATHING_CHANGES", "true");
    const ServerConfig c = parse_ok({});
    EXPECT_FALSE(c.use_basis);
    EXPECT_TRUE(c.allow_breathing_changes);
  }
  const ScopedEnv no_basis("LUNGSTREAM_NO_BASIS", "0");
  EXPECT_TRUE(parse_ok({}).use_basis);
}

TEST(ServerConfig, EveryFlagIsParsed) {
  const ServerConfig c = parse_ok({"--mesh",
                                   "builtin:2000",
                                   "--posture",
                                   "supine",
                                   "--step-mm",
                                   "0.05",
                                   "--no-basis",
                                   "--deformer",
                                   "cpu",
                                   "--gpu",
                                   "1",
                                   "--threads",
                                   "2",
                                   "--stream-id",
                                   "left-lung",
                                   "--rate-hz",
                                   "90",
                                   "--keyframe-interval-s",
                                   "0.5",
                                   "--domain",
                                   "7",
                                   "--duration-s",
                                   "3",
                                   "--stats-json",
                                   "/tmp/x.json",
                                   "--metrics-interval-s",
                                   "2",
                                   "--metrics-port",
                                   "9101",
                                   "--metrics-address",
                                   "127.0.0.1",
                                   "--allow-breathing-changes",
                                   "--breaths-per-min",
                                   "20",
                                   "--ie",
                                   "1:3",
                                   "--dds-config",
                                   "<CycloneDDS/>"});
  EXPECT_EQ(c.mesh, "builtin:2000");
  EXPECT_EQ(c.posture, deform::Posture::supine);
  EXPECT_DOUBLE_EQ(c.step_mm, 0.05);
  EXPECT_FALSE(c.use_basis);
  EXPECT_EQ(c.deformer, deform::Backend::cpu);
  EXPECT_EQ(c.gpu, "1");
  EXPECT_EQ(c.threads, 2u);
  EXPECT_EQ(c.stream_id, "left-lung");
  EXPECT_DOUBLE_EQ(c.rate_hz, 90.0);
  EXPECT_EQ(c.keyframe_interval_frames(), 45u);
  EXPECT_EQ(c.domain, 7u);
  EXPECT_DOUBLE_EQ(c.duration_s, 3.0);
  EXPECT_EQ(c.stats_json, "/tmp/x.json");
  EXPECT_DOUBLE_EQ(c.metrics_interval_s, 2.0);
  EXPECT_EQ(c.metrics_port, 9101);
  EXPECT_EQ(c.metrics_address, "127.0.0.1");
  EXPECT_TRUE(c.allow_breathing_changes);
  EXPECT_DOUBLE_EQ(c.patient.pattern.breaths_per_min, 20.0);
  EXPECT_DOUBLE_EQ(c.patient.pattern.expiratory_ratio / c.patient.pattern.inspiratory_ratio, 3.0);
  EXPECT_EQ(c.preset, "");  // set one by one
  EXPECT_EQ(c.dds_config, "<CycloneDDS/>");
  EXPECT_NE(describe(c).find("left-lung"), std::string::npos);
}

TEST(ServerConfig, PresetNameIsKeptOnlyWhenNothingOverridesIt) {
  EXPECT_EQ(parse_ok({"--preset", "obstructive"}).preset, "obstructive");
  EXPECT_EQ(parse_ok({"--preset", "obstructive", "--frc", "3000"}).preset, "");
}

TEST(ServerConfig, DdsConfigPathsBecomeFileUris) {
  const auto dir = scratch_dir();
  const auto xml = write_file(dir / "dds.xml", "<CycloneDDS/>");
  EXPECT_EQ(parse_ok({"--dds-config", xml.string()}).dds_config, "file://" + xml.string());
  EXPECT_EQ(parse_ok({"--dds-config", "file://" + xml.string()}).dds_config,
            "file://" + xml.string());
  EXPECT_NE(parse_error({"--dds-config", (dir / "missing.xml").string()}).find("missing.xml"),
            std::string::npos);
}

// DDS Security in Cyclone's XML would secure the domain past the checks of
// --security: refused, wherever the XML comes from.
TEST(ServerConfig, ASecuritySectionInTheDdsConfigIsRefused) {
  const auto dir = scratch_dir();
  const std::string secured =
      "<CycloneDDS><Domain><Security><Authentication/></Security></Domain></CycloneDDS>";
  const auto file = write_file(dir / "secured.xml", secured);
  const auto old_name = write_file(dir / "old.xml", "<CycloneDDS><Domain><DDSSecurity>");
  for (const std::string& config : {secured, file.string(), "file://" + old_name.string()}) {
    const std::string message = parse_error({"--dds-config", config});
    EXPECT_NE(message.find("use --security DIR"), std::string::npos) << message;
  }
  {
    const ScopedEnv uri("CYCLONEDDS_URI", "<Tracing/>,file://" + file.string());
    EXPECT_NE(parse_error({}).find("CYCLONEDDS_URI " + file.string()), std::string::npos);
  }
  // A comment naming the section, or another element starting alike, is no section.
  const auto comment = write_file(dir / "comment.xml",
                                  "<CycloneDDS><!-- <Security> is --security's --><SecurityX/>");
  EXPECT_EQ(parse_ok({"--dds-config", comment.string()}).dds_config, "file://" + comment.string());
}

TEST(ServerConfig, BadValuesAreOneLineErrorsNamingTheFlag) {
  const auto dir = scratch_dir();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--rate-hz", "0"}, "--rate-hz"},
      {{"--rate-hz", "-3"}, "--rate-hz"},
      {{"--rate-hz", "fast"}, "--rate-hz"},
      {{"--rate-hz", "5000"}, "--rate-hz"},
      {{"--keyframe-interval-s", "0"}, "--keyframe-interval-s"},
      {{"--step-mm", "0"}, "--step-mm"},
      {{"--duration-s", "-1"}, "--duration-s"},
      {{"--metrics-interval-s", "0"}, "--metrics-interval-s"},
      {{"--metrics-port", "70000"}, "--metrics-port"},
      {{"--metrics-address", "localhost:80"}, "--metrics-address"},
      // 0 would apply every breathing change at the sender's rate.
      {{"--breathing-change-interval-s", "0"}, "--breathing-change-interval-s must be in [0.1,"},
      {{"--breathing-change-interval-s", "0.05"}, "--breathing-change-interval-s"},
      {{"--domain", "233"}, "--domain"},
      {{"--frame-history", "0"}, "--frame-history must be 1 to 128"},
      {{"--frame-history", "129"}, "--frame-history must be 1 to 128"},
      {{"--frame-history", "-4"}, "--frame-history"},
      {{"--frame-history", "deep"}, "--frame-history"},
      {{"--breathing", "sensor"}, "--breathing: 'sensor'"},
      {{"--breathing", "replay:"}, "--breathing"},
      {{"--dropout-s", "0"}, "--dropout-s"},
      {{"--predict-ms", "-1"}, "--predict-ms"},
      {{"--predict-ms", "5000"}, "--predict-ms"},
      {{"--stream-id", ""}, "--stream-id"},
      {{"--stream-id", "two words"}, "--stream-id"},
      {{"--posture", "sideways"}, "--posture"},
      {{"--deformer", "gpu"}, "--deformer"},
      {{"--breaths-per-min", "0"}, "breaths per minute"},
      {{"--ie", "1-2"}, "--ie"},
      {{"--preset", "asthmatic"}, "asthmatic"},
      {{"--no-such-flag"}, "--no-such-flag"},
      {{"--config", (dir / "missing.toml").string()}, "missing.toml"},
  };
  for (const auto& [args, expected] : cases) {
    const std::string message = parse_error(args);
    EXPECT_NE(message.find(expected), std::string::npos) << args.front() << ": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST(ServerConfig, BadEnvironmentAndFileValuesAreErrorsToo) {
  const auto dir = scratch_dir();
  {
    const ScopedEnv rate("LUNGSTREAM_RATE_HZ", "fast");
    EXPECT_FALSE(parse({}));
  }
  const auto unknown = write_file(dir / "unknown.toml", "rate-hz = 30\nframes-per-second = 60\n");
  EXPECT_NE(parse_error({"--config", unknown.string()}).find("frames-per-second"),
            std::string::npos);
  const auto bad = write_file(dir / "bad.toml", "rate-hz = \"fast\"\n");
  EXPECT_NE(parse_error({"--config", bad.string()}).find("bad.toml"), std::string::npos);
  const auto range = write_file(dir / "range.toml", "rate-hz = 0\n");
  EXPECT_NE(parse_error({"--config", range.string()}).find("--rate-hz"), std::string::npos);
}

TEST(ServerConfig, HelpExplainsThePrecedenceAndTheDefaults) {
  std::string help;
  auto result = parse({"--help"}, &help);
  ASSERT_TRUE(result);
  EXPECT_FALSE(result->has_value());
  for (const char* text :
       {"Precedence: command line > environment > config file > defaults", "LUNGSTREAM_RATE_HZ",
        "--rate-hz", "=60", "--keyframe-interval-s", "builtin:100000", "--stats-json",
        "--metrics-port", "--pv-fit", "--allow-breathing-changes", "--dds-config", "--domain"})
    EXPECT_NE(help.find(text), std::string::npos) << text;
}

TEST(ServerConfig, BreathingSourcesParse) {
  EXPECT_EQ(parse_ok({}).breathing_source, BreathingSourceKind::model);
  EXPECT_EQ(parse_ok({"--breathing", "dds"}).breathing_source, BreathingSourceKind::dds);
  const ServerConfig c = parse_ok(
      {"--breathing", "replay:trace.csv", "--replay-loop", "--dropout-s", "2", "--predict-ms", "30"});
  EXPECT_EQ(c.breathing_source, BreathingSourceKind::replay);
  EXPECT_EQ(c.replay_file, "trace.csv");
  EXPECT_TRUE(c.replay_loop);
  EXPECT_DOUBLE_EQ(c.dropout_s, 2.0);
  EXPECT_DOUBLE_EQ(c.predict_ms, 30.0);
}

}  // namespace
}  // namespace lungstream::server

namespace lungstream::server {
namespace {

// The example an operator starts from must keep parsing, with the values it says.
TEST(ServerConfig, TheShippedExampleConfigParses) {
  const ServerConfig c = parse_ok({"--config", LUNGSTREAM_EXAMPLE_CONFIG});
  EXPECT_EQ(c.stream_id, "patient-1");
  EXPECT_EQ(c.mesh, "builtin:100000");
  EXPECT_DOUBLE_EQ(c.rate_hz, 60.0);
  EXPECT_EQ(c.metrics_port, 9464);
  EXPECT_EQ(c.posture, deform::Posture::supine);
  EXPECT_DOUBLE_EQ(c.patient.pattern.breaths_per_min, 14.0);
  EXPECT_DOUBLE_EQ(c.patient.pattern.expiratory_ratio / c.patient.pattern.inspiratory_ratio, 2.5);
}

}  // namespace
}  // namespace lungstream::server
