// Progress of a long command on stderr: silent for the first ~2 s (a quick
// fit prints nothing extra), then one line per stage change and at most one
// a second within a stage.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>
#include <string_view>

namespace starcal::app {

class ProgressLine {
 public:
  explicit ProgressLine(std::string command, double quiet_seconds = 2.0)
      : command_(std::move(command)), quiet_s_(quiet_seconds), start_(Clock::now()) {}

  void operator()(std::string_view stage, std::size_t done, std::size_t total) {
    const auto now = Clock::now();
    const double t = std::chrono::duration<double>(now - start_).count();
    if (t < quiet_s_) return;
    const bool new_stage = stage != stage_;
    if (!new_stage && std::chrono::duration<double>(now - last_).count() < 1.0 && done != total) return;
    stage_ = std::string(stage);
    last_ = now;
    std::fprintf(stderr, "%s: %.*s %zu/%zu (%.0f s)\n", command_.c_str(), static_cast<int>(stage.size()), stage.data(),
                 done, total, t);
    std::fflush(stderr);
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::string command_;
  double quiet_s_;
  Clock::time_point start_;
  Clock::time_point last_{};
  std::string stage_;
};

}  // namespace starcal::app
