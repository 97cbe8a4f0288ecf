#include "pki.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace lungstream::testing {
namespace {

namespace fs = std::filesystem;

void make_pki(const std::string& args) {
  const std::string command = std::string(LUNGSTREAM_MAKE_PKI) + " " + args + " >/dev/null";
  if (std::system(command.c_str()) != 0) throw std::runtime_error("failed: " + command);
}

// A copy of folder `from` named `to`, with `file` taken from `source`.
void copy_with(const fs::path& from, const fs::path& to, const std::string& file,
               const fs::path& source) {
  fs::copy(from, to);
  fs::copy_file(source, to / file, fs::copy_options::overwrite_existing);
}

// One byte of the signed text changed: the first `was` after `after` becomes `now`.
void change_one_byte(const fs::path& file, const std::string& after, char was, char now) {
  std::string text(fs::file_size(file), '\0');
  std::ifstream(file, std::ios::binary)
      .read(text.data(), static_cast<std::streamsize>(text.size()));
  const std::size_t at = text.find(was, text.find(after));
  if (at == std::string::npos) throw std::runtime_error("nothing to tamper in " + file.string());
  text[at] = now;
  std::ofstream(file, std::ios::binary | std::ios::trunc) << text;
}

fs::path base_dir() { return fs::path(LUNGSTREAM_TEST_OUT) / "pki"; }

TestPki layout() {
  return {(base_dir() / "deployment").string(), (base_dir() / "foreign").string()};
}

}  // namespace

void remake_test_pki() {
  const fs::path base = base_dir();
  fs::remove_all(base);
  fs::create_directories(base);
  const TestPki pki = layout();
  const fs::path root = pki.root;
  const fs::path foreign = pki.foreign;
  const std::string dir = pki.root;
  make_pki(dir + " --headsets 2 --days 1");
  make_pki(dir +
           " --add headset-expired --role headset --not-before '2 days ago' "
           "--not-after '1 day ago'");
  make_pki(dir +
           " --add headset-future --role headset --not-before 'now + 1 day' "
           "--not-after 'now + 2 days'");
  make_pki(dir +
           " --add headset-permissions-ended --role headset --not-before '1 hour ago' "
           "--permissions-not-after '1 minute ago'");
  make_pki(dir + " --add viewer --role headset --publish none");
  // Permissions made before the clock exchange existed: no time topics.
  make_pki(dir + " --add headset-without-clock --role headset --publish control,status "
                 "--subscribe stream,keyframe,frame");
  make_pki(dir + " --add headset-outliving --role headset --not-after 'now + 30 days' 2>/dev/null");
  make_pki(pki.foreign + " --headsets 1 --days 1");
  // A server identity of the deployment's CA whose permissions (and
  // governance) its own folder trusts, but signed by the foreign PKI's
  // permissions CA: only its peers can refuse it.
  make_pki(dir + " --add rogue-server --role server");
  make_pki(pki.foreign + " --add rogue-server --role server");
  for (const char* file : {"permissions_ca.pem", "governance.p7s", "permissions.p7s"})
    fs::copy_file(foreign / "rogue-server" / file, root / "rogue-server" / file,
                  fs::copy_options::overwrite_existing);
  const fs::path headset = root / "headset-1";
  copy_with(headset, root / "foreign-identity", "identity.pem",
            foreign / "headset-1" / "identity.pem");
  fs::copy_file(foreign / "headset-1" / "identity_key.pem",
                root / "foreign-identity" / "identity_key.pem",
                fs::copy_options::overwrite_existing);
  copy_with(headset, root / "wrong-key", "identity_key.pem",
            root / "headset-2" / "identity_key.pem");
  copy_with(headset, root / "other-subject", "permissions.p7s",
            root / "headset-2" / "permissions.p7s");
  copy_with(headset, root / "foreign-permissions", "permissions.p7s",
            foreign / "headset-1" / "permissions.p7s");
  fs::copy(root / "server", root / "server-tampered-governance");
  change_one_byte(root / "server-tampered-governance" / "governance.p7s", "<rtps_protection_kind>",
                  'E', 'N');
  fs::copy(root / "server", root / "server-tampered-permissions");
  change_one_byte(root / "server-tampered-permissions" / "permissions.p7s", "<publish>", 'f', 'g');
  fs::copy(headset, root / "no-permissions");
  fs::remove(root / "no-permissions" / "permissions.p7s");
  std::ofstream(base / "ready") << "made by remake_test_pki\n";
}

const TestPki& test_pki() {
  static const TestPki pki = [] {
    if (!fs::exists(base_dir() / "ready")) remake_test_pki();
    return layout();
  }();
  return pki;
}

}  // namespace lungstream::testing
