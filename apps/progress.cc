#include "apps/progress.h"

#include <unistd.h>

#include <cstdio>

namespace kinsim::harness {

Progress::Progress(std::string label, int total)
    : label_(std::move(label)), total_(total > 0 ? total : 1), tty_(::isatty(STDERR_FILENO) != 0) {}

void Progress::Update(int done) {
  const int percent = static_cast<int>(100LL * done / total_);
  if (tty_) {
    if (percent == last_percent_ && done != total_) return;
    constexpr int kWidth = 30;
    const int filled = kWidth * percent / 100;
    std::fprintf(stderr, "\r%s [%.*s%*s] %3d%% %d/%d", label_.c_str(), filled,
                 "##############################", kWidth - filled, "", percent, done, total_);
    std::fflush(stderr);
  } else if (percent / 10 != last_percent_ / 10 || done == total_) {
    std::fprintf(stderr, "%s: %d/%d\n", label_.c_str(), done, total_);
  }
  last_percent_ = percent;
}

Progress::~Progress() {
  if (tty_ && last_percent_ >= 0) std::fprintf(stderr, "\n");
}

}  // namespace kinsim::harness
