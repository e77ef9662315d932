#pragma once
/// Task `pipeline`: a whole system on a sequence, stage variants composed by name. Seed 000's
/// environment capture: at start-up the background planes, the stationary objects and their
/// registration against the template database; then, every frame, dynamic detection and
/// tracking with 3D positions. The result is a scene description.

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "algorithms/frame.h"
#include "algorithms/planes/planes.h"
#include "algorithms/registry.h"
#include "algorithms/templates.h"
#include "algorithms/track/track.h"

namespace kinsim::algorithms {

/// A stationary object of the scene: its segment (clusters merged when they are one
/// template) and, when registered, its template and pose.
struct SceneObject {
  std::vector<int> pixels;          // depth pixels of the start-up frame, ascending
  int clusters = 1;                 // clusters merged into it
  int template_index = -1;          // into the database; -1: not registered
  Eigen::Isometry3d camera_from_object = Eigen::Isometry3d::Identity();
  double fitness = 0;
};

/// A dynamic object followed from frame to frame.
struct SceneTrack {
  int id = 0;          // stable while the track lives
  TrackState state;    // this frame
};

struct SceneDescription {
  std::vector<Plane> planes;         // start-up frame
  std::vector<SceneObject> objects;  // start-up frame
  std::vector<SceneTrack> tracks;    // the latest frame's live tracks
};

class ScenePipeline : public Algorithm {
 public:
  static constexpr const char* kTask = "pipeline";
  virtual void SetTemplates(const TemplateDatabase& database) = 0;
  /// The first call is the start-up frame; every call runs the per-frame path.
  virtual const SceneDescription& Frame(const RgbdFrame& frame) = 0;
};

struct EnvCapOptions {
  int min_cluster_points = 200;
  double min_fitness = 0.55;
  double min_extent = 0.4;
  double max_see_through = 0.2;
                                     // points, or more of its points lie 5 cm behind a background plane, [0, 1]
  double merge_distance_m = 0.03;
  double merge_fraction = 0.7;
  int align_px = 0;
                                     // its pixels (px; 0 off), [0, 20]
  double reclaim_distance_m = 0.01;
                                     // join it (m), >= 0
  double reclaim_silhouette_steps = 1;
  int trim_edge_px = 2;
  double group_distance_m = 0.1;
                                     // together (m), >= 0
  int max_tracks = 2;
  double duplicate_overlap = 0.5;
  int stages = 0;

  std::vector<ParamField> Fields();  // each option once: name, doc, range
  void Check() const;  // what ties options together (ranges are the fields')
};

void RegisterPipeline(Registry& registry);

}  // namespace kinsim::algorithms
