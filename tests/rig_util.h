#pragma once
// Rendered rigs for the tests of seed 001's tasks (nonrigid, capture): a person seen by four
// ideal Kinects, and the rig's frames as the harness hands them on.

#include <string>
#include <vector>

#include "algorithms/frame.h"
#include "apps/truth/truth.h"
#include "sim/scenario.h"
#include "sim/simulator.h"
#include "tests/test_util.h"

namespace kinsim::testing {

/// Four ideal Kinects about the origin and a person doing `keys` while moving by `motion`, then
/// the objects `more` (YAML list items).
inline sim::Scenario Person(const std::string& keys, const std::string& motion, const std::string& more = "") {
  std::string yaml = "name: t\nfps: 30\nsensors:\n";
  const char* at[] = {"[1.6, -1.6, 2.2]", "[-1.6, -1.6, 2.2]", "[1.6, 1.6, 1.2]", "[-1.6, 1.6, 1.2]"};
  for (int k = 0; k < 4; ++k)
    yaml += "  - {name: k" + std::to_string(k) + ", noise: ideal, pose: {position: " + at[k] + ", look_at: [0, 0, 1]}}\n";
  yaml += "objects:\n  - {name: floor, class: background, shape: {plane: {size: [4, 4]}}, pose: {position: [0, 0, 0]}}\n"
          "  - name: person\n    class: human\n    shape: {human: {height: 1.75, keyframes: " + keys + "}}\n" + motion + more;
  return sim::ParseScenario(yaml, SourceDir() / "scenarios" / "t.yaml");
}

/// The rig's frame as rendered (the harness's frames): each sensor's depth (and colour, when
/// rendered) at its true pose.
inline algorithms::RigFrame RigOf(const sim::Scenario& s, const std::vector<sim::SensorFrame>& out, const sim::FrameTruth& truth) {
  algorithms::RigFrame rig = harness::RigOf(s);
  for (size_t k = 0; k < s.sensors.size(); ++k) {
    rig.sensors[k].depth_m = out[k].noisy.depth_m, rig.sensors[k].world_from_depth = truth.world_from_depth[k];
    if (!out[k].rgb.rgb.empty()) rig.sensors[k].rgb = out[k].rgb.rgb;
  }
  return rig;
}

}  // namespace kinsim::testing
