// DDS Security set in Cyclone's XML (a <Security> section) applies to a whole
// domain, past the preflight of a --security folder: it is refused, so every
// secured participant is one whose folder was checked.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "lungstream/proto/security.h"

namespace lungstream::dds {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string without_comments(std::string xml) {
  for (std::size_t at = xml.find("<!--"); at != std::string::npos; at = xml.find("<!--", at)) {
    const std::size_t end = xml.find("-->", at);
    xml.erase(at, end == std::string::npos ? std::string::npos : end + 3 - at);
  }
  return xml;
}

// Cyclone matches element names without regard to case; DDSSecurity is the
// section's older name.
bool has_security_element(const std::string& xml) {
  const std::string text = lower(without_comments(xml));
  for (const std::string tag : {"<security", "<ddssecurity"})
    for (std::size_t at = text.find(tag); at != std::string::npos; at = text.find(tag, at + 1)) {
      const std::size_t next = at + tag.size();
      if (next == text.size() || text[next] == '>' || text[next] == '/' ||
          std::isspace(static_cast<unsigned char>(text[next])))
        return true;
    }
  return false;
}

std::string trimmed(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  return first == std::string::npos ? std::string{}
                                    : s.substr(first, s.find_last_not_of(" \t\r\n") + 1 - first);
}

}  // namespace

Status refuse_domain_security(const std::string& config, const std::string& source) {
  std::istringstream items(config);
  for (std::string item; std::getline(items, item, ',');) {
    item = trimmed(item);
    std::string xml = item;
    std::string where = source;
    if (!item.empty() && item.front() != '<') {
      const std::string path = item.starts_with("file://") ? item.substr(7) : item;
      std::error_code ec;
      if (!std::filesystem::is_regular_file(path, ec)) continue;  // Cyclone reports it
      xml.assign(std::filesystem::file_size(path, ec), '\0');
      std::ifstream in(path, std::ios::binary);
      if (ec || !in.read(xml.data(), static_cast<std::streamsize>(xml.size())))
        return io_error(source + ": " + path + ": cannot be read");
      where = source + " " + path;
    }
    if (has_security_element(xml))
      return invalid_argument(where +
                              ": has a <Security> section, which secures the whole domain "
                              "without the checks of --security: remove it and use --security DIR");
  }
  return Ok{};
}

}  // namespace lungstream::dds
