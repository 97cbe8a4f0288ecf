#include "memory_floor.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <ctime>

namespace lungstream::bench {

double median(std::vector<double> values) {
  std::nth_element(values.begin(), values.begin() + long(values.size() / 2), values.end());
  return values[values.size() / 2];
}

double process_cpu_ms() {
  timespec now{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return double(now.tv_sec) * 1e3 + double(now.tv_nsec) * 1e-6;
}

Cost memcpy_floor(std::size_t bytes) {
  using Clock = std::chrono::steady_clock;
  std::vector<char> from(bytes, 1), to(bytes, 0);
  std::vector<double> wall, cpu;
  for (int run = 0; run < 8; ++run) {
    const auto start = Clock::now();
    const double cpu_start = process_cpu_ms();
    std::memcpy(to.data(), from.data(), bytes);
    if (run == 0) continue;
    cpu.push_back(process_cpu_ms() - cpu_start);
    wall.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  return {median(wall), median(cpu)};
}

}  // namespace lungstream::bench
