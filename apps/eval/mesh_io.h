#pragma once
/// Meshes the evaluators write beside a report (fusion's, the pre-scan's parts).

#include <string>
#include <vector>

#include "algorithms/fusion/tsdf.h"

namespace kinsim::harness {

/// A binary little-endian PLY of a coloured mesh, world frame, m (as Open3D, MeshLab and the
/// BOP toolkit read): float x y z, uchar red green blue, faces as `list uchar int`.
std::string MeshPly(const algorithms::ColoredMesh& mesh);

/// The part of `mesh` on the vertices whose `keep` is set: those vertices (renumbered in order)
/// and the triangles all of whose corners are kept.
algorithms::ColoredMesh SubMesh(const algorithms::ColoredMesh& mesh, const std::vector<char>& keep);

}  // namespace kinsim::harness
