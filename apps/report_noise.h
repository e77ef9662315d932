#pragma once
/// `kinsim report noise`: a sensor datasheet of the noise models, measured on rendered scenes
/// (walls at 0.8-4.0 m, a plane tilted 0-85 degrees, a floor, one and two Kinects), as a
/// Markdown table, gnuplot data files and PNG plots.

#include <filesystem>

namespace kinsim::harness {

struct NoiseReportOptions {
  std::filesystem::path out;  // output directory, created if missing
  int seeds = 3;              // frames per measurement, each with its own seed, >= 1
  void Check() const;
};

/// Writes DIR/noise_datasheet.md, DIR/*.dat and (with gnuplot) DIR/*.png. Returns the
/// Markdown text.
std::string WriteNoiseReport(const NoiseReportOptions& options);

}  // namespace kinsim::harness
