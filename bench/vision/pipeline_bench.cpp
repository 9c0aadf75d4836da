// Both profiles on the same constructed scenes (2K RGB + 224x172 ToF), in one
// run: per-stage median and p95, the total, and the paper / fast ratio.
// Google Benchmark times the whole detection; the stage table follows it.

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "synthetic_scene.hpp"
#include <benchmark/benchmark.h>

#include "binpick/vision/pipeline.hpp"

namespace {

using namespace binpick;
using namespace binpick::vision;

const std::vector<testing::Scene>& scenes() {
  static const std::vector<testing::Scene> all = [] {
    std::vector<testing::Scene> out;
    for (const auto& name : testing::scene_names()) out.push_back(testing::make_scene(name, 7));
    return out;
  }();
  return all;
}

/// Stage -> every time measured, per profile.
std::map<std::string, std::map<std::string, std::vector<double>>> g_stage_ms;
std::map<std::string, std::vector<std::string>> g_stage_order;

void run_profile(benchmark::State& state, const std::string& profile) {
  PerceptionOptions options;
  options.profile = profile;
  // Each profile as configured: paper with its auto-Canny segmenter, fast without one. The
  // scenes share the test cell's calibration, so one pipeline serves them all.
  const Pipeline pipeline(options, scenes().front().calibration);
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t s = k++ % scenes().size();
    const DetectionResult result = pipeline.detect(scenes()[s].frames);
    benchmark::DoNotOptimize(result.candidates.data());
    auto& order = g_stage_order[profile];
    for (const auto& [stage, ms] : result.timing_ms) {
      auto& samples = g_stage_ms[profile][stage];
      if (samples.empty()) order.push_back(stage);  // the first time this stage is seen
      samples.push_back(ms);
    }
  }
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

void BM_Fast(benchmark::State& state) { run_profile(state, "fast"); }
void BM_Paper(benchmark::State& state) { run_profile(state, "paper"); }
BENCHMARK(BM_Fast)->Unit(benchmark::kMillisecond)->Iterations(250);
BENCHMARK(BM_Paper)->Unit(benchmark::kMillisecond)->Iterations(25);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::printf("\nPer-stage time (ms) over the scenes single, adjacent, stacked, tilted, cluttered:\n");
  for (const std::string profile : {"fast", "paper"}) {
    std::printf("%-6s %-16s %8s %8s\n", profile.c_str(), "stage", "median", "p95");
    for (const auto& stage : g_stage_order[profile]) {
      const auto& samples = g_stage_ms[profile][stage];
      std::printf("%-6s %-16s %8.2f %8.2f\n", "", stage.c_str(), percentile(samples, 0.5), percentile(samples, 0.95));
    }
  }
  const double fast = percentile(g_stage_ms["fast"]["total"], 0.5);
  const double paper = percentile(g_stage_ms["paper"]["total"], 0.5);
  if (fast > 0.0)
    std::printf("\nmedian total: fast %.2f ms, paper %.2f ms, paper / fast = %.1fx\n", fast, paper, paper / fast);
  return 0;
}
