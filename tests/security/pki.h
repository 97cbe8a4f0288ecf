// The test PKI of tests/security: deploy/security/make-pki.sh (a day's
// validity), plus the participants the tests need
// beyond a deployment's own: expired, not yet valid, ended permissions, a
// viewer that may not publish control, a headset whose permissions lack the
// clock's time topics, one asked to outlive its CA, a
// server whose permissions a foreign permissions CA signed, a
// whole foreign PKI, and folders
// broken one way each (a foreign identity, a wrong key, one byte changed).
#pragma once

#include <string>

namespace lungstream::testing {

struct TestPki {
  std::string root;     // the deployment's DIR (server, headset-1, headset-2, gateway, operator)
  std::string foreign;  // a second PKI with CAs of its own
  std::string folder(const std::string& name) const { return root + "/" + name; }
  std::string foreign_folder(const std::string& name) const { return foreign + "/" + name; }
};

// Under LUNGSTREAM_TEST_OUT/pki: made on first use when missing (ctest makes
// it afresh once per run, the fixture security_test_pki, so parallel tests
// share it). Throws std::runtime_error when make-pki.sh fails.
const TestPki& test_pki();

// Makes the test PKI afresh (what the fixture runs).
void remake_test_pki();

}  // namespace lungstream::testing
