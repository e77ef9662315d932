#include "apps/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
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

namespace {

std::string Duration(double s) {
  char buf[32];
  const long t = std::lround(std::max(0.0, s));
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, t / 60 % 60);
  else if (t >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

}  // namespace

RunProgress::RunProgress(int workers, double total_units, bool quiet, std::chrono::milliseconds period)
    : slots_(std::max(1, workers)),
      total_(total_units > 0 ? total_units : 1),
      quiet_(quiet),
      tty_(::isatty(STDERR_FILENO) != 0),
      period_(tty_ ? std::chrono::milliseconds(1000) : period),
      start_(std::chrono::steady_clock::now()) {
  if (!quiet_) thread_ = std::thread([this] { Loop(); });
}

RunProgress::~RunProgress() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (!quiet_) {
    const std::string line = "run: " + std::to_string(static_cast<int>(std::lround(100 * std::min(1.0, done_ / total_)))) +
                             "% in " + Duration(std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
    if (tty_) std::fprintf(stderr, "\r%-*s\n", static_cast<int>(last_width_), line.c_str());
    else std::fprintf(stderr, "%s\n", line.c_str());
  }
}

void RunProgress::Set(int w, const std::string& job, const std::string& stage) {
  std::lock_guard<std::mutex> lock(mutex_);
  slots_[w] = {job, stage, 0, 0};
}

void RunProgress::Step(int w, int done, int total) {
  std::lock_guard<std::mutex> lock(mutex_);
  slots_[w].done = done, slots_[w].total = total;
}

void RunProgress::Add(double units) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += units;
}

void RunProgress::Idle(int w) {
  std::lock_guard<std::mutex> lock(mutex_);
  slots_[w] = {};
}

std::string RunProgress::Line() const {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double fraction = std::min(1.0, done_ / total_);
  char head[96];
  std::snprintf(head, sizeof head, "run: %3d%% %s", static_cast<int>(100 * fraction), Duration(elapsed).c_str());
  std::string line = head;
  line += fraction > 0.02 ? ", ETA " + Duration(elapsed * (1 - fraction) / fraction) : ", ETA ?";
  for (const Slot& s : slots_) {
    if (s.job.empty()) continue;
    line += " | " + s.job + ": " + s.stage;
    if (s.total > 0) line += " " + std::to_string(s.done) + "/" + std::to_string(s.total);
  }
  return line;
}

void RunProgress::Loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    if (wake_.wait_for(lock, period_, [this] { return stop_; })) break;
    const std::string line = Line();
    if (tty_) {
      std::fprintf(stderr, "\r%-*s", static_cast<int>(last_width_), line.c_str());
      last_width_ = std::max(last_width_, line.size());
    } else {
      std::fprintf(stderr, "%s\n", line.c_str());
    }
    std::fflush(stderr);
  }
}

}  // namespace kinsim::harness
