// Fiducial CSV files, which come from users and trackers: what is read, and
// each malformed file refused with its line.
#include <gtest/gtest.h>

#include "lungstream/sdk/registration.h"

namespace lungstream::sdk {
namespace {

TEST(FiducialCsv, ReadsNamesPositionsAndWeights) {
  const auto t = parse_fiducials_csv(
      "# markers\nname,x_mm,y_mm,z_mm,weight\r\nsternum, 1.5,-2,3e2,1\n\nxiphoid,4,5,6,0.5\n", "f.csv");
  ASSERT_TRUE(t) << t.error().message;
  ASSERT_EQ(t->fiducials.size(), 2u);
  EXPECT_EQ(t->fiducials[0].name, "sternum");
  EXPECT_EQ(t->fiducials[0].position_mm, (Point3{1.5, -2, 300}));
  EXPECT_EQ(t->weights, (std::vector<double>{1.0, 0.5}));
  const auto plain = parse_fiducials_csv("name,x_mm,y_mm,z_mm\na,1,2,3\n", "g.csv");
  ASSERT_TRUE(plain);
  EXPECT_TRUE(plain->weights.empty());
}

void expect_refused(const std::string& text, const std::string& words) {
  const auto t = parse_fiducials_csv(text, "m.csv");
  ASSERT_FALSE(t) << text;
  EXPECT_EQ(t.error().message.rfind("m.csv:", 0), 0u) << t.error().message;
  EXPECT_NE(t.error().message.find(words), std::string::npos) << t.error().message;
}

TEST(FiducialCsv, RefusesMalformedFiles) {
  expect_refused("", "no header");
  expect_refused("a,1,2,3\n", "m.csv:1: the header must be");
  expect_refused("name,x_mm,y_mm,z_mm\na,1,2\n", "m.csv:2: 3 fields, the header has 4");
  expect_refused("name,x_mm,y_mm,z_mm\na,1,2,3\na,4,5,6\n", "m.csv:3: fiducial 'a' is given twice");
  expect_refused("name,x_mm,y_mm,z_mm\n,1,2,3\n", "name must be");
  expect_refused("name,x_mm,y_mm,z_mm\n" + std::string(65, 'n') + ",1,2,3\n", "name must be");
  expect_refused("name,x_mm,y_mm,z_mm\na,1,nan,3\n", "'nan' is not a finite number");
  expect_refused("name,x_mm,y_mm,z_mm\na,1,1e999,3\n", "not a finite number");
  expect_refused("name,x_mm,y_mm,z_mm\na,1,2mm,3\n", "'2mm' is not a finite number");
  expect_refused("name,x_mm,y_mm,z_mm,weight\na,1,2,3,-1\n", "weight '-1'");
  std::string many = "name,x_mm,y_mm,z_mm\n";
  for (std::size_t i = 0; i <= kMaxFiducials; ++i) many += "f" + std::to_string(i) + ",1,2,3\n";
  expect_refused(many, "more than 1024 fiducials");
}

TEST(FiducialCsv, AMissingFileIsAnIoError) {
  const auto t = read_fiducials_csv("/nonexistent/fiducials.csv");
  ASSERT_FALSE(t);
  EXPECT_EQ(t.error().code, ErrorCode::io);
}

}  // namespace
}  // namespace lungstream::sdk
