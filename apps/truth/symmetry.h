#pragma once
/// An object's symmetries, the truth that pose errors are measured up to.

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

/// Points on every triangle of an object's mesh (object frame), about `spacing_m` apart, its
/// vertices included.
std::vector<Eigen::Vector3f> SurfaceSamples(const sim::ObjectSpec& o, float spacing_m);

/// The object's symmetries from its whole surface (a template, seen from above, lacks its
/// underside, and a box stood on its end is the same box either way up).
Symmetry SymmetryOf(const sim::ObjectSpec& object);

/// Rotation error (deg) up to the template's symmetries: the tilt of z alone for a continuous
/// one, else the least geodesic error over the symmetric rotations.
double SymmetricRotationErrorDeg(const Eigen::Matrix3d& est, const Eigen::Matrix3d& gt, const Symmetry& s);

}  // namespace kinsim::harness
