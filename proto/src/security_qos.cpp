// The participant QoS properties of DDS Security: per participant, so one
// process can hold a secured participant next to unsecured ones.
#include <dds/security/dds_security_api_defs.h>
#include <dlfcn.h>

#include <array>
#include <filesystem>

#include "lungstream/proto/security.h"

#ifndef LUNGSTREAM_DDS_SECURITY_PLUGIN_DIR
#define LUNGSTREAM_DDS_SECURITY_PLUGIN_DIR ""
#endif

namespace lungstream::dds {
namespace {

constexpr std::array<const char*, 3> kPlugins{"libdds_security_auth.so", "libdds_security_ac.so",
                                              "libdds_security_crypto.so"};

bool has_plugins(const std::filesystem::path& dir) {
  for (const char* plugin : kPlugins)
    if (!std::filesystem::exists(dir / plugin)) return false;
  return true;
}

// The folder of the libddsc this process runs with: the plugins ship with it.
std::filesystem::path ddsc_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&dds_create_participant), &info) == 0 ||
      info.dli_fname == nullptr)
    return {};
  return std::filesystem::weakly_canonical(info.dli_fname).parent_path();
}

std::string file_uri(const std::string& path) {
  return "file:" + std::filesystem::absolute(path).lexically_normal().string();
}

}  // namespace

Result<std::string> security_plugin_dir() {
  const std::filesystem::path built(LUNGSTREAM_DDS_SECURITY_PLUGIN_DIR);
  const std::filesystem::path runtime = ddsc_dir();
  for (const auto& dir : {built, runtime, runtime / "libddsc0debian"})
    if (!dir.empty() && has_plugins(dir)) return dir.string();
  return io_error(
      "DDS Security: Cyclone's plugins (libdds_security_auth.so, _ac, _crypto) are in neither '" +
      built.string() + "' nor next to libddsc in '" + runtime.string() +
      "' (install libddsc0debian)");
}

Status add_security_properties(dds_qos_t* qos, const std::string& folder) {
  const auto plugins = security_plugin_dir();
  if (!plugins) return plugins.error();
  const std::filesystem::path dir(*plugins);
  const SecurityFiles files = security_files(folder);
  const std::pair<const char*, std::string> properties[] = {
      {DDS_SEC_PROP_AUTH_LIBRARY_PATH, (dir / kPlugins[0]).string()},
      {DDS_SEC_PROP_AUTH_LIBRARY_INIT, "init_authentication"},
      {DDS_SEC_PROP_AUTH_LIBRARY_FINALIZE, "finalize_authentication"},
      {DDS_SEC_PROP_ACCESS_LIBRARY_PATH, (dir / kPlugins[1]).string()},
      {DDS_SEC_PROP_ACCESS_LIBRARY_INIT, "init_access_control"},
      {DDS_SEC_PROP_ACCESS_LIBRARY_FINALIZE, "finalize_access_control"},
      {DDS_SEC_PROP_CRYPTO_LIBRARY_PATH, (dir / kPlugins[2]).string()},
      {DDS_SEC_PROP_CRYPTO_LIBRARY_INIT, "init_crypto"},
      {DDS_SEC_PROP_CRYPTO_LIBRARY_FINALIZE, "finalize_crypto"},
      {DDS_SEC_PROP_AUTH_IDENTITY_CA, file_uri(files.identity_ca)},
      {DDS_SEC_PROP_AUTH_IDENTITY_CERT, file_uri(files.certificate)},
      {DDS_SEC_PROP_AUTH_PRIV_KEY, file_uri(files.private_key)},
      {DDS_SEC_PROP_ACCESS_PERMISSIONS_CA, file_uri(files.permissions_ca)},
      {DDS_SEC_PROP_ACCESS_GOVERNANCE, file_uri(files.governance)},
      {DDS_SEC_PROP_ACCESS_PERMISSIONS, file_uri(files.permissions)},
  };
  for (const auto& [name, value] : properties) dds_qset_prop(qos, name, value.c_str());
  return Ok{};
}

}  // namespace lungstream::dds
