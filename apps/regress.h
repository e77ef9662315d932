#pragma once
/// `kinsim regress`: run a suite over several seeds and compare every gated metric with a
/// committed baseline; tolerances are the spread over seeds.

#include <filesystem>
#include <string>
#include <vector>

#include "apps/runner.h"
#include "metrics/metrics.h"
#include "reports/report.h"

namespace kinsim::harness {

/// DESIGN.md's baseline entry.
struct BaselineEntry {
  std::string scenario, algorithm, metric;
  double value = 0;
  metrics::Direction direction = metrics::Direction::kLower;
  double tolerance = 0;  // allowed change in the worse direction, >= 0
};

/// Reads a baseline (a JSON list). Throws InputError naming the file, the entry and the field.
std::vector<BaselineEntry> LoadBaseline(const std::filesystem::path& file);
std::string BaselineToJson(const std::vector<BaselineEntry>& entries);

/// Baseline entries of every gated metric of the report: the mean over seeds, and a
/// tolerance of 3 sample standard deviations over seeds, floored at 0.1 % of the value
/// (plus 1e-6) so that a last-bit difference across CPUs is not a regression.
std::vector<BaselineEntry> BaselineFromReport(const reports::Report& report);

struct Verdict {
  enum class Kind { kOk, kRegressed, kImproved, kMissing };
  BaselineEntry entry;
  double now = 0;
  double delta = 0;  // now - baseline
  Kind kind = Kind::kOk;
};
std::vector<Verdict> Compare(const std::vector<BaselineEntry>& baseline, const reports::Report& report);

struct RegressOptions {
  RunOptions run;                   // suite, seeds, out
  std::filesystem::path baseline;   // baseline file
  bool update = false;              // rewrite the baseline from this run
};

/// Runs, compares, prints the table to stdout, writes the run's reports plus regress.md and a
/// junit.xml of the comparison into run.out. Returns the exit code: 0, or 1 on a regression.
/// Throws InputError for a malformed or (without update) missing baseline, before running.
int Regress(const RegressOptions& options, const algorithms::Registry& registry);

}  // namespace kinsim::harness
