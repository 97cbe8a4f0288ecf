// ClientStatus.registration on the status topic over real Cyclone DDS
// (loopback profile, domain 160): not_registered until the application sets
// a registration, then its quality, FRE and fiducial count.
#include <gtest/gtest.h>

#include "lungstream/sdk/registration.h"
#include "publisher.h"

namespace lungstream::sdk {
namespace {

constexpr std::uint32_t kDomain = 160;

FiducialRegistration chest_registration() {
  const std::vector<Fiducial> model = {{"a", {0, -110, 60}},  {"b", {5, -120, -120}}, {"c", {120, -80, 70}},
                                       {"d", {-115, -85, 65}}, {"e", {150, -20, -90}}};
  std::vector<Fiducial> world = model;
  for (Fiducial& f : world) f.position_mm[0] += 10.0;
  world[1].position_mm[2] += 0.5;
  return register_fiducials(model, world).value();
}

TEST(RegistrationStatus, ClientStatusCarriesWhatTheApplicationSet) {
  Publisher server(kDomain, "registration-status");
  dds::Participant observer = dds::Participant::create({kDomain, {}, {}}).value();
  dds::Reader statuses = dds::Reader::create(observer, proto::kStatusTopic).value();
  ClientOptions o = options_for(kDomain, "registration-status");
  o.dds_config = loopback_config();
  o.status_interval = 50ms;
  auto client = Client::create(o);
  ASSERT_TRUE(client) << client.error().message;

  std::optional<v1::Registration> seen;
  auto newest_registration = [&] {
    server.step();
    statuses.take([&](const dds::EnvelopeView& e) {
      if (auto s = proto::parse_client_status(e.payload, "registration-status")) seen = s->registration();
    });
    return seen;
  };
  ASSERT_TRUE(eventually([&] {
    const auto r = newest_registration();
    return r && r->quality() == v1::Registration::QUALITY_NOT_REGISTERED;
  })) << "no ClientStatus before a registration";

  const FiducialRegistration fit = chest_registration();
  const RegistrationStatus status = status_of(fit);
  ASSERT_EQ(status.quality, RegistrationQuality::good);
  (*client)->set_registration(status);
  ASSERT_TRUE(eventually([&] {
    const auto r = newest_registration();
    return r && r->quality() == v1::Registration::QUALITY_GOOD;
  }));
  EXPECT_EQ(seen->fiducials_used(), 5u);
  EXPECT_DOUBLE_EQ(seen->rms_error_mm(), fit.fre_mm);
  EXPECT_GT(seen->rms_error_mm(), 0.0);
}

TEST(RegistrationStatus, QualityIsPoorWithAnOutlierOrALargeTre) {
  FiducialRegistration fit = chest_registration();
  EXPECT_EQ(status_of(fit, 1e-6).quality, RegistrationQuality::poor);
  fit.residuals[2].outlier = true;
  EXPECT_EQ(status_of(fit).quality, RegistrationQuality::poor);
}

}  // namespace
}  // namespace lungstream::sdk
