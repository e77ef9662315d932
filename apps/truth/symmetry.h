#pragma once
/// An object's symmetries, the truth that pose errors are measured up to.

#include <algorithm>
#include <vector>

#include <Eigen/Geometry>

#include "sim/scenario.h"

namespace kinsim::harness {

/// The rotations of an object onto itself (object frame) besides the identity: turns about
/// its z axis by 360/k degrees (k = 2, 3, 4, 6) and half turns about x and y that map its
/// surface within 5 mm (mean) of itself. `continuous` when it is symmetric about z at 45 and
/// 90 degrees both (a lamp): then yaw is unobservable altogether.
struct Symmetry {
  std::vector<Eigen::Matrix3d> rotations;
  bool continuous = false;
};

/// Points on each triangle (a, b, c) that `corner` gives (the corners' positions), about
/// `spacing_m` apart, its corners included, appended to `samples`; with `normals`, the
/// triangle's unit normal (by its winding) for each of them.
template <class Corners>
void SampleTriangles(size_t triangles, const Corners& corner, float spacing_m, std::vector<Eigen::Vector3f>* samples,
                     std::vector<Eigen::Vector3f>* normals) {
  for (size_t t = 0; t < triangles; ++t) {
    Eigen::Vector3f a, b, c;
    corner(t, &a, &b, &c);
    const int n = std::clamp(static_cast<int>(std::max((b - a).norm(), (c - a).norm()) / spacing_m), 1, 400);
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n - i; ++j) samples->push_back(a + (b - a) * (float(i) / n) + (c - a) * (float(j) / n));
    if (normals) normals->resize(samples->size(), (b - a).cross(c - a).normalized());
  }
}

/// Points on every triangle of an object's mesh (object frame), about `spacing_m` apart, its
/// vertices included; with `normals`, each point's triangle's unit normal (by its winding,
/// outward on a closed mesh) there too.
std::vector<Eigen::Vector3f> SurfaceSamples(const sim::ObjectSpec& o, float spacing_m,
                                            std::vector<Eigen::Vector3f>* normals = nullptr);

/// Whether the non-rigid task tracks object `o` as a semi-static model (seed 001's Eq. 1):
/// every object with a mesh but the background and the skinned people.
bool IsSemiStatic(const sim::ObjectSpec& o);
/// How far apart a semi-static model's reference points are (m).
constexpr float kSemiStaticSpacingM = 0.02f;

/// SurfaceSamples with normals at `world_from_object`, without a degenerate triangle's points
/// (no normal): a semi-static model's reference as the non-rigid task starts it.
void WorldSurface(const sim::ObjectSpec& o, float spacing_m, const Eigen::Isometry3d& world_from_object,
                  std::vector<Eigen::Vector3d>* points, std::vector<Eigen::Vector3d>* normals);

/// The object's symmetries from its whole surface (a template, seen from above, lacks its
/// underside, and a box stood on its end is the same box either way up).
Symmetry SymmetryOf(const sim::ObjectSpec& object);

/// Rotation error (deg) up to the template's symmetries: the tilt of z alone for a continuous
/// one, else the least geodesic error over the symmetric rotations.
double SymmetricRotationErrorDeg(const Eigen::Matrix3d& est, const Eigen::Matrix3d& gt, const Symmetry& s);

}  // namespace kinsim::harness
