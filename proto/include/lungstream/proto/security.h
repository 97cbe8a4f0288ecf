// DDS Security for one participant: its --security folder (as
// deploy/security/make-pki.sh writes it), checked before use, and turned into
// the participant QoS properties of Cyclone's authentication, access-control
// and cryptography plugins. docs/security.md says what it protects.
//
// Contract: every function returns one error line naming the file and the
// reason, and never leaves a caller a way to run unsecured with a folder it
// was given. Nothing here allocates more than the files' own size.
#pragma once

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "lungstream/result.h"

namespace lungstream::dds {

// The files of one participant's folder, each a path inside it.
struct SecurityFiles {
  std::string identity_ca;     // identity_ca.pem: the CA that signs every identity
  std::string certificate;     // identity.pem: this participant's certificate
  std::string private_key;     // identity_key.pem: its key (PEM, unencrypted)
  std::string permissions_ca;  // permissions_ca.pem: the CA that signs the documents
  std::string governance;      // governance.p7s: the domain's rules, S/MIME signed
  std::string permissions;     // permissions.p7s: what this participant may do, S/MIME signed
};
SecurityFiles security_files(const std::string& folder);

// Checks the folder with OpenSSL as Cyclone will, so a bad folder is one clear
// error at start instead of a participant that Cyclone refuses with a return
// code. Errors: io when a file is missing or unreadable; invalid_argument
// when a certificate is expired or not yet valid (at `now`), the certificate
// is not signed by the identity CA, the key is not the certificate's,
// governance or permissions do not verify against the permissions CA, or
// the permissions have ended, not begun, or name another subject, or (when
// `domain` is given) no domain_rule of the governance or allow_rule of the
// permissions covers that domain.
Status check_security_folder(
    const std::string& folder, std::optional<std::uint32_t> domain = std::nullopt,
    std::chrono::system_clock::time_point now = std::chrono::system_clock::now());

// Refuses Cyclone configuration text (XML, file://PATH or PATH, or a comma
// list of them, as --dds-config and CYCLONEDDS_URI hold) that has a
// <Security> (or <DDSSecurity>) section: DDS Security for a whole domain
// that the checks above never see; --security is the one way in. `source`
// names the text in the error. Errors: invalid_argument when a section is
// there, io when a named file exists but cannot be read.
Status refuse_domain_security(const std::string& config, const std::string& source);

// The folder holding Cyclone's security plugins (libdds_security_auth.so, _ac,
// _crypto): the one found at build time, else next to libddsc, else its
// Debian subfolder libddsc0debian. Errors (io): none has all three.
Result<std::string> security_plugin_dir();

// Sets the dds.sec.* properties of the folder's files and the plugins on
// qos. Errors: those of security_plugin_dir.
Status add_security_properties(dds_qos_t* qos, const std::string& folder);

}  // namespace lungstream::dds
