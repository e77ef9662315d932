#pragma once
/// `kinsim bench soak`: renders (and scores against the ideal depth) many frames of a small
/// scene in one process, sampling resident memory, to show that memory stays flat.

#include <string>
#include <vector>

namespace kinsim::harness {

struct SoakOptions {
  std::string scenario = "room_ball";  // scenario name or file
  int frames = 10000;                  // frames to render, >= 2 * sample_every
  int sample_every = 1000;             // frames between memory samples, >= 1
  double max_growth = 0.05;            // allowed RSS growth after the first sample (fraction)
  void Check() const;
};

struct SoakSample {
  int frame = 0;
  double rss_mib = 0;       // resident set size now
  double peak_mib = 0;      // peak resident set size so far (VmHWM)
  double depth_rmse_m = 0;  // RMSE of the noisy depth against the ideal over the last block
};

struct SoakResult {
  std::vector<SoakSample> samples;
  double growth = 0;  // (peak at the end - peak at the first sample) / peak at the first sample
  bool flat = false;  // growth <= max_growth
};

SoakResult RunSoak(const SoakOptions& options);

}  // namespace kinsim::harness
