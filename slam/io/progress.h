// Progress of long work: a live line (done/total, rate, time left) on a terminal, nothing in CI
// logs or pipes, where only the final summary line is printed by the caller.
#pragma once

#include <chrono>
#include <string>

namespace loopbench::io {

class ProgressLine {
 public:
  // Live output only when stderr is a terminal and CI is not set.
  ProgressLine(std::string what, int total);
  ~ProgressLine();
  void Update(int done);
  // The same where the total grows as the work finds more of it (it stays at least `done`).
  void Update(int done, int total);
  // Rate in items per second since construction.
  double RatePerS(int done) const;
  double ElapsedS() const;
  static bool LiveOutputWanted();

 private:
  std::string what_;
  int total_;
  bool live_;
  bool printed_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
};

}  // namespace loopbench::io
