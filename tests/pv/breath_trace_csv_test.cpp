// read_breath_trace_csv on real files: what it accepts, and each refusal as
// the one line a user reads.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "breath_scratch_dir.h"
#include "lungstream/pv/breath_trace.h"

namespace {

namespace fs = std::filesystem;
using lungstream::Error;
using lungstream::pv::BreathTraceLimits;
using lungstream::pv::read_breath_trace_csv;

class BreathTraceCsv : public ::testing::Test {
 protected:
  fs::path write(const std::string& text) {
    const fs::path path = dir_ / "trace.csv";
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  // The refusal names the file, the line when there is one, and the problem.
  void expect_refused(const std::string& text, const std::string& words,
                      Error::Code code = Error::Code::parse, const BreathTraceLimits& limits = {}) {
    const auto result = read_breath_trace_csv(write(text), limits);
    ASSERT_FALSE(result.ok()) << text;
    EXPECT_EQ(result.error().code, code);
    EXPECT_NE(result.error().message.find(words), std::string::npos) << result.error().message;
    EXPECT_EQ(result.error().message.find('\n'), std::string::npos) << result.error().message;
    EXPECT_NE(result.error().message.find("trace.csv"), std::string::npos);
  }
  lungstream::pv::testing::ScratchDir dir_{"lungstream-breath-csv"};
};

TEST_F(BreathTraceCsv, ReadsVolumeWithPressureInAnyColumnOrder) {
  const auto samples =
      read_breath_trace_csv(write("# recorded at the bedside\n"
                                  "pressure_cmh2o, volume_ml ,time_s\r\n"
                                  "5,2400,0\r\n"
                                  "\r\n"
                                  "5.5,2410.5,0.01\r\n"
                                  "6,2425,0.025\r\n"));
  ASSERT_TRUE(samples.ok()) << samples.error().message;
  ASSERT_EQ(samples->size(), 3u);
  EXPECT_DOUBLE_EQ((*samples)[1].time_s, 0.01);
  EXPECT_DOUBLE_EQ((*samples)[1].volume_ml.value(), 2410.5);
  EXPECT_DOUBLE_EQ((*samples)[1].pressure_cmh2o.value(), 5.5);
  EXPECT_FALSE((*samples)[1].flow_ml_s.has_value());
  EXPECT_DOUBLE_EQ((*samples)[2].time_s, 0.025);
}

TEST_F(BreathTraceCsv, ConvertsLitresPerMinuteToMillilitresPerSecond) {
  const auto samples = read_breath_trace_csv(write("time_s,flow_l_min\n0,30\n0.1,-6\n"));
  ASSERT_TRUE(samples.ok()) << samples.error().message;
  EXPECT_DOUBLE_EQ((*samples)[0].flow_ml_s.value(), 500.0);
  EXPECT_DOUBLE_EQ((*samples)[1].flow_ml_s.value(), -100.0);
  EXPECT_FALSE((*samples)[0].volume_ml.has_value());
  EXPECT_FALSE((*samples)[0].pressure_cmh2o.has_value());
}

TEST_F(BreathTraceCsv, KeepsFlowInMillilitresPerSecondAndAllowsGaps) {
  const auto samples =
      read_breath_trace_csv(write("time_s,flow_ml_s\n0,100\n0.01,120\n5.0,-80\n5.001,-81\n"));
  ASSERT_TRUE(samples.ok()) << samples.error().message;
  ASSERT_EQ(samples->size(), 4u);
  EXPECT_DOUBLE_EQ((*samples)[2].flow_ml_s.value(), -80.0);
}

TEST_F(BreathTraceCsv, RefusesHeadersWithoutExactlyOneTimeAndOneSignal) {
  expect_refused("volume_ml\n2400\n", ":1: the header needs exactly one time_s column");
  expect_refused("time_s,pressure_cmh2o\n0,5\n",
                 ":1: the header needs exactly one of volume_ml, flow_ml_s, flow_l_min");
  expect_refused("time_s,volume_ml,flow_l_min\n0,1,2\n",
                 "the header needs exactly one of volume_ml, flow_ml_s, flow_l_min");
  expect_refused("time_s,time_s,volume_ml\n0,0,1\n", "exactly one time_s column");
  expect_refused("time_s,volume_ml,pressure_cmh2o,pressure_cmh2o\n0,1,2,3\n",
                 "pressure_cmh2o appears more than once");
}

TEST_F(BreathTraceCsv, RefusesUnknownColumnsByName) {
  expect_refused("time_s,flow_lpm\n0,1\n", ":1: unknown column 'flow_lpm' (accepted: time_s,");
}

TEST_F(BreathTraceCsv, RefusesBadCellsWithTheirLineNumber) {
  expect_refused("time_s,volume_ml\n0,1\n0.1,abc\n",
                 "trace.csv:3: volume_ml 'abc' is not a finite number");
  expect_refused("time_s,volume_ml\n0,1\n0.1,nan\n", ":3: volume_ml 'nan' is not a finite number");
  expect_refused("time_s,volume_ml\n0,1\n# note\n0.1,inf\n", ":4: volume_ml 'inf' is not");
  expect_refused("time_s,volume_ml\n0,1\nx,2\n", ":3: time_s 'x' is not a finite number");
  expect_refused("time_s,volume_ml\n0,1\n0.1,\n", ":3: volume_ml '' is not a finite number");
  expect_refused("time_s,volume_ml\n0,1\n0.1,2 3\n", ":3: volume_ml '2 3' is not");
  expect_refused(std::string("time_s,volume_ml\n0,1\n0.1,2\0x\n", 30), ":3: volume_ml");
}

TEST_F(BreathTraceCsv, RefusesMissingAndExtraCells) {
  expect_refused("time_s,volume_ml\n0,1\n0.1\n", ":3: expected 2 cells, found 1");
  expect_refused("time_s,volume_ml\n0,1\n0.1,2,3\n", ":3: expected 2 cells, found 3");
}

TEST_F(BreathTraceCsv, RefusesTimesThatGoBackRepeatOrComeFasterThanOneKilohertz) {
  expect_refused("time_s,volume_ml\n0,1\n0.2,1\n0.1,1\n", ":4: time_s goes backwards");
  expect_refused("time_s,volume_ml\n0,1\n0.1,1\n0.1,2\n", ":4: time_s repeats the previous row's");
  expect_refused("time_s,volume_ml\n0,1\n0.0001,1\n",
                 ":3: time_s only 1e-04 s after the previous row (faster than 1000 Hz)");
}

TEST_F(BreathTraceCsv, RefusesValuesOutOfRange) {
  expect_refused("time_s,volume_ml\n0,1\n0.1,50000\n", ":3: volume_ml 50000 is beyond +-20000");
  expect_refused("time_s,flow_ml_s\n0,1\n0.1,-30000\n", ":3: flow_ml_s -30000 is beyond");
  expect_refused("time_s,flow_l_min\n0,1\n0.1,1500\n", ":3: flow_l_min 1500 is beyond");
  expect_refused("time_s,volume_ml,pressure_cmh2o\n0,1,500\n", ":2: pressure_cmh2o 500 is beyond");
  expect_refused("time_s,volume_ml\n1e12,1\n", ":2: time_s 1e12 is beyond");
}

TEST_F(BreathTraceCsv, RefusesMoreRowsThanTheLimit) {
  BreathTraceLimits limits;
  limits.max_rows = 3;
  EXPECT_TRUE(read_breath_trace_csv(write("time_s,volume_ml\n0,1\n1,1\n2,1\n"), limits).ok());
  expect_refused("time_s,volume_ml\n0,1\n1,1\n2,1\n3,1\n", ":5: more than 3 rows",
                 Error::Code::parse, limits);
}

TEST_F(BreathTraceCsv, RefusesAnOverlongLine) {
  // 1024 characters are a line; 1025 are not.
  const std::string longest = "0," + std::string(1019, '0') + "1.5";
  ASSERT_EQ(longest.size(), 1024u);
  const auto read = read_breath_trace_csv(write("time_s,volume_ml\n" + longest + "\n"));
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_DOUBLE_EQ((*read)[0].volume_ml.value(), 1.5);
  expect_refused("time_s,volume_ml\n" + longest + "0\n", ":2: line longer than 1024");
  expect_refused("time_s,volume_ml\n0," + std::string(5000, '1') + "\n", ":2: line longer than");
}

TEST_F(BreathTraceCsv, RefusesEmptyFilesAndHeaderOnly) {
  expect_refused("", "empty file, expected a header row");
  expect_refused("# nothing\n\n", "empty file, expected a header row");
  expect_refused("time_s,volume_ml\n", "no samples after the header");
}

TEST_F(BreathTraceCsv, ReportsMissingFilesAndFolders) {
  const auto missing = read_breath_trace_csv(dir_ / "absent.csv");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, Error::Code::io);
  EXPECT_NE(missing.error().message.find("absent.csv: cannot open for reading"), std::string::npos);
  const auto folder = read_breath_trace_csv(dir_.path());
  ASSERT_FALSE(folder.ok());
  EXPECT_NE(folder.error().message.find("is a directory"), std::string::npos);
}

}  // namespace
