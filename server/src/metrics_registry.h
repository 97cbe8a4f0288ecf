// The server's metrics: named counters and gauges, optionally labelled, that
// the frame loop updates and that the log line and the HTTP endpoint read,
// rendered in the Prometheus text exposition format, version 0.0.4.
//
// Contract: thread-safe (one mutex; a handful of updates per frame). Names
// and label names must match the Prometheus grammar and a family must be
// declared before use: both are programming errors and throw
// std::invalid_argument. Label values may be anything; they are escaped.
#pragma once

#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace lungstream::server {

class MetricsRegistry {
 public:
  enum class Type { counter, gauge };
  using Labels = std::vector<std::pair<std::string, std::string>>;

  void declare(std::string name, Type type, std::string help);
  void set(std::string_view name, double value, const Labels& labels = {});
  void add(std::string_view name, double delta, const Labels& labels = {});
  // Replaces every series of a family at once (a scrape sees the old set or
  // the new, never half): for per-client series whose clients come and go.
  void set_all(std::string_view name, const std::vector<std::pair<Labels, double>>& series);
  // 0 for a series never set.
  double get(std::string_view name, const Labels& labels = {}) const;

  // Every family in declaration order: # HELP, # TYPE, then one line per series.
  std::string exposition() const;

 private:
  struct Series {
    Labels labels;
    double value = 0.0;
  };
  struct Family {
    std::string name, help;
    Type type;
    std::vector<Series> series;
  };
  Family& family(std::string_view name);
  const Family* find(std::string_view name) const;
  static Series& series(Family& family, const Labels& labels);

  mutable std::mutex mutex_;
  std::vector<Family> families_;
};

// "lungstream_server_frames_total" is valid; "2x" or "a-b" are not.
bool valid_metric_name(std::string_view name);
// The value as the exposition format writes it: shortest round-trip
// decimal, NaN, +Inf or -Inf.
std::string format_metric_value(double value);

}  // namespace lungstream::server
