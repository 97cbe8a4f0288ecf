// The registration C API (SDK 0.5) through its C functions: a known
// transform recovered, an outlier flagged, every refusal with its code and
// message, the tracker following a moving marker, the struct_size rule of
// its structs, and ClientStatus.registration over real Cyclone DDS
// (loopback profile, domain 196).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "lungstream/sdk/lungstream_sdk.h"
#include "publisher.h"

namespace lungstream::sdk {
namespace {

constexpr std::uint32_t kDomain = 196;
constexpr double kPi = 3.14159265358979323846;

struct Named {
  std::string name;
  std::array<double, 3> mm;
};

// Well spread over a chest, six markers.
const std::vector<Named> kModel = {{"a", {0, -110, 60}},   {"b", {5, -120, -120}}, {"c", {120, -80, 70}},
                                   {"d", {-115, -85, 65}}, {"e", {150, -20, -90}}, {"f", {-140, -30, -80}}};

std::vector<lungstream_fiducial> c_fiducials(const std::vector<Named>& set) {
  std::vector<lungstream_fiducial> out(set.size());
  for (std::size_t i = 0; i < set.size(); ++i) {
    out[i].struct_size = sizeof(lungstream_fiducial);
    out[i].name = set[i].name.c_str();
    std::memcpy(out[i].position_mm, set[i].mm.data(), sizeof out[i].position_mm);
  }
  return out;
}

// A rotation by angle_deg about z (rows first), a translation and a scale.
lungstream_rigid_transform about_z(double angle_deg, std::array<double, 3> translation_mm, double scale = 1.0) {
  const double a = angle_deg * kPi / 180.0;
  lungstream_rigid_transform t{};
  const double r[9] = {std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1};
  std::memcpy(t.rotation, r, sizeof r);
  std::memcpy(t.translation_mm, translation_mm.data(), sizeof t.translation_mm);
  t.scale = scale;
  return t;
}

std::array<double, 3> mapped(const lungstream_rigid_transform& t, const std::array<double, 3>& p) {
  std::array<double, 3> out{};
  for (std::size_t i = 0; i < 3; ++i)
    out[i] = t.scale * (t.rotation[3 * i] * p[0] + t.rotation[3 * i + 1] * p[1] + t.rotation[3 * i + 2] * p[2]) +
             t.translation_mm[i];
  return out;
}

std::vector<Named> moved(const std::vector<Named>& set, const lungstream_rigid_transform& t) {
  std::vector<Named> out = set;
  for (Named& f : out) f.mm = mapped(t, f.mm);
  return out;
}

lungstream_result register_sets(const std::vector<Named>& model, const std::vector<Named>& world,
                                const lungstream_registration_options* options, lungstream_registration** out) {
  const auto m = c_fiducials(model);
  const auto w = c_fiducials(world);
  return lungstream_register_fiducials(m.data(), m.size(), w.data(), w.size(), options, out);
}

void expect_same(const lungstream_rigid_transform& a, const lungstream_rigid_transform& b, double tolerance) {
  for (std::size_t i = 0; i < 9; ++i) EXPECT_NEAR(a.rotation[i], b.rotation[i], tolerance) << "rotation " << i;
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(a.translation_mm[i], b.translation_mm[i], tolerance) << "translation " << i;
  EXPECT_NEAR(a.scale, b.scale, tolerance);
}

TEST(CApiRegistration, RecoversAKnownTransformWithItsScaleWhenAsked) {
  const lungstream_rigid_transform truth = about_z(30, {12, -40, 7});
  lungstream_registration* r = nullptr;
  ASSERT_EQ(register_sets(kModel, moved(kModel, truth), nullptr, &r), LUNGSTREAM_OK) << lungstream_last_error();
  lungstream_registration_info info{};
  info.struct_size = sizeof info;
  ASSERT_EQ(lungstream_registration_get_info(r, &info), LUNGSTREAM_OK);
  expect_same(info.model_to_world, truth, 1e-9);
  EXPECT_EQ(info.fiducials_used, 6u);
  EXPECT_LT(info.fre_mm, 1e-9);
  EXPECT_EQ(info.fle_estimated, 1);
  EXPECT_EQ(info.outlier_count, 0u);
  lungstream_fiducial_residual residual{};
  residual.struct_size = sizeof residual;
  ASSERT_EQ(lungstream_registration_residual(r, 4, &residual), LUNGSTREAM_OK);
  EXPECT_STREQ(residual.name, "e");
  EXPECT_LT(residual.residual_mm, 1e-9);
  EXPECT_GE(residual.leave_one_out_mm, 0.0);
  lungstream_registration_free(r);

  const lungstream_rigid_transform scaled = about_z(-75, {-3, 90, 20}, 1.25);
  lungstream_registration_options options;
  lungstream_registration_options_init(&options);
  options.estimate_scale = 1;
  options.fle_rms_mm = 0.5;
  ASSERT_EQ(register_sets(kModel, moved(kModel, scaled), &options, &r), LUNGSTREAM_OK) << lungstream_last_error();
  ASSERT_EQ(lungstream_registration_get_info(r, &info), LUNGSTREAM_OK);
  expect_same(info.model_to_world, scaled, 1e-9);
  EXPECT_EQ(info.fle_estimated, 0);
  EXPECT_DOUBLE_EQ(info.fle_rms_mm, 0.5);
  // The formula's TRE grows away from the fiducials' centroid.
  const double centroid[3] = {20.0 / 6, -445.0 / 6, -95.0 / 6};
  const double far[3] = {0, -70, 400};
  double tre_centroid = 0, tre_far = 0;
  ASSERT_EQ(lungstream_registration_predicted_tre(r, centroid, &tre_centroid), LUNGSTREAM_OK);
  ASSERT_EQ(lungstream_registration_predicted_tre(r, far, &tre_far), LUNGSTREAM_OK);
  EXPECT_NEAR(tre_centroid, 0.5 / std::sqrt(6.0), 1e-9);  // FLE / sqrt(N) where every d_k is 0
  EXPECT_GT(tre_far, 2 * tre_centroid);
  lungstream_registration_status status{};
  status.struct_size = sizeof status;
  ASSERT_EQ(lungstream_registration_get_status(r, 5.0, &status), LUNGSTREAM_OK);
  EXPECT_EQ(status.quality, static_cast<uint32_t>(LUNGSTREAM_REGISTRATION_GOOD));
  EXPECT_EQ(status.fiducials_used, 6u);
  lungstream_registration_free(r);
}

TEST(CApiRegistration, FlagsABumpedFiducialAsAnOutlier) {
  std::vector<Named> world = moved(kModel, about_z(10, {0, 0, 0}));
  world[2].mm[1] += 15.0;
  lungstream_registration_options options;
  lungstream_registration_options_init(&options);
  options.fle_rms_mm = 0.5;
  lungstream_registration* r = nullptr;
  ASSERT_EQ(register_sets(kModel, world, &options, &r), LUNGSTREAM_OK) << lungstream_last_error();
  lungstream_registration_info info{};
  info.struct_size = sizeof info;
  ASSERT_EQ(lungstream_registration_get_info(r, &info), LUNGSTREAM_OK);
  EXPECT_EQ(info.outlier_count, 1u);
  for (uint32_t i = 0; i < info.fiducials_used; ++i) {
    lungstream_fiducial_residual residual{};
    residual.struct_size = sizeof residual;
    ASSERT_EQ(lungstream_registration_residual(r, i, &residual), LUNGSTREAM_OK);
    EXPECT_EQ(residual.outlier, i == 2 ? 1 : 0) << residual.name;
    if (i == 2) {
      EXPECT_NEAR(residual.leave_one_out_mm, 15.0, 0.5);
    }
  }
  lungstream_registration_status status{};
  status.struct_size = sizeof status;
  ASSERT_EQ(lungstream_registration_get_status(r, 5.0, &status), LUNGSTREAM_OK);
  EXPECT_EQ(status.quality, static_cast<uint32_t>(LUNGSTREAM_REGISTRATION_POOR));
  lungstream_registration_free(r);
}

// The call failed with this code, a message naming `says`, and no handle.
void expect_refused(lungstream_result got, lungstream_result code, const char* says) {
  EXPECT_EQ(got, code) << says;
  EXPECT_NE(std::string(lungstream_last_error()).find(says), std::string::npos)
      << "'" << lungstream_last_error() << "' lacks '" << says << "'";
}

TEST(CApiRegistration, RefusesBadInputWithACodeAndAMessage) {
  const std::vector<Named> world = moved(kModel, about_z(20, {5, 5, 5}));
  lungstream_registration* r = nullptr;
  constexpr auto invalid = LUNGSTREAM_ERROR_INVALID_ARGUMENT;
  expect_refused(register_sets(kModel, world, nullptr, nullptr), invalid, "out is NULL");
  expect_refused(register_sets(kModel, {world.begin(), world.begin() + 2}, nullptr, &r), invalid, "at least 3");
  EXPECT_EQ(r, nullptr);
  std::vector<Named> unknown = world;
  unknown[0].name = "zz";
  expect_refused(register_sets(kModel, unknown, nullptr, &r), invalid, "zz");
  std::vector<Named> twice = world;
  twice[1].name = "a";
  expect_refused(register_sets(kModel, twice, nullptr, &r), invalid, "'a'");
  std::vector<Named> infinite = world;
  infinite[3].mm[2] = INFINITY;
  expect_refused(register_sets(kModel, infinite, nullptr, &r), invalid, "finite");
  const std::vector<Named> line = {{"a", {0, 0, 0}}, {"b", {10, 0, 0}}, {"c", {20, 0, 0}}, {"d", {30, 0, 0}}};
  expect_refused(register_sets(line, line, nullptr, &r), invalid, "collinear");
  std::vector<Named> mirror = kModel;
  for (Named& f : mirror) f.mm[0] = -f.mm[0];
  expect_refused(register_sets(kModel, mirror, nullptr, &r), invalid, "reflection");

  auto m = c_fiducials(kModel);
  auto w = c_fiducials(world);
  w[1].name = nullptr;
  expect_refused(lungstream_register_fiducials(m.data(), m.size(), w.data(), w.size(), nullptr, &r), invalid,
                 "measured[1].name is NULL");
  w = c_fiducials(world);
  w[3].struct_size = 0;
  expect_refused(lungstream_register_fiducials(m.data(), m.size(), w.data(), w.size(), nullptr, &r),
                 LUNGSTREAM_ERROR_STRUCT_SIZE, "measured[3]");
  expect_refused(lungstream_register_fiducials(nullptr, 6, w.data(), w.size(), nullptr, &r), invalid,
                 "model is NULL");
  expect_refused(lungstream_register_fiducials(m.data(), 2000, m.data(), 6, nullptr, &r), invalid, "more than 1024");

  lungstream_registration_options options;
  lungstream_registration_options_init(&options);
  const double weights[2] = {1, 1};
  options.weights = weights;
  options.weight_count = 2;
  expect_refused(register_sets(kModel, world, &options, &r), invalid, "2 weights for 6");
  const double negative[6] = {1, 1, -1, 1, 1, 1};
  options.weights = negative;
  options.weight_count = 6;
  expect_refused(register_sets(kModel, world, &options, &r), invalid, "weight");
  options.weight_count = 0;
  options.weights = nullptr;
  options.struct_size = 4;
  expect_refused(register_sets(kModel, world, &options, &r), LUNGSTREAM_ERROR_STRUCT_SIZE,
                 "lungstream_registration_options");
  EXPECT_EQ(r, nullptr);

  ASSERT_EQ(register_sets(kModel, world, nullptr, &r), LUNGSTREAM_OK);
  lungstream_fiducial_residual residual{};
  residual.struct_size = sizeof residual;
  expect_refused(lungstream_registration_residual(r, 6, &residual), invalid, "past fiducials_used");
  double tre = 0;
  const double nan_target[3] = {0, NAN, 0};
  expect_refused(lungstream_registration_predicted_tre(r, nan_target, &tre), invalid, "non-finite");
  lungstream_registration_status status{};
  status.struct_size = sizeof status;
  expect_refused(lungstream_registration_get_status(r, 0.0, &status), invalid, "good_tre_mm");
  expect_refused(lungstream_registration_get_info(nullptr, nullptr), invalid, "registration is NULL");
  expect_refused(lungstream_client_set_registration(nullptr, r, 5.0), invalid, "client is NULL");
  lungstream_registration_free(r);
  lungstream_registration_free(nullptr);
}

TEST(CApiRegistration, TheTrackerRefusesBadPosesAndCountsThem) {
  lungstream_registration_tracker_options options;
  lungstream_registration_tracker_options_init(&options);
  EXPECT_EQ(options.history, 64u);
  options.history = 1;
  lungstream_registration_tracker* tracker = nullptr;
  constexpr auto invalid = LUNGSTREAM_ERROR_INVALID_ARGUMENT;
  expect_refused(lungstream_registration_tracker_create(&options, &tracker), invalid, "history");
  ASSERT_EQ(lungstream_registration_tracker_create(nullptr, &tracker), LUNGSTREAM_OK);

  const lungstream_rigid_transform pose = about_z(0, {0, 0, 0});
  lungstream_rigid_transform out{};
  expect_refused(lungstream_registration_tracker_set_registration(tracker, &pose, 0), invalid, "no marker pose");
  ASSERT_EQ(lungstream_registration_tracker_add_pose(tracker, 1000, &pose), LUNGSTREAM_OK);
  expect_refused(lungstream_registration_tracker_model_to_world(tracker, 1000, &out), invalid, "no registration");
  expect_refused(lungstream_registration_tracker_add_pose(tracker, 1000, &pose), invalid, "not after the newest");
  lungstream_rigid_transform scaled = about_z(0, {0, 0, 0}, 2.0);
  expect_refused(lungstream_registration_tracker_add_pose(tracker, 2000, &scaled), invalid, "rigid");
  lungstream_rigid_transform mirror = pose;
  mirror.rotation[0] = -1;
  expect_refused(lungstream_registration_tracker_set_registration(tracker, &mirror, 1000), invalid,
                 "proper rotation");
  scaled.scale = -1;
  expect_refused(lungstream_registration_tracker_set_registration(tracker, &scaled, 1000), invalid,
                 "positive scale");
  uint64_t rejected = 0;
  ASSERT_EQ(lungstream_registration_tracker_poses_rejected(tracker, &rejected), LUNGSTREAM_OK);
  EXPECT_EQ(rejected, 2u);
  expect_refused(lungstream_registration_tracker_add_pose(nullptr, 0, &pose), invalid, "tracker is NULL");
  lungstream_registration_tracker_free(tracker);
  lungstream_registration_tracker_free(nullptr);
}

TEST(CApiRegistration, TheTrackerFollowsAMovingMarker) {
  lungstream_registration_tracker* tracker = nullptr;
  ASSERT_EQ(lungstream_registration_tracker_create(nullptr, &tracker), LUNGSTREAM_OK);
  constexpr std::int64_t kStepNs = 20'000'000;
  // The marker turns 10 degrees about z and moves 50 mm along x over a
  // second, at a constant rate: what lies between two poses is known.
  auto marker_at = [](double s) { return about_z(10 * s, {500 + 50 * s, 20, -30}); };
  for (int k = 0; k <= 50; ++k) {
    const lungstream_rigid_transform pose = marker_at(k * 0.02);
    ASSERT_EQ(lungstream_registration_tracker_add_pose(tracker, k * kStepNs, &pose), LUNGSTREAM_OK)
        << lungstream_last_error();
  }
  const lungstream_rigid_transform registration = about_z(40, {100, 200, 300});
  ASSERT_EQ(lungstream_registration_tracker_set_registration(tracker, &registration, 0), LUNGSTREAM_OK);
  const std::array<double, 3> point{30, -80, 55};
  for (const double s : {0.0, 0.31, 0.5, 0.777, 1.0}) {
    lungstream_rigid_transform now{};
    ASSERT_EQ(lungstream_registration_tracker_model_to_world(tracker, std::llround(s * 1e9), &now), LUNGSTREAM_OK)
        << lungstream_last_error();
    // marker(s) * marker(0)^-1 * registration: turned 10 s degrees about the marker's origin.
    const lungstream_rigid_transform m0 = marker_at(0), ms = marker_at(s);
    std::array<double, 3> p = mapped(registration, point);
    for (std::size_t i = 0; i < 3; ++i) p[i] -= m0.translation_mm[i];
    p = mapped(about_z(10 * s, {0, 0, 0}), p);
    for (std::size_t i = 0; i < 3; ++i) p[i] += ms.translation_mm[i];
    const std::array<double, 3> got = mapped(now, point);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(got[i], p[i], 1e-6) << "at " << s << " s, axis " << i;
  }
  lungstream_rigid_transform late{};
  EXPECT_EQ(lungstream_registration_tracker_model_to_world(tracker, 1'200'000'000, &late),
            LUNGSTREAM_ERROR_INVALID_ARGUMENT);  // 200 ms past the newest pose, beyond max_hold_ns
  lungstream_registration_tracker_free(tracker);
}

TEST(CApiRegistration, ItsStructsFollowTheStructSizeRule) {
  lungstream_registration* r = nullptr;
  ASSERT_EQ(register_sets(kModel, moved(kModel, about_z(5, {1, 2, 3})), nullptr, &r), LUNGSTREAM_OK);
  // A newer caller's larger output: this library writes what it knows and says so.
  std::vector<unsigned char> bytes(sizeof(lungstream_registration_info) + 16, 0xAB);
  auto* info = reinterpret_cast<lungstream_registration_info*>(bytes.data());
  info->struct_size = static_cast<uint32_t>(bytes.size());
  ASSERT_EQ(lungstream_registration_get_info(r, info), LUNGSTREAM_OK);
  EXPECT_EQ(info->struct_size, sizeof(lungstream_registration_info));
  EXPECT_EQ(info->fiducials_used, 6u);
  EXPECT_EQ(bytes.back(), 0xAB);
  // These structs first appeared in 0.5: nothing smaller is any version's.
  lungstream_registration_status status{};
  status.struct_size = sizeof status - 8;
  expect_refused(lungstream_registration_get_status(r, 5.0, &status), LUNGSTREAM_ERROR_STRUCT_SIZE,
                 "lungstream_registration_status");
  lungstream_fiducial_residual residual{};
  residual.struct_size = 0;
  EXPECT_EQ(lungstream_registration_residual(r, 0, &residual), LUNGSTREAM_ERROR_STRUCT_SIZE);
  // A newer caller's options with a field this library does not know set.
  std::vector<unsigned char> newer(sizeof(lungstream_registration_tracker_options) + 8, 0);
  auto* options = reinterpret_cast<lungstream_registration_tracker_options*>(newer.data());
  lungstream_registration_tracker_options_init(options);
  options->struct_size = static_cast<uint32_t>(newer.size());
  lungstream_registration_tracker* tracker = nullptr;
  ASSERT_EQ(lungstream_registration_tracker_create(options, &tracker), LUNGSTREAM_OK);
  lungstream_registration_tracker_free(tracker);
  newer.back() = 1;
  EXPECT_EQ(lungstream_registration_tracker_create(options, &tracker), LUNGSTREAM_ERROR_STRUCT_SIZE);
  EXPECT_EQ(tracker, nullptr);
  lungstream_registration_free(r);
}

TEST(CApiRegistration, TheClientStatusCarriesTheRegistrationSet) {
  setenv("CYCLONEDDS_URI", loopback_config().c_str(), 1);
  Publisher server(kDomain, "lung");
  dds::Participant observer = dds::Participant::create({kDomain, {}, {}}).value();
  dds::Reader statuses = dds::Reader::create(observer, proto::kStatusTopic).value();
  lungstream_client_options o;
  lungstream_client_options_init(&o);
  o.stream_id = "lung";
  o.domain = kDomain;
  lungstream_client* client = nullptr;
  ASSERT_EQ(lungstream_client_create(&o, &client), LUNGSTREAM_OK) << lungstream_last_error();

  std::optional<v1::Registration> seen;
  auto newest_is = [&](v1::Registration::Quality quality) {
    server.step();
    statuses.take([&](const dds::EnvelopeView& e) {
      if (auto s = proto::parse_client_status(e.payload, "lung")) seen = s->registration();
    });
    return seen && seen->quality() == quality;
  };
  lungstream_registration* r = nullptr;
  std::vector<Named> world = moved(kModel, about_z(15, {0, 10, 0}));
  world[0].mm[2] += 0.4;
  ASSERT_EQ(register_sets(kModel, world, nullptr, &r), LUNGSTREAM_OK);
  lungstream_registration_info info{};
  info.struct_size = sizeof info;
  ASSERT_EQ(lungstream_registration_get_info(r, &info), LUNGSTREAM_OK);
  ASSERT_EQ(lungstream_client_set_registration(client, r, 5.0), LUNGSTREAM_OK);
  ASSERT_TRUE(eventually([&] { return newest_is(v1::Registration::QUALITY_GOOD); }));
  EXPECT_EQ(seen->fiducials_used(), 6u);
  EXPECT_DOUBLE_EQ(seen->rms_error_mm(), info.fre_mm);
  ASSERT_EQ(lungstream_client_set_registration(client, nullptr, 0.0), LUNGSTREAM_OK);
  ASSERT_TRUE(eventually([&] { return newest_is(v1::Registration::QUALITY_NOT_REGISTERED); }));
  lungstream_registration_free(r);
  lungstream_client_destroy(client);
}

}  // namespace
}  // namespace lungstream::sdk
