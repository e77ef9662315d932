#pragma once
/// Object motion over time: static, keyframes (linear position, slerp rotation, clamped at
/// the ends), and ballistic flight with bounces, all in closed form.

#include <Eigen/Geometry>

#include "sim/scenario.h"

namespace kinsim::sim {

/// world_from_object of `object` at time t (s), its parent's frame taken for the world's: the
/// pose of an object without a `parent`.
Eigen::Isometry3d WorldFromObject(const ObjectSpec& object, double t);

/// world_from_object of scenario.objects[o] at time t (s), through its chain of parents.
Eigen::Isometry3d WorldFromObject(const Scenario& scenario, int o, double t);

/// world_from_depth of `sensor` at time t (s): its pose, or its keyframes'.
Eigen::Isometry3d WorldFromDepth(const SensorSpec& sensor, double t);

/// Position and velocity at time t of a ballistic body whose lowest point sits
/// `contact_height` below its origin. Bounces lose speed by `restitution`; once the bounce
/// speed falls below 1 mm/s the body rests on the floor (and slides on with its horizontal
/// velocity, there being no friction in this model).
void BallisticState(const Ballistic& b,
                    double contact_height,
                    double t,
                    Eigen::Vector3d* position,
                    Eigen::Vector3d* velocity);

}  // namespace kinsim::sim
