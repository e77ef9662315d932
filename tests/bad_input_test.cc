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

}  // namespace
}  // namespace kinsim
