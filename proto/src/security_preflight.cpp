// The preflight of a --security folder with OpenSSL: the checks Cyclone's
// plugins make again, each turned into one error that names the file.
#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <ctime>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "lungstream/proto/security.h"

namespace lungstream::dds {
namespace {

template <auto Free>
struct Deleter {
  template <typename T>
  void operator()(T* p) const {
    Free(p);
  }
};
using BioPtr = std::unique_ptr<BIO, Deleter<BIO_free_all>>;
using X509Ptr = std::unique_ptr<X509, Deleter<X509_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX_free>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7_free>>;

std::string openssl_reason() {
  const unsigned long code = ERR_peek_last_error();
  ERR_clear_error();
  if (code == 0) return "no reason given";
  char text[256];
  ERR_error_string_n(code, text, sizeof text);
  return text;
}

std::string text_of(BIO* bio) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio, &data);
  return n > 0 ? std::string(data, static_cast<std::size_t>(n)) : std::string{};
}

std::string time_text(const ASN1_TIME* t) {
  const BioPtr bio(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(bio.get(), t);
  return text_of(bio.get());
}

Result<BioPtr> open(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) return io_error(path + ": missing");
  BioPtr bio(BIO_new_file(path.c_str(), "r"));
  if (!bio) return io_error(path + ": cannot be read");
  return bio;
}

Result<X509Ptr> read_certificate(const std::string& path) {
  auto bio = open(path);
  if (!bio) return bio.error();
  X509Ptr cert(PEM_read_bio_X509(bio->get(), nullptr, nullptr, nullptr));
  if (!cert) return invalid_argument(path + ": not a PEM certificate (" + openssl_reason() + ")");
  return cert;
}

Status check_validity(const X509* cert, const std::string& path, std::time_t now) {
  if (X509_cmp_time(X509_get0_notBefore(cert), &now) > 0)
    return invalid_argument(path + ": certificate not yet valid (from " +
                            time_text(X509_get0_notBefore(cert)) + ")");
  if (X509_cmp_time(X509_get0_notAfter(cert), &now) < 0)
    return invalid_argument(path + ": certificate expired (on " +
                            time_text(X509_get0_notAfter(cert)) + ")");
  return Ok{};
}

// A store trusting ca alone, judging at now.
StorePtr store_of(X509* ca, std::time_t now) {
  StorePtr store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  X509_VERIFY_PARAM_set_time(X509_STORE_get0_param(store.get()), now);
  return store;
}

Status check_signed_by(X509* cert, X509* ca, const SecurityFiles& files, std::time_t now) {
  const StorePtr store = store_of(ca, now);
  const StoreCtxPtr ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr);
  if (X509_verify_cert(ctx.get()) == 1) return Ok{};
  return invalid_argument(files.certificate + ": not signed by the identity CA in " +
                          files.identity_ca + " (" +
                          X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get())) + ")");
}

// Never prompts for a passphrase: an encrypted key is refused.
int no_passphrase(char*, int, int, void*) { return 0; }

Status check_key(X509* cert, const SecurityFiles& files) {
  auto bio = open(files.private_key);
  if (!bio) return bio.error();
  const KeyPtr key(PEM_read_bio_PrivateKey(bio->get(), nullptr, &no_passphrase, nullptr));
  if (!key)
    return invalid_argument(files.private_key + ": not an unencrypted PEM private key (" +
                            openssl_reason() + ")");
  if (X509_check_private_key(cert, key.get()) != 1) {
    ERR_clear_error();
    return invalid_argument(files.private_key + ": not the key of " + files.certificate);
  }
  return Ok{};
}

// The signed text of an S/MIME document, verified against the permissions CA.
Result<std::string> verified_document(const std::string& path, X509* ca, const std::string& ca_path,
                                      std::time_t now) {
  auto bio = open(path);
  if (!bio) return bio.error();
  BIO* content = nullptr;
  const Pkcs7Ptr p7(SMIME_read_PKCS7(bio->get(), &content));
  const BioPtr content_owner(content);
  if (!p7) return invalid_argument(path + ": not an S/MIME document (" + openssl_reason() + ")");
  const StorePtr store = store_of(ca, now);
  const BioPtr out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1)
    return invalid_argument(path + ": signature does not verify against the permissions CA in " +
                            ca_path + " (tampered, or signed by another CA: " + openssl_reason() +
                            ")");
  return text_of(out.get());
}

// The text of the first <tag>...</tag>, trimmed; nullopt when absent.
std::optional<std::string> element(const std::string& xml, const std::string& tag) {
  const std::size_t open_at = xml.find("<" + tag + ">");
  if (open_at == std::string::npos) return std::nullopt;
  const std::size_t from = open_at + tag.size() + 2;
  const std::size_t to = xml.find("</" + tag + ">", from);
  if (to == std::string::npos) return std::nullopt;
  std::string text = xml.substr(from, to - from);
  const auto space = [](char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; };
  while (!text.empty() && space(text.back())) text.pop_back();
  std::size_t lead = 0;
  while (lead < text.size() && space(text[lead])) ++lead;
  return text.substr(lead);
}

// An xs:dateTime of the permissions (UTC, YYYY-MM-DDTHH:MM:SS[...]).
std::optional<std::time_t> date_time(const std::string& text) {
  std::tm tm{};
  if (std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
                  &tm.tm_hour, &tm.tm_min, &tm.tm_sec) != 6)
    return std::nullopt;
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return timegm(&tm);
}

std::string subject_of(X509* cert) {
  const BioPtr bio(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(bio.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
  return text_of(bio.get());
}

std::string without_spaces(std::string s) {
  std::erase(s, ' ');
  return s;
}

Status check_permissions(const std::string& xml, X509* cert, const SecurityFiles& files,
                         std::time_t now) {
  const auto subject = element(xml, "subject_name");
  const auto from = element(xml, "not_before");
  const auto until = element(xml, "not_after");
  if (!subject || !from || !until)
    return invalid_argument(files.permissions +
                            ": no subject_name, not_before or not_after in its grant");
  const auto from_t = date_time(*from);
  const auto until_t = date_time(*until);
  if (!from_t || !until_t)
    return invalid_argument(files.permissions + ": validity '" + *from + "' to '" + *until +
                            "' is not YYYY-MM-DDTHH:MM:SS");
  if (now < *from_t)
    return invalid_argument(files.permissions + ": not yet valid (from " + *from + ")");
  if (now > *until_t) return invalid_argument(files.permissions + ": ended (on " + *until + ")");
  if (without_spaces(*subject) != without_spaces(subject_of(cert)))
    return invalid_argument(files.permissions + ": grants '" + *subject + "', not the subject '" +
                            subject_of(cert) + "' of " + files.certificate);
  return Ok{};
}

// Whether a <domains> list (<id> and <id_range> of <min> and <max>) holds domain.
bool domains_hold(const std::string& domains, std::uint32_t domain) {
  for (std::size_t at = domains.find("<id>"); at != std::string::npos;
       at = domains.find("<id>", at + 1))
    if (element(domains.substr(at), "id") == std::to_string(domain)) return true;
  for (std::size_t at = domains.find("<id_range>"); at != std::string::npos;
       at = domains.find("<id_range>", at + 1)) {
    const auto range = element(domains.substr(at), "id_range");
    if (!range) break;
    const auto min = element(*range, "min");
    const auto max = element(*range, "max");  // no max: unbounded
    if (domain >= (min ? std::stoull(*min) : 0) && (!max || domain <= std::stoull(*max)))
      return true;
  }
  return false;
}

// Whether some <rule> element of the document has domain in its <domains>.
bool rule_covers(const std::string& xml, const std::string& rule, std::uint32_t domain) {
  const std::string open_tag = "<" + rule + ">";
  for (std::size_t at = xml.find(open_tag); at != std::string::npos;
       at = xml.find(open_tag, at + 1)) {
    const auto body = element(xml.substr(at), rule);
    const auto domains = body ? element(*body, "domains") : std::nullopt;
    if (domains && domains_hold(*domains, domain)) return true;
  }
  return false;
}

Status check_domain(const std::string& governance, const std::string& permissions,
                    const SecurityFiles& files, std::uint32_t domain) {
  try {
    if (!rule_covers(governance, "domain_rule", domain))
      return invalid_argument(files.governance + ": no domain_rule covers domain " +
                              std::to_string(domain) + " (make-pki.sh writes 0 to 230)");
    if (!rule_covers(permissions, "allow_rule", domain))
      return invalid_argument(files.permissions + ": no allow_rule grants domain " +
                              std::to_string(domain) + " (make-pki.sh writes 0 to 230)");
  } catch (const std::logic_error&) {  // std::stoull on a bound that is not a number
    return invalid_argument(files.governance + " or " + files.permissions +
                            ": a domain id that is not a number");
  }
  return Ok{};
}

}  // namespace

SecurityFiles security_files(const std::string& folder) {
  const std::filesystem::path dir(folder);
  return {(dir / "identity_ca.pem").string(),  (dir / "identity.pem").string(),
          (dir / "identity_key.pem").string(), (dir / "permissions_ca.pem").string(),
          (dir / "governance.p7s").string(),   (dir / "permissions.p7s").string()};
}

Status check_security_folder(const std::string& folder, std::optional<std::uint32_t> domain,
                             std::chrono::system_clock::time_point now_point) {
  if (!std::filesystem::is_directory(folder))
    return io_error("--security " + folder + ": not a folder");
  const std::time_t now = std::chrono::system_clock::to_time_t(now_point);
  const SecurityFiles files = security_files(folder);
  // In the order a reader fixes them: the CAs, the identity, the documents.
  auto identity_ca = read_certificate(files.identity_ca);
  if (!identity_ca) return identity_ca.error();
  if (auto s = check_validity(identity_ca->get(), files.identity_ca, now); !s) return s;
  auto permissions_ca = read_certificate(files.permissions_ca);
  if (!permissions_ca) return permissions_ca.error();
  if (auto s = check_validity(permissions_ca->get(), files.permissions_ca, now); !s) return s;
  auto cert = read_certificate(files.certificate);
  if (!cert) return cert.error();
  if (auto s = check_validity(cert->get(), files.certificate, now); !s) return s;
  if (auto s = check_signed_by(cert->get(), identity_ca->get(), files, now); !s) return s;
  if (auto s = check_key(cert->get(), files); !s) return s;
  auto governance =
      verified_document(files.governance, permissions_ca->get(), files.permissions_ca, now);
  if (!governance) return governance.error();
  auto permissions =
      verified_document(files.permissions, permissions_ca->get(), files.permissions_ca, now);
  if (!permissions) return permissions.error();
  if (auto s = check_permissions(*permissions, cert->get(), files, now); !s) return s;
  return domain ? check_domain(*governance, *permissions, files, *domain) : Status(Ok{});
}

}  // namespace lungstream::dds
