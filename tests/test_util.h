#pragma once
// Helpers shared by the tests: temporary directories and scenarios written from text.

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <string>

#include "sim/scenario.h"

namespace kinsim::testing {

/// A fresh directory under the system temp dir, removed with its contents at scope exit.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    path_ = std::filesystem::temp_directory_path() /
            ("kinsim_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

inline std::filesystem::path SourceDir() { return KINSIM_SOURCE_DIR; }

/// A one-sensor scenario: the sensor at (0, 0, 1) looking along +y, then `objects` (YAML list
/// items, indented by two spaces) and `sensor_extra` lines inside the sensor.
inline std::string OneSensorScenario(const std::string& objects, const std::string& sensor_extra = "") {
  return "name: t\nframes: 1\nsensors:\n  - name: k0\n    noise: ideal\n"
         "    pose: {position: [0, 0, 1], look_at: [0, 3, 1]}\n" +
         sensor_extra + "objects:\n" + objects;
}

/// A wall (box front face at y = distance) as a YAML object item.
inline std::string WallAt(double distance, const std::string& name = "wall") {
  return "  - {name: " + name + ", class: background, shape: {box: {size: [40, 0.1, 30]}}, pose: {position: [0, " +
         std::to_string(distance + 0.05) + ", 1]}}\n";
}

/// Parses scenario text as if it were the file `dir/name.yaml` (meshes resolve from dir).
inline sim::Scenario Parse(const std::string& yaml,
                           const std::filesystem::path& dir = SourceDir() / "tests" / "data",
                           const std::string& name = "t") {
  return sim::ParseScenario(yaml, dir / (name + ".yaml"));
}

}  // namespace kinsim::testing
