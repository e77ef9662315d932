#include "apps/paths.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdlib>

#include "core/check.h"

namespace kinsim::harness {
namespace fs = std::filesystem;

fs::path ScenarioDir() {
  if (const char* env = std::getenv("KINSIM_SCENARIOS"); env != nullptr && *env != '\0') return env;
  return KINSIM_SCENARIO_DIR;
}

fs::path ResolveScenario(const std::string& name_or_path) {
  std::error_code ec;
  const fs::path as_path(name_or_path);
  if (fs::exists(as_path, ec) || as_path.extension() == ".yaml" || name_or_path.find('/') != std::string::npos)
    return as_path;
  const fs::path bundled = ScenarioDir() / (name_or_path + ".yaml");
  KINSIM_THROW_UNLESS(fs::exists(bundled, ec), "unknown scenario '", name_or_path,
                      "' (not a file, and not in ", ScenarioDir().string(), "; see kinsim list scenarios)");
  return bundled;
}

sim::Scenario LoadNamedScenario(const std::string& name_or_path, const std::vector<fs::path>& extra_mesh_roots) {
  sim::LoadOptions options;
  options.extra_roots = extra_mesh_roots;
  options.extra_roots.push_back(ScenarioDir());
  return sim::LoadScenario(ResolveScenario(name_or_path), options);
}

std::vector<fs::path> SuiteScenarios(const std::string& name_or_path) {
  std::error_code ec;
  fs::path file(name_or_path);
  if (!fs::exists(file, ec)) file = ScenarioDir() / "suites" / (name_or_path + ".yaml");
  KINSIM_THROW_UNLESS(fs::exists(file, ec), "unknown suite '", name_or_path, "' (no file ", file.string(), ")");
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw InputError(file.string() + ": YAML error: " + e.msg);
  }
  KINSIM_THROW_UNLESS(root.IsMap() && root["scenarios"].IsSequence(), file.string(),
                      ": scenarios: expected a list of scenario names");
  std::vector<fs::path> out;
  for (size_t i = 0; i < root["scenarios"].size(); ++i) {
    const YAML::Node n = root["scenarios"][i];
    KINSIM_THROW_UNLESS(n.IsScalar(), file.string(), ": scenarios[", i, "]: expected a scenario name");
    fs::path p = n.Scalar();
    if (p.is_relative() && p.extension() != ".yaml") p = ScenarioDir() / (n.Scalar() + ".yaml");
    else if (p.is_relative()) p = file.parent_path() / p;
    KINSIM_THROW_UNLESS(fs::exists(p, ec), file.string(), ": scenarios[", i, "]: no scenario '", n.Scalar(), "'");
    out.push_back(p);
  }
  return out;
}

std::vector<fs::path> ListScenarioFiles() {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(ScenarioDir(), ec))
    if (entry.is_regular_file() && entry.path().extension() == ".yaml") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace kinsim::harness
