#pragma once
/// Finding scenarios and suites by name: the bundled `scenarios/` folder (or $KINSIM_SCENARIOS).

#include <filesystem>
#include <string>
#include <vector>

#include "sim/scenario.h"

namespace kinsim::harness {

/// The scenarios folder: $KINSIM_SCENARIOS if set, else the source tree's.
std::filesystem::path ScenarioDir();

/// A scenario file from a path, or from a name in ScenarioDir(). Throws InputError.
std::filesystem::path ResolveScenario(const std::string& name_or_path);

/// Loads a scenario by name or path; the bundled folder is an allowed mesh root, as are
/// `extra_mesh_roots`. Throws InputError.
sim::Scenario LoadNamedScenario(const std::string& name_or_path,
                                const std::vector<std::filesystem::path>& extra_mesh_roots = {});

/// The scenario files of a suite (scenarios/suites/NAME.yaml, or a path), in its order.
std::vector<std::filesystem::path> SuiteScenarios(const std::string& name_or_path);

/// Every scenario file directly in ScenarioDir(), sorted by name.
std::vector<std::filesystem::path> ListScenarioFiles();

}  // namespace kinsim::harness
