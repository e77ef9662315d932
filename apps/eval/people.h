#pragma once
/// The people and semi-static models of seed 001's tasks (nonrigid, capture) as their
/// evaluators start the variants on them: from the simulator's exact truth at the first frame.

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "algorithms/nonrigid/tracker.h"
#include "apps/truth/truth.h"
#include "metrics/metrics.h"
#include "sim/scenario.h"

namespace kinsim::harness {

inline bool IsSkinned(const sim::ObjectSpec& o) { return o.skin != nullptr; }

/// A person's reference from its true posed mesh (`at`, `normals`: PosedVertices), every
/// vertex, those on its surface (`topology`) flagged observed: a best case, since the paper's
/// reference is a fused scan in the open pose.
algorithms::BodyReference BodyReferenceOf(const std::vector<Eigen::Vector3f>& at, const std::vector<Eigen::Vector3f>& normals,
                                          const BodyTopology& topology);

/// Object o's true surface at `pose`, points `spacing_m` apart with their outward normals
/// (WorldSurface), as a reference: a semi-static model's, or the static background's.
algorithms::RigidReference SurfaceReferenceOf(const sim::ObjectSpec& o, const Eigen::Isometry3d& pose, float spacing_m);

/// A person's true surface as posed (`at`): points about `spacing_m` apart on the triangles
/// whose corners are all surface vertices, with their normals.
metrics::SurfaceSamples BodySurface(const std::vector<Eigen::Vector3f>& at, const BodyTopology& topology, float spacing_m);

}  // namespace kinsim::harness
