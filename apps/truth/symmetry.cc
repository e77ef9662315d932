#include "apps/truth/symmetry.h"

#include <algorithm>
#include <cmath>

#include "algorithms/buckets.h"
#include "metrics/metrics.h"

namespace kinsim::harness {

std::vector<Eigen::Vector3f> SurfaceSamples(const sim::ObjectSpec& o, float spacing_m, std::vector<Eigen::Vector3f>* normals) {
  std::vector<Eigen::Vector3f> samples;
  if (normals) normals->clear();
  for (const auto& part : o.mesh->parts)
    SampleTriangles(
        part.triangles.size(),
        [&](size_t t, Eigen::Vector3f* a, Eigen::Vector3f* b, Eigen::Vector3f* c) {
          const auto& tri = part.triangles[t];
          *a = part.positions[tri[0]], *b = part.positions[tri[1]], *c = part.positions[tri[2]];
        },
        spacing_m, &samples, normals);
  return samples;
}

bool IsSemiStatic(const sim::ObjectSpec& o) { return !o.skin && o.object_class != sim::ObjectClass::kBackground && o.mesh; }

void WorldSurface(const sim::ObjectSpec& o, float spacing_m, const Eigen::Isometry3d& world_from_object,
                  std::vector<Eigen::Vector3d>* points, std::vector<Eigen::Vector3d>* normals) {
  points->clear(), normals->clear();
  std::vector<Eigen::Vector3f> n;
  const std::vector<Eigen::Vector3f> p = SurfaceSamples(o, spacing_m, &n);
  for (size_t i = 0; i < p.size(); ++i)
    if (n[i].allFinite())
      points->push_back(world_from_object * p[i].cast<double>()), normals->push_back(world_from_object.linear() * n[i].cast<double>());
}

Symmetry SymmetryOf(const sim::ObjectSpec& object) {
  constexpr float kSpacing = 0.004f;
  const std::vector<Eigen::Vector3f> surface = SurfaceSamples(object, kSpacing);
  algorithms::BucketGrid grid;
  grid.Build(surface, 4 * kSpacing);
  const size_t stride = std::max<size_t>(1, surface.size() / 1000);
  const auto maps_onto_itself = [&](const Eigen::Matrix3f& turn) {
    double sum = 0;
    int n = 0;
    for (size_t i = 0; i < surface.size(); i += stride, ++n) {
      const Eigen::Vector3f q = turn * surface[i];
      constexpr float kFar = 0.05f;  // a point this far off is off the surface, whatever the distance
      const int j = grid.Nearest(q, kFar * kFar);
      sum += j >= 0 ? (surface[j] - q).norm() : kFar;
    }
    return n > 0 && sum / n < 0.005;
  };
  const auto turn = [](double deg, const Eigen::Vector3d& axis) {
    return Eigen::AngleAxisd(deg * M_PI / 180, axis).toRotationMatrix();
  };
  Symmetry s;
  s.continuous = maps_onto_itself(turn(45, Eigen::Vector3d::UnitZ()).cast<float>()) &&
                 maps_onto_itself(turn(90, Eigen::Vector3d::UnitZ()).cast<float>());
  for (int k : {2, 3, 4, 6}) {
    if (!maps_onto_itself(turn(360.0 / k, Eigen::Vector3d::UnitZ()).cast<float>())) continue;
    for (int j = 1; j < k; ++j) s.rotations.push_back(turn(360.0 * j / k, Eigen::Vector3d::UnitZ()));
  }
  for (const Eigen::Vector3d axis : {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()})
    if (maps_onto_itself(turn(180, axis).cast<float>())) s.rotations.push_back(turn(180, axis));
  return s;
}

double SymmetricRotationErrorDeg(const Eigen::Matrix3d& est, const Eigen::Matrix3d& gt, const Symmetry& s) {
  if (s.continuous) return std::acos(std::clamp(est.col(2).dot(gt.col(2)), -1.0, 1.0)) * 180.0 / M_PI;
  double best = metrics::RotationErrorDeg(est, gt);
  for (const auto& r : s.rotations) best = std::min(best, metrics::RotationErrorDeg(est * r, gt));
  return best;
}

/// Registration once at start-up (seed 000): each stationary object that is an instance of a
/// template, as the ground-truth segment of the first frame's measured depth, against the
/// whole database. Scored on its own, independent of the clustering stage.

}  // namespace kinsim::harness
