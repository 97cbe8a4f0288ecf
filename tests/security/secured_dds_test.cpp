// Secured participants over real Cyclone DDS in one process (the loopback
// profile, domains 62-64): what the plugins refuse locally, with the folders
// of the test PKI. Cyclone is also asked directly, past the preflight, to
// show what it enforces itself. One secured participant per domain: Cyclone
// 0.10 gives every secured participant of a process and domain the
// permissions of the first.
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "lungstream/proto/dds.h"
#include "lungstream/proto/security.h"
#include "pki.h"

namespace lungstream {
namespace {

using namespace std::chrono_literals;
using testing::test_pki;

const std::string kLoopback = std::string("file://") + LUNGSTREAM_LOOPBACK_PROFILE;

// Cyclone's own answer to a folder, without the preflight: the participant
// handle or the DDS return code.
dds_entity_t cyclone_participant(std::uint32_t domain, const std::string& folder) {
  dds_create_domain(domain, kLoopback.c_str());
  dds_qos_t* qos = dds_create_qos();
  EXPECT_TRUE(dds::add_security_properties(qos, folder).ok());
  const dds_entity_t p = dds_create_participant(domain, qos, nullptr);
  dds_delete_qos(qos);
  return p;
}

dds::Participant join(std::uint32_t domain, const std::string& folder) {
  auto p = dds::Participant::create({domain, kLoopback, folder});
  if (!p) throw std::runtime_error(p.error().message);
  return std::move(p).value();
}

void expect_refused(const Result<dds::Writer>& writer) {
  ASSERT_FALSE(writer.ok());
  EXPECT_NE(writer.error().message.find("Not Allowed By Security"), std::string::npos)
      << writer.error().message;
}

TEST(SecuredDds, AHeadsetMayPublishControlButNotFrames) {
  dds::Participant headset = join(62, test_pki().folder("headset-1"));
  expect_refused(dds::Writer::create(headset, proto::kFrameTopic));
  expect_refused(dds::Writer::create(headset, proto::kKeyframeTopic));
  expect_refused(dds::Writer::create(headset, proto::kStreamTopic));
  EXPECT_TRUE(dds::Writer::create(headset, proto::kControlTopic).ok());
}

TEST(SecuredDds, AViewerMayNotPublishControl) {
  dds::Participant viewer = join(64, test_pki().folder("viewer"));
  expect_refused(dds::Writer::create(viewer, proto::kControlTopic));
  EXPECT_TRUE(dds::Reader::create(viewer, proto::kFrameTopic).ok());
}

TEST(SecuredDds, CycloneItselfRefusesExpiredForeignAndTamperedFolders) {
  // Cyclone 0.10's access control keeps the first permissions accepted in a
  // domain for every later participant of the process, so the good folder
  // comes last. (A wrong key is only found in the handshake.)
  for (const char* name : {"headset-expired", "headset-future", "foreign-identity",
                           "server-tampered-governance", "server-tampered-permissions",
                           "other-subject", "foreign-permissions", "headset-permissions-ended"}) {
    const dds_entity_t p = cyclone_participant(63, test_pki().folder(name));
    EXPECT_LT(p, 0) << name << " was accepted";
    if (p > 0) dds_delete(p);
  }
  const dds_entity_t good = cyclone_participant(63, test_pki().folder("headset-1"));
  EXPECT_GT(good, 0);
  if (good > 0) dds_delete(good);
}

}  // namespace
}  // namespace lungstream
