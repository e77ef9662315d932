#pragma once
/// `kinsim render`'s native dataset format (DESIGN.md "Output of kinsim render"):
///
///   DIR/complete.json                     written last: frame count, every file, checksums
///   DIR/scenario.yaml                     the scenario with the seed and frame count used
///   DIR/sensors.json                      intrinsics and poses of depth, RGB and projector
///   DIR/objects.json                      id, name, class, shape, diameter
///   DIR/<sensor>/depth/NNNNNN.png         uint16 mm, the sensor's noise model, 0 = no return
///   DIR/<sensor>/depth_ideal/NNNNNN.png   uint16 mm, noise-free
///   DIR/<sensor>/rgb/NNNNNN.png           8-bit colour from the RGB camera
///   DIR/<sensor>/labels/NNNNNN.png        uint16 instance id per depth pixel, 0 = none
///   DIR/<sensor>/rgb_labels/NNNNNN.png    uint16 instance id per RGB pixel, 0 = none
///   DIR/<sensor>/rgb_skin/NNNNNN.png      (a scenario with skin) 255 where the RGB pixel is skin
///   DIR/<sensor>/gt/NNNNNN.json           time, camera poses, per object pose and visibility
///   DIR/<sensor>/interference/NNNNNN.png  (statistical, several sensors) 255 where other
///                                         projectors made the pixel drop out
///   DIR/<sensor>/ir/NNNNNN.png            (speckle) 16-bit IR image
///   DIR/gt_mesh/<object>/NNNNNN.ply       (skinned, human) the frame's deformed mesh: binary PLY,
///                                         world x y z, nx ny nz, part per vertex; triangles
///
/// Every file is written to a temporary name and renamed into place.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "sim/scenario.h"
#include "sim/simulator.h"

namespace kinsim::sim {

/// What to do when the output directory already holds files.
enum class ExistingOutput {
  kRefuse,     // bad input: nothing is written
  kResume,     // continue an interrupted render of the same scenario (byte-identical result)
  kOverwrite,  // remove what a render writes (never other files) and start afresh
};

struct RenderOptions {
  std::filesystem::path out;            // output directory, created if missing
  ExistingOutput existing = ExistingOutput::kRefuse;
  std::optional<int> frames;            // overrides the scenario's frame count, >= 1
  std::optional<uint64_t> seed;         // overrides the scenario's seed
  SimOptions sim;
  /// Called after each frame with (frames done, frames in all); may be empty.
  std::function<void(int, int)> progress;

  /// Throws InputError naming the field when a value is out of range.
  void Check() const;
};

struct RenderSummary {
  int frames = 0;                       // frames rendered by this call
  int resumed_from = 0;                 // first frame rendered (after --resume, maybe > 0)
  bool already_complete = false;        // --resume found a finished dataset
  size_t files = 0;
  double seconds = 0;
};

/// Renders a scenario to `options.out` in the native format. The dataset is finished only
/// when DIR/complete.json exists: it lists every file with its size and FNV-1a 64 checksum,
/// and is written last. Throws InputError for a non-empty DIR without kResume/kOverwrite, or
/// a resume into a DIR holding another scenario.
RenderSummary RenderDataset(const Scenario& scenario, const RenderOptions& options);

/// PNG encodings: depth in metres to uint16 millimetres (rounded, 0 = no return, clamped at
/// 65535), labels as uint16, colour as 8-bit RGB.
std::string EncodeDepthPng(const Image<float>& depth_m);
std::string EncodeLabelPng(const Image<uint16_t>& label);
std::string EncodeRgbPng(const Image<Rgb8>& rgb);
std::string EncodeMaskPng(const Image<uint8_t>& mask);  // 0 / 255

}  // namespace kinsim::sim
