// Registration costs on one thread: the paired-point fit of the built-in
// lung's ten landmarks (with its leave-one-out outlier check), and ICP of a
// 20k-point one-sided cloud (sigma 0.5 mm, 5% outliers) to the 100k-vertex
// lung from 10 degrees and 20 mm off, the k-d tree's construction included.
//   lungstream_registration_benchmark [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include "lung_cloud.h"
#include "lungstream/mesh/landmarks.h"

namespace {

using namespace lungstream;

void fiducial_registration(benchmark::State& state) {
  const auto lung = mesh::builtin_lung(100'000);
  std::vector<sdk::Fiducial> model, world;
  for (const mesh::Landmark& l : mesh::lung_landmarks(lung->positions)) {
    model.push_back({l.name, l.position_mm});
    sdk::Point3 w = sdk::lung_cloud::truth().apply(l.position_mm);
    w[0] += 0.5;  // not exact, so the fit does its full work
    world.push_back({l.name, w});
  }
  for (auto _ : state) benchmark::DoNotOptimize(sdk::register_fiducials(model, world));
}
BENCHMARK(fiducial_registration)->Unit(benchmark::kMicrosecond);

void icp(benchmark::State& state) {
  const auto lung = mesh::builtin_lung(static_cast<std::size_t>(state.range(0)));
  const sdk::RigidTransform truth = sdk::lung_cloud::truth();
  const auto cloud =
      sdk::lung_cloud::anterior_cloud(*lung, truth, static_cast<std::size_t>(state.range(1)), 0.5, 0.05);
  const sdk::SurfaceModel model{lung->positions, lung->indices};
  std::size_t iterations = 0;
  for (auto _ : state) {
    auto fit = sdk::refine_on_surface(model, cloud, sdk::lung_cloud::perturbed(truth));
    if (!fit) {
      state.SkipWithError(fit.error().message.c_str());
      return;
    }
    iterations = fit->iterations;
  }
  state.counters["icp_iterations"] = static_cast<double>(iterations);
}
BENCHMARK(icp)->Args({100'000, 20'000})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
