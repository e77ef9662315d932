#pragma once
/// Task `periodicity`: which tracked skin points move periodically, and at what frequency (seed
/// 002, Sec. 2.1 steps 3-4: a human waving an arm is found by the periodic motion of skin-tone
/// pixels). Skin pixels of the colour stream with texture enough to follow (an arm's edges) are
/// seeded as points every `hop` frames, tracked frame to frame by
/// pyramidal Lucas-Kanade (with a forward-backward check), and every `hop` frames each point's
/// trajectory over the last `window` frames is tested; a point is periodic when its trajectory
/// is and it is on skin at that frame:
///  - periodicity.stft: the seed's test. The trajectory (x and y, mean and linear trend
///    removed) is Fourier transformed (zero-padded 16x), its periodogram (the energy per
///    frequency, x and y summed) passed through a bank of narrow band-pass filters (bands
///    `band_hz` wide up to max_hz); the strongest band from min_hz (and at least two cycles in
///    the window) is the peak, and the trajectory is periodic when every band outside the
///    transform's main lobe about the peak and its second harmonic is below `negligible` of it. When no point of a window
///    is periodic the window is halved (down to `min_window`) and the test repeated on the
///    newest half, since a motion that is periodic only lately shows at the finer scale.
///  - periodicity.autocorr: after Cutler and Davis (IEEE PAMI 2000): the normalized
///    autocorrelation of the detrended trajectory; periodic when its first peak after the first
///    zero crossing (lags for [min_hz, max_hz]) reaches `min_peak`; the frequency from that lag,
///    refined by a parabola through the peak.

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "algorithms/frame.h"
#include "algorithms/registry.h"

namespace kinsim::algorithms {

struct PeriodicPoint {
  int id = 0;                   // the track's id, unique within a sequence
  Eigen::Vector2f position;     // RGB pixel at the frame the decision is made on
  bool periodic = false;
  double frequency_hz = 0;      // when periodic
  int window_frames = 0;        // the window the decision was made on (after any halving)
  std::vector<Eigen::Vector2f> trajectory;  // when periodic: its positions over that window, oldest first
};

struct PeriodicityResult {
  bool decided = false;  // this frame is a decision frame (every `hop` frames), points or none
  /// The points decided on at this frame (every `hop` frames once a window is full; empty
  /// between), with their positions in this frame.
  std::vector<PeriodicPoint> points;
};

class PeriodicityDetector : public Algorithm {
 public:
  static constexpr const char* kTask = "periodicity";
  /// Called on consecutive frames of one sequence (RgbdFrame::time_s gives the rate).
  virtual PeriodicityResult Frame(const RgbdFrame& frame) = 0;
};

/// What a trajectory's test says: periodic or not, its frequency, and the score tested.
struct PeriodicityTest {
  bool periodic = false;
  double frequency_hz = 0;
  double score = 0;  // stft: the strongest other band over the peak; autocorr: the peak's value
};

struct PeriodicityOptions {
  int method = 0;              // 0: stft, 1: autocorr
  int skin = 0;                // the skin rule seeding points: 0 hsv, 1 ycrcb, 2 rgb_rule
  int window = 64;             // frames a trajectory is tested over
  int min_window = 32;         // the smallest window halving reaches
  int hop = 16;                // frames between decisions
  int grid_px = 3;             // skin pixels are seeded on this grid
  int max_points = 300;
  int min_gradient = 10;       // points are seeded where the image has texture (grey levels/px)
  double min_hz = 0.4, max_hz = 4.0;  // the frequencies looked for (a waving arm: 0.5-3 Hz)
  double band_hz = 0.25;       // stft: each band-pass filter's width
  double negligible = 0.3;     // stft: other bands below this share of the peak's energy
  double min_peak = 0.3;       // autocorr: the first peak's normalized autocorrelation (scripts/sweep_periodicity.py)
  double min_motion_px = 1.0;  // trajectories whose RMS displacement is below this are still
  bool on_skin = false;        // periodic only if on skin at the decision (off: scripts/sweep_periodicity.py)
  double max_fb_error_px = 2.0;  // forward-backward check: farther back and the point slid (scripts/sweep_periodicity.py)
  int lk_levels = 2;           // Lucas-Kanade pyramid levels above the image
  int lk_window_px = 9;        // its window

  std::vector<ParamField> Fields();
  void Check() const;
};

/// The test of one trajectory sampled at `fps` (pixels; x and y per sample), by `o.method`.
PeriodicityTest TestTrajectory(const std::vector<Eigen::Vector2f>& trajectory, double fps, const PeriodicityOptions& o);

/// A detector with these options, for stages built on it (seed 002's figure-ground).
std::unique_ptr<PeriodicityDetector> MakePeriodicityDetector(const PeriodicityOptions& o);

void RegisterPeriodicity(Registry& registry);

}  // namespace kinsim::algorithms
