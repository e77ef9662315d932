#pragma once
/// Progress of long work: a bar redrawn in place on a terminal, plain lines otherwise.

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace kinsim::harness {

/// One task's progress (a render): `label: done/total`.
class Progress {
 public:
  /// `label` prefixes each report; `total` is the amount of work (frames).
  Progress(std::string label, int total);
  /// Reports `done` units finished.
  void Update(int done);
  /// Ends the bar's line.
  ~Progress();

 private:
  std::string label_;
  int total_;
  int last_percent_ = -1;
  bool tty_;
};

/// The progress of a run whose jobs (scenario x seed) work in parallel: what each worker is
/// doing (job, stage, frame), units done of the total and an ETA, reported every
/// `period` (on a terminal, one line redrawn each second) from a thread of its own, so that a
/// stage that takes minutes still shows it is alive. Thread-safe.
class RunProgress {
 public:
  RunProgress(int workers, double total_units, bool quiet, std::chrono::milliseconds period = std::chrono::seconds(5));
  ~RunProgress();
  RunProgress(const RunProgress&) = delete;
  RunProgress& operator=(const RunProgress&) = delete;

  /// Worker `w` now works on `job` (e.g. "room_ball seed 7"), stage `stage` ("frames",
  /// "templates", "scoring").
  void Set(int w, const std::string& job, const std::string& stage);
  /// Worker `w`'s position in its stage (e.g. frame 12 of 60); total 0 hides it.
  void Step(int w, int done, int total);
  /// `units` more of the run's total are done.
  void Add(double units);
  /// Worker `w` is idle.
  void Idle(int w);

 private:
  struct Slot {
    std::string job, stage;
    int done = 0, total = 0;
  };
  void Loop();
  std::string Line() const;  // under mutex_

  std::vector<Slot> slots_;
  double total_ = 1, done_ = 0;
  bool quiet_, tty_;
  std::chrono::milliseconds period_;
  std::chrono::steady_clock::time_point start_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  size_t last_width_ = 0;
  std::thread thread_;
};

}  // namespace kinsim::harness
