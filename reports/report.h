#pragma once
/// The results of a run and their writers: report.json (DESIGN.md's stable keys), report.md,
/// report.html (tables, images, plots) and junit.xml; reading report.json back for merging.

#include <filesystem>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "metrics/metrics.h"

namespace kinsim::reports {

/// One algorithm on one scenario at one seed.
struct Result {
  std::string scenario;
  int seed_index = 0;  // 0..seeds-1
  uint64_t seed = 0;   // the seed the frames were rendered with
  std::string algorithm;
  std::string task;
  std::map<std::string, std::variant<double, std::string>> params;  // a number, or an enum's name
  std::map<std::string, double> metrics;  // NaN: undefined (written as null)
  std::map<std::string, std::vector<double>> per_frame;
  // METRICS.md: per-object values, by scenario object name, then metric (omitted when empty).
  std::map<std::string, std::map<std::string, double>> per_object;
  double median_ms = 0, p95_ms = 0;  // the algorithm's time per frame
  std::string error;                 // set when the algorithm threw; metrics are then empty
};

/// A metric of one (scenario, algorithm) over its seeds.
struct Stat {
  double mean = 0, std = 0;  // over the seeds where it is defined; std is the sample deviation
  int n = 0;                 // seeds where it is defined
};
struct Aggregate {
  std::string scenario, algorithm, task;
  std::map<std::string, Stat> metrics;
  double median_ms = 0;
};

/// An image or plot the HTML shows, relative to the report directory.
struct Figure {
  std::string scenario;
  std::string caption;
  std::string path;
};

struct Report {
  std::string kinsim_version;
  std::string git_sha;
  /// What the numbers may depend on beyond the build: the CPU, Embree's kernels, glibc's
  /// tunables (README, Reliability). Empty in reports from before it was recorded.
  std::string machine;
  std::string suite;
  std::vector<std::string> scenarios;  // in suite order
  /// Per scenario, what its algorithms were given, each input's best case marked "(best case)"
  /// (an exact accelerometer, noise-free templates, ...), so a score says what it measures.
  std::map<std::string, std::vector<std::string>> inputs;
  int seeds = 1;
  std::string shard;  // "i/N", empty for a whole run
  std::vector<Result> results;  // ordered by scenario (suite order), seed, algorithm
  std::vector<Figure> figures;
  // Where the time went, over the whole run (ms).
  double render_ms = 0, algorithms_ms = 0, harness_ms = 0, wall_ms = 0;
  int frames = 0;
};

/// Means and spreads over seeds, in result order.
std::vector<Aggregate> Aggregates(const Report& report);

/// Sorts results into the canonical order (scenario in suite order, seed, algorithm).
void SortResults(Report* report);

std::string ToJson(const Report& report);
/// Parses report.json. Throws InputError naming `where` and the bad field.
Report FromJson(const std::string& text, const std::string& where);

/// A metric key's direction and whether the gate compares it. The harness answers from its
/// task specs (apps/tasks.h); this layer does not know the tasks.
struct MetricInfo {
  metrics::Direction direction = metrics::Direction::kLower;
  bool gated = true;
};
using MetricInfoOf = MetricInfo (*)(const std::string& task, const std::string& key);

std::string ToMarkdown(const Report& report, MetricInfoOf info);
/// report.html for a report in `dir`: figures that do not exist there are left out.
std::string ToHtml(const Report& report, const std::filesystem::path& dir, MetricInfoOf info);

/// One JUnit test case of a report or a regression check.
struct Check {
  std::string classname;  // scenario.algorithm
  std::string name;       // metric
  bool failed = false;
  std::string message;
};
std::string ToJunit(const std::string& suite_name, const std::vector<Check>& checks, double seconds);
/// The checks of a plain run: one per scenario x algorithm x gated metric; a failure when the
/// algorithm threw or a gated metric is undefined while it has ground truth.
std::vector<Check> RunChecks(const Report& report, MetricInfoOf info);

/// Writes report.json, report.md, report.html and junit.xml into `dir` (atomically each).
void WriteReport(const Report& report, const std::filesystem::path& dir, MetricInfoOf info);

// report.json follows reports/report.schema.json (checked by tests/harness_test.cc).

}  // namespace kinsim::reports
