#pragma once
/// Task `pipeline`: a whole system on a sequence, stage variants composed by name. Seed 000's
/// environment capture: at start-up the background planes, the stationary objects and their
/// registration against the template database; then, every frame, dynamic detection and
/// tracking with 3D positions. The result is a scene description.

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "algorithms/frame.h"
#include "algorithms/planes.h"
#include "algorithms/registry.h"
#include "algorithms/templates.h"
#include "algorithms/track.h"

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
  int min_cluster_points = 200;      // smaller clusters are not registered, >= 10
  double min_fitness = 0.55;         // a registration below is not a database object, [0, 1]
  double min_extent = 0.4;           // ... nor one of a cluster spanning less of the template's diameter, [0, 1]
  double max_see_through = 0.2;      // ... nor one where the sensor sees 5 cm behind more of the template's seen
                                     // points, or more of its points lie 5 cm behind a background plane, [0, 1]
  double merge_distance_m = 0.03;    // a cluster lying within this of a registered template joins it (m), > 0
  double merge_fraction = 0.7;       // ... with at least this fraction of its points, (0, 1]
  int align_px = 0;                  // a registered template's silhouette moves this far across the image onto
                                     // its pixels (px; 0 off), [0, 20]
  double reclaim_distance_m = 0.01;  // pixels no segment holds this near a registered template (or a depth step)
                                     // join it (m), >= 0
  double reclaim_silhouette_steps = 1;  // ... or, on its silhouette, this many depth steps, >= 1
  int trim_edge_px = 2;              // pixels this near a farther surface, off a registered template, are dropped, [0, 8]
  double group_distance_m = 0.1;     // clusters failing alone, placed this close on one template, are registered
                                     // together (m), >= 0
  int max_tracks = 2;                // dynamic objects followed at once, >= 1
  int stages = 0;                    // 0: the seed's stage variants; 1: the best of ours (set by the variant)

  std::vector<ParamField> Fields();
  void Check() const;
};

void RegisterPipeline(Registry& registry);

}  // namespace kinsim::algorithms
