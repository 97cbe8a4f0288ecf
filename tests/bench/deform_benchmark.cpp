// CPU deformation per frame against a memcpy of the same bytes (the memory
// bandwidth floor), for the built-in lung at 100k, 1M and 4M vertices on 1 and
// 2 threads. Prints Google Benchmark's table, then the ratios.
//   lungstream_deform_benchmark [--benchmark_filter=...] [--benchmark_min_time=...]
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "lungstream/deform/deform.h"

namespace {

using namespace lungstream;

// One real model per size (built once: the precomputation is not what is timed).
std::shared_ptr<const deform::DeformationModel> model_for(std::size_t vertices) {
  static std::map<std::size_t, std::shared_ptr<const deform::DeformationModel>> cache;
  auto& slot = cache[vertices];
  if (!slot) {
    auto mesh = mesh::builtin_lung(vertices);
    if (!mesh) throw std::runtime_error(mesh.error().message);
    auto model = deform::build_model(*mesh);
    if (!model) throw std::runtime_error(model.error().message);
    slot = std::make_shared<const deform::DeformationModel>(std::move(model).value());
  }
  return slot;
}

void deform_frame(benchmark::State& state) {
  const auto model = model_for(std::size_t(state.range(0)));
  auto deformer = deform::make_cpu_deformer(model, unsigned(state.range(1)), {});
  if (!deformer) {
    state.SkipWithError(deformer.error().message.c_str());
    return;
  }
  std::vector<float> out(model->base.size());
  (*deformer)->deform(0.0, out);  // touch the pages once
  double s = 0;
  for (auto _ : state) {
    (*deformer)->deform(s, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
    s += 1.0;
    if (s > 500) s = 0;
  }
  state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(out.size() * sizeof(float)));
  state.counters["vertices"] = double(model->vertex_count());
}

void memcpy_frame(benchmark::State& state) {
  const std::size_t floats = model_for(std::size_t(state.range(0)))->base.size();
  std::vector<float> from(floats, 1.0f), to(floats, 0.0f);
  for (auto _ : state) {
    std::memcpy(to.data(), from.data(), floats * sizeof(float));
    benchmark::DoNotOptimize(to.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(floats * sizeof(float)));
}

constexpr std::int64_t kSizes[] = {100'000, 1'000'000, 4'000'000};

BENCHMARK(deform_frame)
    ->ArgNames({"vertices", "threads"})
    ->ArgsProduct({{kSizes[0], kSizes[1], kSizes[2]}, {1, 2}})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK(memcpy_frame)
    ->ArgNames({"vertices"})
    ->Args({kSizes[0]})
    ->Args({kSizes[1]})
    ->Args({kSizes[2]})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

// Keeps each run's time by name, to print the ratios at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    // With --benchmark_repetitions the median stands for the run.
    for (const Run& run : runs) {
      if (run.error_occurred) continue;
      const std::string name = run.run_name.str();
      if (run.run_type == Run::RT_Aggregate && run.aggregate_name == "median") {
        times[name] = run.GetAdjustedRealTime();
        medians.insert(name);
      } else if (run.run_type == Run::RT_Iteration && !medians.count(name)) {
        times[name] = run.GetAdjustedRealTime();
      }
    }
  }
  std::map<std::string, double> times;  // microseconds
  std::set<std::string> medians;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf("\n%10s %8s %14s %14s %8s\n", "vertices", "threads", "deform_us", "memcpy_us", "ratio");
  for (std::int64_t n : kSizes) {
    const auto copy = reporter.times.find("memcpy_frame/vertices:" + std::to_string(n) + "/real_time");
    for (int threads : {1, 2}) {
      const auto run = reporter.times.find("deform_frame/vertices:" + std::to_string(n) +
                                           "/threads:" + std::to_string(threads) + "/real_time");
      if (run == reporter.times.end() || copy == reporter.times.end()) continue;
      std::printf("%10lld %8d %14.1f %14.1f %8.2f\n", static_cast<long long>(n), threads, run->second,
                  copy->second, run->second / copy->second);
    }
  }
  std::printf("ratio = deformation time / memcpy of the output's bytes (12 per vertex) on one thread\n");
  benchmark::Shutdown();
  return 0;
}
