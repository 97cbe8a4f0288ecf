// The preflight of a --security folder: each way a folder can be wrong is one
// error naming the file and the reason, and a deployment's folders pass.
#include <gtest/gtest.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <cstdio>
#include <memory>

#include "lungstream/proto/security.h"
#include "pki.h"

namespace lungstream {
namespace {

using testing::test_pki;

// The folder's error, or "" when it validates.
std::string error_of(const std::string& folder) {
  const Status s = dds::check_security_folder(folder);
  return s ? std::string{} : s.error().message;
}

void expect_error(const std::string& name, const std::string& file, const std::string& reason) {
  const std::string e = error_of(test_pki().folder(name));
  EXPECT_NE(e.find(test_pki().folder(name) + "/" + file), std::string::npos) << name << ": " << e;
  EXPECT_NE(e.find(reason), std::string::npos) << name << ": " << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << "one line: " << e;
}

TEST(SecurityPreflight, EveryFolderOfADeploymentValidates) {
  for (const char* name : {"server", "headset-1", "headset-2", "gateway", "operator", "viewer"})
    EXPECT_EQ(error_of(test_pki().folder(name)), "") << name;
  EXPECT_EQ(error_of(test_pki().foreign_folder("headset-1")), "");
}

TEST(SecurityPreflight, AFolderThatIsNotThereIsNamed) {
  EXPECT_NE(error_of(test_pki().folder("nobody")).find("not a folder"), std::string::npos);
}

// Each broken folder of the test PKI (tests/security/pki.cpp), the file its
// error names and the reason it gives.
TEST(SecurityPreflight, EachBrokenFolderIsOneErrorNamingTheFileAndTheReason) {
  const struct {
    const char* folder;
    const char* file;
    const char* reason;
  } broken[] = {
      {"no-permissions", "permissions.p7s", "missing"},
      {"headset-expired", "identity.pem", "certificate expired"},
      {"headset-future", "identity.pem", "certificate not yet valid"},
      {"foreign-identity", "identity.pem", "not signed by the identity CA"},
      {"wrong-key", "identity_key.pem", "not the key of"},
      {"server-tampered-governance", "governance.p7s", "signature does not verify"},
      {"server-tampered-permissions", "permissions.p7s", "signature does not verify"},
      // Signed, but by the foreign PKI's permissions CA.
      {"foreign-permissions", "permissions.p7s", "signature does not verify"},
      {"headset-permissions-ended", "permissions.p7s", "ended"},
      {"other-subject", "permissions.p7s", "grants 'CN=headset-2"},
  };
  for (const auto& b : broken) expect_error(b.folder, b.file, b.reason);
}

// make-pki.sh's governance and permissions cover domains 0 to 230; a
// participant elsewhere (--domain accepts up to 232) is refused at start.
TEST(SecurityPreflight, ADomainOutsideTheGovernanceIsNamed) {
  const std::string folder = test_pki().folder("headset-1");
  EXPECT_TRUE(dds::check_security_folder(folder, 0).ok());
  EXPECT_TRUE(dds::check_security_folder(folder, 230).ok());
  const Status outside = dds::check_security_folder(folder, 231);
  ASSERT_FALSE(outside.ok());
  EXPECT_NE(
      outside.error().message.find(folder + "/governance.p7s: no domain_rule covers domain 231"),
      std::string::npos)
      << outside.error().message;
}

std::unique_ptr<X509, decltype(&X509_free)> certificate(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (f == nullptr) return {nullptr, &X509_free};
  X509* cert = PEM_read_X509(f, nullptr, nullptr, nullptr);
  std::fclose(f);
  return {cert, &X509_free};
}

// Asked for 30 days under a CA of two, make-pki.sh issues it until the CA ends.
TEST(MakePki, AnIdentityEndsNoLaterThanItsCa) {
  const auto ca = certificate(test_pki().folder("headset-outliving") + "/identity_ca.pem");
  const auto cert = certificate(test_pki().folder("headset-outliving") + "/identity.pem");
  ASSERT_TRUE(ca && cert);
  EXPECT_LE(ASN1_TIME_compare(X509_get0_notAfter(cert.get()), X509_get0_notAfter(ca.get())), 0);
  EXPECT_EQ(error_of(test_pki().folder("headset-outliving")), "");
}

}  // namespace
}  // namespace lungstream
