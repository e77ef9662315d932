#pragma once
/// The Kinect v1 model: intrinsics of the IR (depth) and RGB cameras, the projector offset,
/// range limits. Defaults are KINECT.md's `model: kinect_v1`; every field can be overridden in
/// a scenario sensor's `params`.
///
/// Frames: each camera frame is OpenCV's (x right, y down, z forward). The depth image belongs
/// to the IR camera; the projector sits at +baseline_m along its x axis, the RGB camera at
/// rgb_offset_m along it, both with the IR camera's orientation.

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/camera.h"

namespace kinsim::sim {

struct KinectParams {
  PinholeCamera depth{640, 480, 580.0, 580.0, 319.5, 239.5};  // IR camera
  PinholeCamera rgb{640, 480, 525.0, 525.0, 319.5, 239.5};    // RGB camera
  double baseline_m = 0.075;     // projector offset along the IR camera's +x axis, m, > 0
  double rgb_offset_m = -0.025;  // RGB camera offset along the IR camera's x axis, m
  double depth_min_m = 0.8;      // nearest valid depth, m (near_mode: 0.4)
  double depth_max_m = 4.0;      // farthest valid depth, m (near_mode: 3.0)
  bool near_mode = false;        // switches the range defaults to 0.4-3.0 m
  bool shadow = true;            // projector shadow: points the projector cannot see return 0
  int disparity_subpixel = 8;    // disparity is reported in 1/8-px steps

  // `noise: statistical` (KINECT.md steps 1-8). window_valid_fraction defaults to 0.5, not
  // KINECT.md's 0.6: at 0.6 every hole, the projector shadow included, grows by one pixel on
  // each side, which breaks KINECT.md's own +-1 px shadow-width check; at 0.5 straight hole
  // edges stay put and scattered dropouts still take their neighbours with them.
  double ir_min = 0.015;             // IR return threshold on rho cos(theta_p) / r_p^2 (1/m^2)
  double theta_max_deg = 80.0;       // incidence cut-off, deg in (0, 90)
  double lateral_sigma_px = 0.8;     // sigma_L = lateral_sigma_px + lateral_theta_px * theta/(pi/2 - theta)
  double lateral_theta_px = 0.035;   // (Nguyen et al. 2012)
  double axial_sigma0_m = 0.0012;    // sigma_z = axial_sigma0_m + axial_sigma2_m * (z - 0.4)^2
  double axial_sigma2_m = 0.0019;    //   (Nguyen et al. 2012), m and 1/m
  double axial_theta_m = 0.0001;     //   + axial_theta_m / sqrt(z) * theta^2 / (pi/2 - theta)^2 past 60 deg
  double noise_correlation_px = 2.0; // Gaussian correlation length of the axial noise, px, >= 0
  int window_px = 9;                 // correlation window, px, odd
  double window_valid_fraction = 0.5;  // fewer lit pixels in the window: no return (see KinectParams doc)
  int edge_fatten_px = 2;            // foreground edges grow into the background by this, px
  // The device's systematic depth error, YAML `bias: herrera | smooth | none`:
  //  - the smooth field beta(u, v, z), quadratic in z (`bias` and `bias_scale`), the form the
  //    calib variants fit;
  //  - Herrera et al. 2012's disparity distortion (`distortion`, on with `bias: herrera`, the
  //    default): a spatial pattern D(u, v) that decays with the raw disparity d,
  //    d_measured = d + D(u, v) exp(-alpha1 (d - d(2 m))) in raw units (1/8 px), raw d growing
  //    with depth. Not of the fitted form: it varies within a calibration block and its depth
  //    profile is not quadratic, so calibration is measured, not assumed. `bias: smooth` is
  //    the best case for calibration; `bias: none` an ideal device.
  bool bias = true;                  // the smooth quadratic field
  double bias_scale = 0.01;          // RMS of beta(u, v, 4 m) / 4 m over the image
  bool distortion = true;            // Herrera et al.'s disparity distortion
  double distortion_scale = 0.3;     // RMS of D(u, v) over the image at 2 m, raw disparity units (1/8 px)
  double distortion_decay = 0.0034;  // alpha1 per raw disparity unit, of the order of Herrera et al.'s fits
  uint64_t device_seed = 0;          // seeds the bias field; 0 = derived from the sensor name
  double interference_alpha = 0.5;   // dropout probability 1 - exp(-alpha * I_other / I_own)
  double interference_noise_px = 0.05;  // extra disparity sigma per unit I_other / I_own, px
  double rgb_noise_sigma = 2.0 / 255.0;  // Gaussian RGB sensor noise, in [0, 1] units
  // The colour camera's automatic gain: a scene dimmer than normal (light_level < 1) is lifted
  // back by up to this factor, its noise with it; a brighter one is not darkened (the camera's
  // shortest exposure), so it saturates (seed 002's H). 1 turns the gain off.
  double rgb_max_gain = 4.0;
  // Colour samples per pixel along each axis (odd): each pixel the mean of s x s samples, as the
  // sensor integrates the light over its area; 1 samples its centre (edges then snap to the
  // pixel grid, and corner detection loses its sub-pixel accuracy). Labels stay the centre's.
  int rgb_supersample = 1;

  // `noise: speckle` (KINECT.md, after Landau et al. 2016).
  int speckle_supersample = 2;       // IR rays per pixel along each axis
  double speckle_reference_m = 1.5;  // distance of the reference plane the pattern was recorded at
  int speckle_search_px = 64;        // disparity search range, px
  double speckle_min_zncc = 0.6;     // weaker correlation peaks are rejected
  double speckle_min_margin = 0.1;   // the best peak must beat the runner-up outside +-1 px by this
  double speckle_min_lit = 0.35;     // a pixel's own window column below this share of the brightest column's IR (relative to the reference) is shadow
  uint64_t pattern_seed = 1;         // the dot pattern, the same for every device by default

  /// Throws InputError naming the field and value when a value is out of range.
  void Check() const;

  /// The colour camera's gain under a scene's light level: 1 / level within [1, rgb_max_gain].
  double RgbGain(double light_level) const { return std::clamp(1.0 / light_level, 1.0, rgb_max_gain); }

  /// Disparity constant f*b in px*m: d = fb / z.
  double FocalBaseline() const { return depth.fx * baseline_m; }

  /// Poses of the three optical centres, given the IR camera's pose.
  Eigen::Isometry3d WorldFromProjector(const Eigen::Isometry3d& world_from_depth) const;
  Eigen::Isometry3d WorldFromRgb(const Eigen::Isometry3d& world_from_depth) const;
};

}  // namespace kinsim::sim
