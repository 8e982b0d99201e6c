// Minimal test harness for the bare-metal firmware images (no GoogleTest, no
// heap). Prints one line per failure and a closing "N passed, N failed" line
// through semihosting; main returns the failure count, which QEMU's exit
// status carries to CTest.
#pragma once

#include <cstdio>

namespace starcal::fwtest {

class Harness {
 public:
  /// Records one check; prints `what` (and the case index) when it fails.
  bool check(bool ok, const char* what, int index = -1) {
    if (ok) {
      ++passed_;
    } else {
      ++failed_;
      if (failed_ <= kMaxReported) {
        std::printf("FAIL %s [%d]\n", what, index);
      }
    }
    return ok;
  }
  /// Like check, with the observed and allowed values of a tolerance check.
  bool check_near(double err, double tol, const char* what, int index = -1) {
    const bool ok = err <= tol;  // false for NaN
    if (!ok && failed_ < kMaxReported) std::printf("  |err| %.3e > tol %.3e\n", err, tol);
    return check(ok, what, index);
  }
  void note(const char* what) { std::printf("%s\n", what); }
  int passed() const { return passed_; }
  int failed() const { return failed_; }
  /// Prints the closing line; returns the failure count (capped for an exit status).
  int finish() const {
    std::printf("%d passed, %d failed\n", passed_, failed_);
    return failed_ > 125 ? 125 : failed_;
  }

 private:
  static constexpr int kMaxReported = 20;
  int passed_ = 0;
  int failed_ = 0;
};

}  // namespace starcal::fwtest
