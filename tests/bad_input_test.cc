// The bad-input corpus (tests/data/bad): every broken scenario or mesh, run through the real
// kinsim binary, exits 2 with one line on stderr naming the file, the key path and the value,
// and leaves nothing under --out. Each file's first line says what the message must hold.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "core/atomic_file.h"
#include "tests/test_util.h"

namespace kinsim {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> Corpus() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(testing::SourceDir() / "tests/data/bad"))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

// Files that cannot carry their expectation in a comment.
const std::map<std::string, std::string> kExpectations = {
    {"empty_file.yaml", "(top level): a scenario must be a YAML map (got null)"},
    {"binary_file.yaml", "not a text file (holds NUL bytes)"},
};

class BadInput : public ::testing::TestWithParam<fs::path> {};

TEST_P(BadInput, ExitsTwoWithOneLineNamingWhereAndWritesNothing) {
  const fs::path file = GetParam();
  std::string expect;
  if (auto it = kExpectations.find(file.filename().string()); it != kExpectations.end()) {
    expect = it->second;
  } else {
    const std::string text = ReadFile(file);
    const std::string tag = "# expect: ";
    ASSERT_EQ(text.rfind(tag, 0), 0u) << file << " has no '# expect:' first line";
    expect = text.substr(tag.size(), text.find('\n') - tag.size());
  }
  testing::TempDir dir;
  const std::string cmd = std::string(KINSIM_BINARY) + " render " + file.string() + " --out " + (dir / "out").string() +
                          " >" + (dir / "stdout").string() + " 2>" + (dir / "stderr").string();
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal: " << cmd;
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string err = ReadFile(dir / "stderr");
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_EQ(err.rfind("kinsim: error: " + file.string() + ": ", 0), 0u) << err;
  EXPECT_NE(err.find(expect), std::string::npos) << "expected '" << expect << "' in " << err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(Corpus()),
                         [](const ::testing::TestParamInfo<fs::path>& info) { return info.param.stem().string(); });

// Broken invocations of run, regress and merge: exit 2, one line naming what, nothing written.
struct CliCase {
  const char* name;
  std::string args;  // {dir} is the case's temporary directory, {out} its --out
  std::string expect;
};

std::vector<CliCase> CliCases() {
  return {
      {"run_unknown_algorithm", "run wall --algorithms 'nothing.*' --out {out}", "--algorithms 'nothing.*' matches no registered algorithm"},
      {"run_unknown_scenario", "run no_such_scenario --out {out}", "no_such_scenario"},
      {"run_bad_suite_yaml", "run --suite {dir}/suites/broken.yaml --out {out}", "broken.yaml: YAML error"},
      {"run_suite_unknown_scenario", "run --suite {dir}/suites/missing.yaml --out {out}", "missing.yaml: scenarios[0]: no scenario 'nope'"},
      {"run_suite_not_a_list", "run --suite {dir}/suites/map.yaml --out {out}", "map.yaml: scenarios: expected a list"},
      {"run_unknown_task", "run {dir}/bad_task.yaml --out {out}", "bad_task.yaml: tasks: unknown task 'segment' (known: "},
      {"run_unknown_suite", "run --suite no_such_suite --out {out}", "unknown suite 'no_such_suite'"},
      {"run_zero_seeds", "run wall --seeds 0 --out {out}", "--seeds 0 must be in [1, 1000]"},
      {"run_bad_shard", "run wall --shard 3/2 --out {out}", "--shard '3/2' must be i/N"},
      {"run_shard_not_a_fraction", "run wall --shard two --out {out}", "--shard 'two' must be i/N"},
      {"run_unwritable_out", "run wall --out {dir}/a_file/out", "a_file/out': cannot create the directory"},
      {"run_set_string_for_number", "run wall --set planes.ransac:distance_threshold_m=abc --out {out}",
       "planes.ransac: option distance_threshold_m = 'abc' is not a number"},
      {"run_set_unknown_enum", "run wall --set planes.*:method=lmeds --out {out}",
       "planes.msac: option method = 'lmeds' is not one of ransac, msac"},
      {"run_set_unknown_stage", "run wall --set pipeline.envcap:stages=fastest --out {out}",
       "pipeline.envcap: option stages = 'fastest' is not one of seed, best"},
      {"run_set_out_of_range", "run wall --set planes.ransac:voxel_size_m=-1 --out {out}",
       "planes.ransac: option voxel_size_m = -1 must be > 0"},
      {"run_set_unknown_option", "run wall --set planes.ransac:no_such=1 --out {out}",
       "planes.ransac: unknown parameter 'no_such'"},
      {"run_set_malformed", "run wall --set planes.ransac --out {out}", "--set 'planes.ransac': expected GLOB:OPTION=VALUE"},
      {"regress_missing_baseline", "regress --suite ci --baseline {dir}/none.json --out {out}", "none.json': no such file"},
      {"regress_malformed_baseline", "regress --suite ci --baseline {dir}/broken.json --out {out}", "broken.json: not valid JSON"},
      {"regress_baseline_wrong_type", "regress --suite ci --baseline {dir}/wrong.json --out {out}", "wrong.json: [0].value: expected a finite number"},
      {"regress_spread_without_update", "regress --suite ci --spread-from {dir}/bad_shard/report.json --out {out}",
       "--spread-from is for --update"},
      {"regress_spread_missing", "regress --suite ci --update --baseline {out}/b.json --spread-from {dir}/none.json --out {out}",
       "--spread-from '"},
      {"regress_spread_malformed", "regress --suite ci --update --baseline {out}/b.json --spread-from {dir}/bad_shard/report.json --out {out}",
       "bad_shard/report.json: not valid JSON"},
      {"merge_missing_shard_dir", "merge {dir}/no_shard --out {out}", "no_shard/report.json"},
      {"merge_malformed_report", "merge {dir}/bad_shard --out {out}", "bad_shard/report.json: not valid JSON"},
  };
}

class BadCli : public ::testing::TestWithParam<CliCase> {};

std::string Replace(std::string s, const std::string& key, const std::string& value) {
  for (size_t at; (at = s.find(key)) != std::string::npos;) s.replace(at, key.size(), value);
  return s;
}

TEST_P(BadCli, ExitsTwoWithOneLineAndWritesNothing) {
  const CliCase& c = GetParam();
  testing::TempDir dir;
  testing::WriteText(dir / "suites/broken.yaml", "scenarios: [wall\n");
  testing::WriteText(dir / "suites/missing.yaml", "scenarios: [nope]\n");
  testing::WriteText(dir / "suites/map.yaml", "scenarios: {a: 1}\n");
  testing::WriteText(dir / "a_file", "not a directory\n");
  testing::WriteText(dir / "bad_task.yaml",
                     "name: bad_task\ntasks: [planes, segment]\nsensors:\n  - {name: k0, pose: {position: [0, 0, 1]}}\n");
  testing::WriteText(dir / "broken.json", "[{\"scenario\": ");
  testing::WriteText(dir / "wrong.json",
                     "[{\"scenario\": \"wall\", \"algorithm\": \"planes.ransac\", \"metric\": \"iou\", "
                     "\"value\": \"high\", \"direction\": \"higher\", \"tolerance\": 0}]");
  testing::WriteText(dir / "bad_shard/report.json", "{\"results\": [");
  const std::string args = Replace(Replace(c.args, "{out}", (dir / "out").string()), "{dir}", dir.path().string());
  const std::string cmd = std::string(KINSIM_BINARY) + " " + args + " >" + (dir / "stdout").string() + " 2>" +
                          (dir / "stderr").string();
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal: " << cmd;
  EXPECT_EQ(WEXITSTATUS(status), 2) << cmd;
  const std::string err = ReadFile(dir / "stderr");
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_EQ(err.rfind("kinsim: error: ", 0), 0u) << err;
  EXPECT_NE(err.find(c.expect), std::string::npos) << "expected '" << c.expect << "' in " << err;
  EXPECT_FALSE(fs::exists(dir / "out")) << cmd;
}

INSTANTIATE_TEST_SUITE_P(Invocations, BadCli, ::testing::ValuesIn(CliCases()),
                         [](const ::testing::TestParamInfo<CliCase>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace kinsim
