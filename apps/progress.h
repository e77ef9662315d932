#pragma once
/// Progress of long work: a bar redrawn in place on a terminal, plain lines otherwise.

#include <string>

namespace kinsim::harness {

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

}  // namespace kinsim::harness
