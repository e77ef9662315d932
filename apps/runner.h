#pragma once
/// `kinsim run`: render each scenario's frames once per seed, stream them through every
/// selected variant whose task the scenario has ground truth for, score, and report.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "algorithms/registry.h"
#include "reports/report.h"

namespace kinsim::harness {

struct RunOptions {
  std::vector<std::filesystem::path> scenarios;  // scenario files, in order
  std::string suite;                             // name for the reports ("" for loose scenarios)
  std::string algorithms = "*";                  // glob over variant names
  int seeds = 1;                                 // seeds per scenario: its seed, seed + 1, ..., >= 1
  int shard_index = 1;                           // this shard, 1..shard_count
  int shard_count = 1;                           // jobs (scenario x seed) j with j % count == index - 1
  std::optional<int> frames;                     // overrides every scenario's frame count, >= 1
  std::filesystem::path out;                     // report directory, created
  bool images = true;                            // RGB, depth, error and overlay PNGs
  bool quiet = false;                            // no progress lines
  /// Option settings "GLOB:OPTION=VALUE" (kinsim run --set): OPTION of every variant matching
  /// GLOB, a number or a name; the report's params show them.
  std::vector<std::string> settings;
  void Check() const;                            // throws InputError
};

/// The registry with `settings` ("GLOB:OPTION=VALUE") applied. Throws InputError for a malformed
/// setting, a glob that matches nothing, or a value a matching variant rejects.
algorithms::Registry WithSettings(const algorithms::Registry& registry, const std::vector<std::string>& settings);

/// Parses "i/N" (1 <= i <= N). Throws InputError.
void ParseShard(const std::string& text, int* index, int* count);

/// Runs and returns the report (not yet written). Validates everything first: bad scenarios,
/// a glob that matches nothing or an unwritable --out throw InputError before any work.
reports::Report RunSuite(const RunOptions& options, const algorithms::Registry& registry);

/// Runs and writes report.json, .md, .html and junit.xml into options.out.
reports::Report RunAndWrite(const RunOptions& options, const algorithms::Registry& registry);

/// Merges shard report directories into `out`: the same report an unsharded run writes
/// (timings aside). Throws InputError for missing, malformed, mismatched or incomplete shards.
reports::Report MergeShards(const std::vector<std::filesystem::path>& shard_dirs, const std::filesystem::path& out);

/// The scenario files of targets (scenario names, files or suite names); the suite name
/// for the report is set when the only target is a suite.
std::vector<std::filesystem::path> ResolveTargets(const std::vector<std::string>& targets,
                                                  const std::string& default_suite,
                                                  std::string* suite_name);

/// Checks that `dir` can be created and written. Throws InputError naming it.
void CheckWritableDir(const std::filesystem::path& dir, const std::string& what);

/// The source tree's git SHA, or "unknown".
std::string GitSha();

}  // namespace kinsim::harness
