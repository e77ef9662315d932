#include "apps/soak.h"

#include <cmath>
#include <fstream>
#include <string>

#include "apps/paths.h"
#include "core/check.h"
#include "sim/simulator.h"

namespace kinsim::harness {
namespace {

// VmRSS and VmHWM of this process, MiB.
void Memory(double* rss, double* peak) {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) *rss = std::stod(line.substr(6)) / 1024.0;
    if (line.rfind("VmHWM:", 0) == 0) *peak = std::stod(line.substr(6)) / 1024.0;
  }
}

}  // namespace

void SoakOptions::Check() const {
  KINSIM_THROW_UNLESS(sample_every >= 1, "--every: expected an integer >= 1 (got ", sample_every, ")");
  KINSIM_THROW_UNLESS(frames >= 2 * sample_every && frames <= 10'000'000,
                      "--frames: expected at least twice --every and at most 10000000 (got ", frames, ")");
  KINSIM_THROW_UNLESS(max_growth >= 0 && max_growth <= 10, "--max-growth: expected a fraction in [0, 10] (got ",
                      max_growth, ")");
}

SoakResult RunSoak(const SoakOptions& options) {
  options.Check();
  const sim::Scenario scenario = LoadNamedScenario(options.scenario);
  sim::Simulator sim(scenario);
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> frames;
  SoakResult result;
  double sum2 = 0;
  size_t n = 0;
  for (int f = 1; f <= options.frames; ++f) {
    // Frame times wrap around the scenario so that the motion goes on.
    sim.Render((f - 1) % scenario.frames, scenario.seed + static_cast<uint64_t>(f), &truth, &frames);
    for (const sim::SensorFrame& s : frames) {
      const float* ideal = s.ideal.depth_m.data();
      const float* noisy = s.noisy.depth_m.data();
      for (size_t i = 0; i < s.ideal.depth_m.size(); ++i)
        if (ideal[i] > 0.f && noisy[i] > 0.f) {
          sum2 += (noisy[i] - ideal[i]) * (noisy[i] - ideal[i]);
          ++n;
        }
    }
    if (f % options.sample_every == 0) {
      SoakSample s;
      s.frame = f;
      Memory(&s.rss_mib, &s.peak_mib);
      s.depth_rmse_m = n ? std::sqrt(sum2 / n) : 0;
      result.samples.push_back(s);
      sum2 = 0;
      n = 0;
    }
  }
  const double first = result.samples.front().peak_mib, last = result.samples.back().peak_mib;
  result.growth = (last - first) / first;
  result.flat = result.growth <= options.max_growth;
  return result;
}

}  // namespace kinsim::harness
