// A progress bar with ETA on stderr, drawn only when stderr is a terminal (at most 10 Hz).
#ifndef BRAKELAB_APP_PROGRESS_H_
#define BRAKELAB_APP_PROGRESS_H_

#include <chrono>
#include <string>

namespace brakelab {

class ProgressBar {
 public:
  // `done` is what an earlier, interrupted run already finished (resume), counted but not timed.
  ProgressBar(std::string what, long total, long done = 0);
  void Update(long done);
  void Finish();

 private:
  std::string what_;
  long total_, start_done_, done_ = 0;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace brakelab

#endif  // BRAKELAB_APP_PROGRESS_H_
