#include "slam/io/progress.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace loopbench::io {

bool ProgressLine::LiveOutputWanted() {
  const char* ci = std::getenv("CI");
  return isatty(fileno(stderr)) && (ci == nullptr || *ci == '\0');
}

ProgressLine::ProgressLine(std::string what, int total)
    : what_(std::move(what)), total_(total), live_(LiveOutputWanted()), start_(std::chrono::steady_clock::now()) {}

ProgressLine::~ProgressLine() {
  if (printed_) std::fprintf(stderr, "\r\033[K");
}

double ProgressLine::ElapsedS() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

double ProgressLine::RatePerS(int done) const {
  const double elapsed_s = ElapsedS();
  return elapsed_s > 0 ? done / elapsed_s : 0.0;
}

void ProgressLine::Update(int done, int total) {
  total_ = total > done ? total : done;
  Update(done);
}

void ProgressLine::Update(int done) {
  if (!live_) return;
  const auto now = std::chrono::steady_clock::now();
  // At most 10 refreshes a second: a terminal is not a log.
  if (printed_ && done < total_ && now - last_print_ < std::chrono::milliseconds(100)) return;
  last_print_ = now;
  const double rate = RatePerS(done);
  const int left_s = rate > 0 ? static_cast<int>((total_ - done) / rate + 0.5) : 0;
  std::fprintf(stderr, "\r\033[K%s %d/%d  %.1f/s  %d:%02d left", what_.c_str(), done, total_, rate, left_s / 60, left_s % 60);
  std::fflush(stderr);
  printed_ = true;
}

}  // namespace loopbench::io
