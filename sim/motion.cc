#include "sim/motion.h"

#include "sim/keys.h"

#include <algorithm>
#include <cmath>

namespace kinsim::sim {

void BallisticState(const Ballistic& b,
                    double contact_height,
                    double t,
                    Eigen::Vector3d* position,
                    Eigen::Vector3d* velocity) {
  const double g = b.gravity, e = b.restitution;
  const double rest_z = b.floor_z + contact_height;
  const double y0 = std::max(0.0, b.position.z() - rest_z), vy0 = b.velocity.z();
  const Eigen::Vector2d xy = b.position.head<2>() + t * b.velocity.head<2>();
  double y = 0, vy = 0;
  const double impact_speed = std::sqrt(vy0 * vy0 + 2 * g * y0);
  const double t_impact = (vy0 + impact_speed) / g;
  constexpr double kRestSpeed = 1e-3;  // m/s
  if (t < t_impact) {
    y = y0 + vy0 * t - 0.5 * g * t * t;
    vy = vy0 - g * t;
  } else {
    double tau = t - t_impact;
    double u = e * impact_speed;  // speed just after the current bounce
    if (e >= 1.0 && u > kRestSpeed) {
      tau = std::fmod(tau, 2 * u / g);
    } else {
      while (u > kRestSpeed && tau > 2 * u / g) {
        tau -= 2 * u / g;
        u *= e;
      }
    }
    if (u > kRestSpeed) {
      y = u * tau - 0.5 * g * tau * tau;
      vy = u - g * tau;
    }
  }
  *position = Eigen::Vector3d(xy.x(), xy.y(), rest_z + std::max(0.0, y));
  *velocity = Eigen::Vector3d(b.velocity.x(), b.velocity.y(), vy);
}

namespace {

/// Linear position and slerped rotation between the keyframes around t, clamped at the ends.
Eigen::Isometry3d KeyframePose(const std::vector<Keyframe>& k, double t) {
  size_t i;
  double s;
  KeySegment(k.size(), t, [&k](size_t j) { return k[j].t; }, &i, &s);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  if (s == 0) {
    pose.linear() = k[i].rotation.toRotationMatrix();
    pose.translation() = k[i].position;
  } else {
    pose.linear() = k[i].rotation.slerp(s, k[i + 1].rotation).toRotationMatrix();
    pose.translation() = (1 - s) * k[i].position + s * k[i + 1].position;
  }
  return pose;
}

}  // namespace

Eigen::Isometry3d WorldFromDepth(const SensorSpec& sensor, double t) {
  return sensor.motion.kind == Motion::Kind::kKeyframes ? KeyframePose(sensor.motion.keyframes, t) : sensor.world_from_depth;
}

Eigen::Isometry3d WorldFromObject(const ObjectSpec& object, double t) {
  const Motion& m = object.motion;
  switch (m.kind) {
    case Motion::Kind::kStatic:
      return object.pose;
    case Motion::Kind::kBallistic: {
      Eigen::Vector3d p, v;
      BallisticState(m.ballistic, object.contact_height, t, &p, &v);
      Eigen::Isometry3d pose = object.pose;
      pose.translation() = p;
      return pose;
    }
    case Motion::Kind::kKeyframes:
      return KeyframePose(m.keyframes, t);
    case Motion::Kind::kOscillate: {
      Eigen::Isometry3d pose = object.pose;
      for (const Swing& w : m.swings) {
        const double s = w.Sine(t);
        pose = pose * Eigen::Translation3d(s * w.translation_m + w.pivot) *
               Eigen::AngleAxisd(s * w.amplitude_deg * M_PI / 180, w.axis) * Eigen::Translation3d(-w.pivot);
      }
      return pose;
    }
  }
  return object.pose;
}

double Swing::Sine(double t) const {
  const double at = std::clamp(t, start_s, stop_s) - start_s;
  return std::sin(2 * M_PI * frequency_hz * at + phase_deg * M_PI / 180);
}

Eigen::Isometry3d WorldFromObject(const Scenario& scenario, int o, double t) {
  const ObjectSpec& object = scenario.objects[static_cast<size_t>(o)];
  const Eigen::Isometry3d own = WorldFromObject(object, t);
  return object.parent >= 0 ? WorldFromObject(scenario, object.parent, t) * own : own;
}

}  // namespace kinsim::sim
