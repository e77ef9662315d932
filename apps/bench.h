#pragma once
/// `kinsim bench`: timings measured in one process, each against a reference measured in the
/// same run, printed as a table and written in DESIGN.md's bench JSON.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace kinsim::harness {

struct BenchResult {
  std::string name;
  double ms_per_frame = 0;
  double fps = 0;
  std::string reference;      // empty when none
  double ratio_to_reference = 0;
  std::string note;
};

struct BenchOptions {
  double seconds_per_case = 2.0;  // measuring time per benchmark, s, > 0
  void Check() const;
};

/// Runs the render benchmarks on the bundled room_ball and room_10k scenarios.
std::vector<BenchResult> RunRenderBench(const BenchOptions& options);

/// Runs the algorithm benchmarks: seed 000's stages on room_ball (statistical noise) and seed
/// 003's pose estimation on triangle_planar (3 DOF) and pose_objects (6 DOF).
std::vector<BenchResult> RunPipelineBench(const BenchOptions& options);

/// Runs the fusion benchmarks: TSDF integration of room_ball's frames and room_10k's rig, and
/// marching cubes, against render.ideal measured in the same run.
std::vector<BenchResult> RunFusionBench(const BenchOptions& options);

/// Runs the non-rigid tracking benchmark: a frame of nonrigid.unified on fold_arms_ideal's ten
/// Kinects, against fusing the same frame's maps whole.
std::vector<BenchResult> RunNonrigidBench(const BenchOptions& options);

/// Runs seed 002's human-cue benchmarks on sofa_wave_low at 128 x 128 and 640 x 480: skin,
/// skin + tracking + periodicity per frame, and one colour segmentation, each against the colour
/// camera's render of the same size.
std::vector<BenchResult> RunHumanCuesBench(const BenchOptions& options);

/// Prints the table to stdout and, when `json` is set, writes the bench JSON there.
void ReportBench(const std::vector<BenchResult>& results, const std::optional<std::filesystem::path>& json);

}  // namespace kinsim::harness
