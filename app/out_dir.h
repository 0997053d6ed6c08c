// The `--out` folder of every command that writes (docs/running.md "Hardening"): its problems are
// found before anything runs, and one process at a time uses it. sweep, merge, run, compare and
// render hold an exclusive flock(2) on DIR/.brakelab.lock for as long as they use DIR; a second
// process is refused (exit 2) with the holder's PID, which the holder writes into the lock file.
#ifndef BRAKELAB_APP_OUT_DIR_H_
#define BRAKELAB_APP_OUT_DIR_H_

#include <sys/types.h>

#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>

namespace brakelab {

inline constexpr const char* kLockFileName = ".brakelab.lock";

// What is wrong with `dir` as an output folder, or "" if nothing: it exists and is not a folder,
// or it (or the folder it would be created in) cannot be written.
std::string OutDirProblem(const std::filesystem::path& dir);

class OutDirLock {
 public:
  // Creates `dir` if needed and locks it. Returns nothing and says why in `why` if another
  // process holds it ("... in use by brakelab process PID ...") or it cannot be created. On a
  // file system without flock it returns an unlocked folder and a warning in `why`. Forked
  // children do not inherit the lock (pthread_atfork closes it in them).
  static std::optional<OutDirLock> Acquire(const std::filesystem::path& dir, std::string& why);

  OutDirLock(OutDirLock&& other) noexcept;
  OutDirLock& operator=(OutDirLock&&) = delete;
  OutDirLock(const OutDirLock&) = delete;
  // Removes the lock file and unlocks; removes `dir` too if this lock created it and nothing
  // was written into it (a refused or failed command leaves no folder behind).
  ~OutDirLock();

 private:
  OutDirLock(int fd, std::filesystem::path dir, bool created);
  int fd_ = -1;  // -1: unlocked (no flock on this file system)
  std::filesystem::path dir_;
  bool created_ = false;
  pid_t owner_ = 0;  // the process that acquired it (0: moved from)
};

// OutDirProblem, then Acquire; on failure prints "error: ..." to `err` and returns nothing. The
// callers exit with kExitBadInput then: nothing has run.
std::optional<OutDirLock> ClaimOutDir(const std::filesystem::path& dir, std::ostream& err);

}  // namespace brakelab

#endif  // BRAKELAB_APP_OUT_DIR_H_
