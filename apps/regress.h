#pragma once
/// `kinsim regress`: run a suite over several seeds and compare every gated metric of every
/// seed with a committed baseline. A rerun gives the same numbers (same scenario and seed, any
/// thread count, any AVX2 + FMA x86-64 machine), so the tolerance is a last-digit margin, not
/// the spread over seeds: any real change in the worse direction fails.

#include <filesystem>
#include <string>
#include <vector>

#include "apps/runner.h"
#include "metrics/metrics.h"
#include "reports/report.h"

namespace kinsim::harness {

/// DESIGN.md's baseline entry, with the value of each seed.
struct BaselineEntry {
  std::string scenario, algorithm, metric;
  double value = 0;  // the mean over the seeds it is defined on (shown; the seeds are gated)
  metrics::Direction direction = metrics::Direction::kLower;
  double tolerance = 0;  // allowed change of a seed's value in the worse direction, >= 0
  /// Per seed index; NaN where the metric was not defined (no object found, no success).
  /// Coverage: a seed that had a value must keep one.
  std::vector<double> seeds;
  /// Why the tolerance is wider than the drift (the spread measured across builds), or empty.
  std::string note;
};

/// The tolerance of a value: what reruns on other machines and text round trips may move
/// (measured: nothing), kRelativeDrift of it plus kAbsoluteDrift.
constexpr double kRelativeDrift = 1e-6;
constexpr double kAbsoluteDrift = 1e-9;
double DriftTolerance(const std::vector<double>& seeds);

/// Reads a baseline (a JSON list). Throws InputError naming the file, the entry and the field.
std::vector<BaselineEntry> LoadBaseline(const std::filesystem::path& file);
std::string BaselineToJson(const std::vector<BaselineEntry>& entries);

/// Baseline entries of every gated metric of the report defined on at least one seed, except
/// those at their floor (AtItsFloor: they cannot regress): each seed's value, their mean, the
/// DriftTolerance.
std::vector<BaselineEntry> BaselineFromReport(const reports::Report& report);

/// Widens each entry's tolerance to cover `other`, a report of the same suite and seeds from
/// another build or instruction set (e.g. Embree's SSE4.2 kernels and glibc's non-FMA maths,
/// as on a CPU without AVX2 and FMA): where a seed's value there differs by more than the
/// tolerance, the tolerance becomes the drift plus twice the largest difference, and the note
/// says so with `label`. Returns how many entries it widened. Throws InputError if `other`
/// has another number of seeds, or gives a value on a seed where the entry has none, or none
/// where it has one (coverage must not depend on the build).
int WidenBySpread(std::vector<BaselineEntry>* entries, const reports::Report& other, const std::string& label);

/// An entry that can never regress: a higher-is-better metric at its spec's floor (MetricSpec::
/// floor: 0 for a success rate, none for MOTA). Counted in the summary.
bool AtItsFloor(const BaselineEntry& e);

struct Verdict {
  enum class Kind { kOk, kRegressed, kImproved, kMissing };
  BaselineEntry entry;
  double now = 0;    // the mean over the seeds defined now
  double delta = 0;  // now - baseline, of the means
  double worst = 0;  // the largest change of one seed in the worse direction (<= 0: none worse)
  std::string why;   // which seed moved, or what is missing
  Kind kind = Kind::kOk;
};
std::vector<Verdict> Compare(const std::vector<BaselineEntry>& baseline, const reports::Report& report);

struct RegressOptions {
  RunOptions run;                   // suite, seeds, out
  std::filesystem::path baseline;   // baseline file
  bool update = false;              // rewrite the baseline from this run
  /// With update: reports (report.json) of the same suite and seeds from other builds or
  /// instruction sets, whose spread widens the tolerances it exceeds (WidenBySpread).
  std::vector<std::filesystem::path> spread_from;
};

/// Runs, compares, prints the table to stdout, writes the run's reports plus regress.md and a
/// junit.xml of the comparison into run.out. Returns the exit code: 0, or 1 on a regression.
/// Throws InputError for a malformed or (without update) missing baseline, before running.
int Regress(const RegressOptions& options, const algorithms::Registry& registry);

}  // namespace kinsim::harness
