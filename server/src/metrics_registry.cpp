#include "metrics_registry.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lungstream::server {
namespace {

bool name_char(char ch, bool first) {
  const bool alpha = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || ch == '_' || ch == ':';
  return alpha || (!first && ch >= '0' && ch <= '9');
}

bool valid_label_name(std::string_view name) {
  return valid_metric_name(name) && name.find(':') == std::string_view::npos &&
         !name.starts_with("__");
}

// HELP text escapes backslash and newline; label values also the quote.
std::string escape(std::string_view text, bool quote) {
  std::string out;
  for (const char ch : text) {
    if (ch == '\\')
      out += "\\\\";
    else if (ch == '\n')
      out += "\\n";
    else if (quote && ch == '"')
      out += "\\\"";
    else
      out += ch;
  }
  return out;
}

}  // namespace

bool valid_metric_name(std::string_view name) {
  if (name.empty()) return false;
  for (std::size_t i = 0; i < name.size(); ++i)
    if (!name_char(name[i], i == 0)) return false;
  return true;
}

std::string format_metric_value(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "+Inf" : "-Inf";
  return fmt::format("{}", value);
}

void MetricsRegistry::declare(std::string name, Type type, std::string help) {
  if (!valid_metric_name(name))
    throw std::invalid_argument("metrics: invalid metric name '" + name + "'");
  const std::lock_guard lock(mutex_);
  if (find(name) != nullptr)
    throw std::invalid_argument("metrics: '" + name + "' is declared twice");
  families_.push_back({std::move(name), std::move(help), type, {}});
}

MetricsRegistry::Family& MetricsRegistry::family(std::string_view name) {
  for (Family& f : families_)
    if (f.name == name) return f;
  throw std::invalid_argument("metrics: '" + std::string(name) + "' was never declared");
}

const MetricsRegistry::Family* MetricsRegistry::find(std::string_view name) const {
  for (const Family& f : families_)
    if (f.name == name) return &f;
  return nullptr;
}

MetricsRegistry::Series& MetricsRegistry::series(Family& family, const Labels& labels) {
  for (Series& s : family.series)
    if (s.labels == labels) return s;
  for (const auto& [label, value] : labels)
    if (!valid_label_name(label))
      throw std::invalid_argument("metrics: invalid label name '" + label + "'");
  family.series.push_back({labels, 0.0});
  return family.series.back();
}

void MetricsRegistry::set(std::string_view name, double value, const Labels& labels) {
  const std::lock_guard lock(mutex_);
  series(family(name), labels).value = value;
}

void MetricsRegistry::set_all(std::string_view name,
                              const std::vector<std::pair<Labels, double>>& series) {
  std::vector<Series> next;
  next.reserve(series.size());
  for (const auto& [labels, value] : series) {
    for (const auto& [label, ignored] : labels)
      if (!valid_label_name(label))
        throw std::invalid_argument("metrics: invalid label name '" + label + "'");
    next.push_back({labels, value});
  }
  const std::lock_guard lock(mutex_);
  family(name).series = std::move(next);
}

void MetricsRegistry::add(std::string_view name, double delta, const Labels& labels) {
  const std::lock_guard lock(mutex_);
  series(family(name), labels).value += delta;
}

double MetricsRegistry::get(std::string_view name, const Labels& labels) const {
  const std::lock_guard lock(mutex_);
  const Family* f = find(name);
  if (f == nullptr)
    throw std::invalid_argument("metrics: '" + std::string(name) + "' was never declared");
  for (const Series& s : f->series)
    if (s.labels == labels) return s.value;
  return 0.0;
}

std::string MetricsRegistry::exposition() const {
  const std::lock_guard lock(mutex_);
  std::string out;
  for (const Family& f : families_) {
    out += fmt::format("# HELP {} {}\n# TYPE {} {}\n", f.name, escape(f.help, false), f.name,
                       f.type == Type::counter ? "counter" : "gauge");
    // A declared family nobody set yet still shows one unlabelled zero, so
    // dashboards see every name from the first scrape.
    if (f.series.empty()) out += f.name + " 0\n";
    for (const Series& s : f.series) {
      out += f.name;
      if (!s.labels.empty()) {
        out += '{';
        for (std::size_t i = 0; i < s.labels.size(); ++i)
          out += fmt::format("{}{}=\"{}\"", i ? "," : "", s.labels[i].first,
                             escape(s.labels[i].second, true));
        out += '}';
      }
      out += ' ' + format_metric_value(s.value) + '\n';
    }
  }
  return out;
}

}  // namespace lungstream::server
