// A 3D constant-acceleration Kalman filter that survives bounces: the smoothing variant of
// the hue trackers (seed 000 complains of the jitter of its 3D track).
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

namespace kinsim::algorithms {

/// Constant-acceleration Kalman filter on a 3D position (position, velocity, acceleration;
/// white-jerk process noise), with two kinds of manoeuvre. An impact (a ball bouncing): when
/// the acceleration is gravity-like, a measurement more than `impact` sigmas above the
/// prediction against it makes the velocity along it unknown, keeping the rest of the state,
/// so the smoothing survives the bounce. Anything else whose normalised innovation exceeds
/// the gate (a throw, a turn) restarts velocity and acceleration as unknown.
class Kalman3 {
 public:
  struct Options {
    double q, r, gate, impact;
  };
  void Reset() { started_ = false; }
  Eigen::Vector3d Step(double t, bool measured, const Eigen::Vector3d& z, const Options& o) {
    if (!started_) {
      if (!measured) return Eigen::Vector3d::Zero();
      Restart(z, o.r, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), kUnknownAcceleration * Eigen::Matrix3d::Identity());
      t_ = t;
      started_ = true;
      return z;
    }
    const double dt = std::max(1e-6, t - t_);
    t_ = t;
    const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
    Matrix9 F = Matrix9::Identity();
    F.block<3, 3>(0, 3) = dt * I, F.block<3, 3>(0, 6) = dt * dt / 2 * I, F.block<3, 3>(3, 6) = dt * I;
    const double d2 = dt * dt, d3 = d2 * dt, d4 = d3 * dt, d5 = d4 * dt;
    Eigen::Matrix3d q;
    q << d5 / 20, d4 / 8, d3 / 6, d4 / 8, d3 / 3, d2 / 2, d3 / 6, d2 / 2, dt;
    Matrix9 Q;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Q.block<3, 3>(3 * i, 3 * j) = o.q * q(i, j) * I;
    x_ = F * x_;
    P_ = F * P_ * F.transpose() + Q;
    if (!measured) return x_.head<3>();
    const Eigen::Matrix3d R = o.r * o.r * I;
    Eigen::Matrix3d S = P_.topLeftCorner<3, 3>() + R;
    Eigen::Vector3d innovation = z - x_.head<3>();
    const Eigen::Vector3d a = x_.tail<3>();
    bool impact = false;
    if (a.norm() > kGravityLike) {
      const Eigen::Vector3d n = a.normalized();
      impact = n.dot(innovation) / std::sqrt(n.dot(S * n)) < -o.impact;
      if (impact) {
        // Velocity along the acceleration unknown, position along it uncertain by a bounce.
        const Eigen::Matrix3d N = n * n.transpose();
        x_.segment<3>(3) -= N * x_.segment<3>(3);
        P_.block<3, 3>(3, 3) += kUnknownVelocity * N;
        P_.topLeftCorner<3, 3>() += kBounce * kBounce * N;
        S = P_.topLeftCorner<3, 3>() + R;
      }
    }
    if (!impact && innovation.dot(S.ldlt().solve(innovation)) > o.gate * o.gate) {
      Restart(z, o.r, x_.segment<3>(3), x_.tail<3>(), P_.bottomRightCorner<3, 3>());
      return z;
    }
    const Eigen::Matrix<double, 9, 3> K = P_.leftCols<3>() * S.inverse();
    x_ += K * innovation;
    P_ -= K * P_.topRows<3>();
    return x_.head<3>();
  }

 private:
  using Matrix9 = Eigen::Matrix<double, 9, 9>;
  static constexpr double kUnknownVelocity = 25.0;       // (m/s)^2
  static constexpr double kUnknownAcceleration = 400.0;  // (m/s^2)^2
  static constexpr double kGravityLike = 3.0;            // m/s^2: an acceleration this large may be gravity
  static constexpr double kBounce = 0.05;                // m: position uncertainty along it at an impact

  /// Position measured, velocity unknown (about `velocity`), acceleration as given.
  void Restart(const Eigen::Vector3d& z, double r, const Eigen::Vector3d& velocity, const Eigen::Vector3d& acceleration,
               const Eigen::Matrix3d& P_a) {
    x_ << z, velocity, acceleration;
    P_.setZero();
    P_.topLeftCorner<3, 3>().diagonal().setConstant(r * r);
    P_.block<3, 3>(3, 3).diagonal().setConstant(kUnknownVelocity);
    P_.bottomRightCorner<3, 3>() = P_a;
  }

  bool started_ = false;
  double t_ = 0;
  Eigen::Matrix<double, 9, 1> x_;
  Matrix9 P_;
};

}  // namespace kinsim::algorithms
