// The fiducials a server publishes (server/src/model_fiducials.h): the
// built-in lung's landmarks by default, or a --fiducials file checked
// against the mesh.
#include <gtest/gtest.h>

#include <map>

#include "lungstream/mesh/mesh.h"
#include "lungstream/sdk/registration.h"
#include "model_fiducials.h"
#include "test_files.h"

namespace lungstream::server {
namespace {

using mesh::testing::TempDir;
using mesh::testing::write_bytes;

TEST(ServerFiducials, TheBuiltinLungHasTenWellSpreadLandmarksAndItsCentroid) {
  const auto lung = mesh::builtin_lung(20'000);
  ASSERT_TRUE(lung);
  const auto fiducials = model_fiducials("", *lung);
  ASSERT_TRUE(fiducials) << fiducials.error().message;
  std::map<std::string, v1::Fiducial> by_name;
  for (const v1::Fiducial& f : *fiducials) by_name[f.name()] = f;
  ASSERT_EQ(by_name.size(), 11u);
  for (const char* side : {"_left", "_right"})
    for (const char* name : {"apex", "base", "lateral", "anterior", "posterior"})
      EXPECT_TRUE(by_name.count(std::string(name) + side)) << name << side;
  EXPECT_TRUE(by_name.count("centroid"));
  EXPECT_GT(by_name["apex_left"].x_mm(), 0.0);  // LPS: +x is the patient's left
  EXPECT_LT(by_name["apex_right"].x_mm(), 0.0);
  EXPECT_GT(by_name["apex_left"].z_mm() - by_name["base_left"].z_mm(), 150.0);
  EXPECT_GT(by_name["lateral_left"].x_mm() - by_name["lateral_right"].x_mm(), 200.0);
  EXPECT_GT(by_name["posterior_left"].y_mm() - by_name["anterior_left"].y_mm(), 80.0);
  // Usable for registration: the SDK accepts them as model and as measured.
  std::vector<sdk::Fiducial> model;
  for (const v1::Fiducial& f : *fiducials) model.push_back({f.name(), {f.x_mm(), f.y_mm(), f.z_mm()}});
  EXPECT_TRUE(sdk::register_fiducials(model, model));
}

TEST(ServerFiducials, ReadsAFileInTheMeshsFrame) {
  TempDir dir;
  const auto lung = mesh::builtin_lung(2'000);
  ASSERT_TRUE(lung);
  write_bytes(dir / "f.csv", "name,x_mm,y_mm,z_mm\nsternum,0,-150,40\nleft,160,-60,0\nright,-160,-60,0\n");
  const auto fiducials = model_fiducials((dir / "f.csv").string(), *lung);
  ASSERT_TRUE(fiducials) << fiducials.error().message;
  ASSERT_EQ(fiducials->size(), 3u);
  EXPECT_EQ((*fiducials)[0].name(), "sternum");
  EXPECT_EQ((*fiducials)[0].y_mm(), -150.0);
}

void expect_refused(const std::string& text, Error::Code code, const std::string& words) {
  TempDir dir;
  const auto lung = mesh::builtin_lung(2'000);
  ASSERT_TRUE(lung);
  if (!text.empty()) write_bytes(dir / "f.csv", text);
  const auto fiducials = model_fiducials((dir / "f.csv").string(), *lung);
  ASSERT_FALSE(fiducials);
  EXPECT_EQ(fiducials.error().code, code);
  EXPECT_EQ(fiducials.error().message.rfind("--fiducials ", 0), 0u) << fiducials.error().message;
  EXPECT_NE(fiducials.error().message.find(words), std::string::npos) << fiducials.error().message;
}

TEST(ServerFiducials, RefusesBadFiles) {
  expect_refused("", Error::Code::io, "cannot read");
  expect_refused("name,x_mm,y_mm,z_mm\na,0,0,0\nb,1,0,0\n", Error::Code::invalid_argument,
                 "2 fiducials, registration needs at least 3");
  expect_refused("name,x_mm,y_mm,z_mm\na,0,0,0\nb,1,0,0\nfar,0,0,2000\n", Error::Code::invalid_argument,
                 "'far' is ");
  expect_refused("name,x_mm,y_mm,z_mm\na,0,0,0\na,1,0,0\nc,0,0,1\n", Error::Code::invalid_argument,
                 "f.csv:3: fiducial 'a' is given twice");
  expect_refused("name,x_mm,y_mm,z_mm\na,0,inf,0\n", Error::Code::invalid_argument, "not a finite number");
}

}  // namespace
}  // namespace lungstream::server
