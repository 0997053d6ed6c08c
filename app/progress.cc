#include "brakelab/app/progress.h"

#include <unistd.h>

#include <cstdio>

namespace brakelab {

ProgressBar::ProgressBar(std::string what, long total, long done)
    : what_(std::move(what)),
      total_(total),
      start_done_(done),
      done_(done),
      tty_(isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - std::chrono::seconds(1)) {}

void ProgressBar::Update(long done) {
  done_ = done;
  if (!tty_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done_ < total_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const long fresh = done_ - start_done_;
  const double rate = elapsed > 0 && fresh > 0 ? fresh / elapsed : 0.0;
  const double eta = rate > 0 ? (total_ - done_) / rate : 0.0;
  constexpr int kWidth = 30;
  const int filled = total_ > 0 ? static_cast<int>(kWidth * done_ / total_) : kWidth;
  char bar[kWidth + 1];
  for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '#' : '.';
  bar[kWidth] = '\0';
  std::fprintf(stderr, "\r%s [%s] %ld/%ld %3d%%  %.1f/s  ETA %ld:%02ld ", what_.c_str(), bar, done_,
               total_, total_ > 0 ? static_cast<int>(100 * done_ / total_) : 100, rate,
               static_cast<long>(eta) / 60, static_cast<long>(eta) % 60);
  std::fflush(stderr);
}

void ProgressBar::Finish() {
  if (!tty_) return;
  last_draw_ = std::chrono::steady_clock::time_point{};
  Update(done_);
  std::fputc('\n', stderr);
}

}  // namespace brakelab
