#include "brakelab/app/out_dir.h"

#include <fcntl.h>
#include <pthread.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <ostream>
#include <system_error>
#include <thread>

namespace brakelab {
namespace {

namespace fs = std::filesystem;

std::string Writable(const fs::path& dir) {
  if (access(dir.c_str(), W_OK | X_OK) != 0) {
    return dir.string() + " is not writable (" + std::strerror(errno) + ")";
  }
  return "";
}

// The PID the holder wrote into the lock file; 0 if it has not written it yet.
long HolderPid(int fd) {
  char buf[32] = {};
  const ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
  if (n <= 0) return 0;
  return std::strtol(buf, nullptr, 10);
}

// Forked workers (sweep, compare, render) close the lock in the child: a worker that outlives
// a killed parent must not keep the folder locked under a dead PID. (Closing a copy does not
// unlock: flock belongs to the open file, which the parent still holds.)
constexpr int kMaxLocks = 16;
std::mutex g_locks_mutex;
int g_lock_fds[kMaxLocks] = {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1};

extern "C" void CloseLocksInChild() {
  for (int& fd : g_lock_fds) {
    if (fd >= 0) close(fd);
    fd = -1;
  }
}

void CloseInForkedChildren(int fd, bool add) {
  static const bool registered = pthread_atfork(nullptr, nullptr, CloseLocksInChild) == 0;
  (void)registered;
  std::lock_guard<std::mutex> lock(g_locks_mutex);
  for (int& slot : g_lock_fds) {
    if (add && slot < 0) {
      slot = fd;
      return;
    }
    if (!add && slot == fd) slot = -1;
  }
}

}  // namespace

std::string OutDirProblem(const fs::path& dir) {
  if (dir.empty()) return "expected a folder name, got ''";
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) return dir.string() + " exists and is not a folder";
    return Writable(dir);
  }
  if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory) {
    return "cannot use " + dir.string() + ": " + ec.message();
  }
  // Not there yet: the nearest existing ancestor must be a folder we can create it in.
  fs::path up = dir;
  for (;;) {
    const fs::path parent = up.parent_path();
    if (parent.empty() || parent == up) {
      if (parent.empty()) up = ".";
      break;
    }
    up = parent;
    if (fs::exists(fs::status(up, ec))) break;
  }
  if (!fs::is_directory(up, ec)) {
    return "cannot create " + dir.string() + ": " + up.string() + " is not a folder";
  }
  const std::string w = Writable(up);
  return w.empty() ? "" : "cannot create " + dir.string() + ": " + w;
}

std::optional<OutDirLock> OutDirLock::Acquire(const fs::path& dir, std::string& why) {
  std::error_code ec;
  const bool created = fs::create_directories(dir, ec);
  if (ec) {
    why = "cannot create " + dir.string() + ": " + ec.message();
    return std::nullopt;
  }
  auto give_up = [&](std::string message) {
    why = std::move(message);
    if (created) fs::remove(dir, ec);
    return std::nullopt;
  };
  const fs::path path = dir / kLockFileName;
  for (int attempt = 0;; ++attempt) {
    const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) return give_up("cannot write in " + dir.string() + ": " + std::strerror(errno));
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      const long pid = e == EWOULDBLOCK ? HolderPid(fd) : 0;
      close(fd);
      if (e == ENOLCK || e == ENOSYS || e == EOPNOTSUPP || e == EINVAL) {
        // A file system without flock (Lustre mounted without -o flock, some NFS setups): go on
        // unlocked rather than refuse every command, and say so.
        why = "cannot lock " + path.string() + " (" + std::strerror(e) +
              "): this file system has no flock, so a second process using " + dir.string() +
              " at the same time would not be detected";
        return OutDirLock(-1, dir, created);
      }
      if (e != EWOULDBLOCK) {
        return give_up("cannot lock " + path.string() + ": " + std::strerror(e));
      }
      // The holder writes its PID right after it locks: give it a moment to do so.
      if (pid == 0 && attempt < 50) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        continue;
      }
      return give_up(dir.string() + " is in use by brakelab process " +
                     (pid > 0 ? std::to_string(pid) : std::string("(PID unknown)")) + " (" +
                     path.string() + "); wait for it to finish or use another --out");
    }
    // The holder before us removes the file as it unlocks: if we locked a file that is no
    // longer at `path`, someone else may lock the new one, so start over.
    struct stat locked {
    }, now{};
    if (fstat(fd, &locked) != 0 || stat(path.c_str(), &now) != 0 || locked.st_ino != now.st_ino ||
        locked.st_dev != now.st_dev) {
      close(fd);
      if (attempt > 1000) return give_up("cannot lock " + path.string() + ": it keeps changing");
      continue;
    }
    const std::string pid = std::to_string(getpid()) + "\n";
    if (ftruncate(fd, 0) != 0 || pwrite(fd, pid.data(), pid.size(), 0) != ssize_t(pid.size())) {
      const int e = errno;
      unlink(path.c_str());
      close(fd);
      return give_up("cannot write " + path.string() + ": " + std::strerror(e));
    }
    why.clear();
    return OutDirLock(fd, dir, created);
  }
}

OutDirLock::OutDirLock(int fd, fs::path dir, bool created)
    : fd_(fd), dir_(std::move(dir)), created_(created), owner_(getpid()) {
  if (fd_ >= 0) CloseInForkedChildren(fd_, true);
}

OutDirLock::OutDirLock(OutDirLock&& other) noexcept
    : fd_(other.fd_), dir_(std::move(other.dir_)), created_(other.created_), owner_(other.owner_) {
  other.fd_ = -1;
  other.owner_ = 0;
}

OutDirLock::~OutDirLock() {
  if (owner_ != getpid()) return;  // moved from, or a forked copy that must not unlock
  if (fd_ >= 0) {
    CloseInForkedChildren(fd_, false);
    // Unlink while still holding the lock (see Acquire: a waiter that locked this file retries).
    unlink((dir_ / kLockFileName).c_str());
    close(fd_);
  }
  if (created_) rmdir(dir_.c_str());  // only succeeds if nothing was written
}

std::optional<OutDirLock> ClaimOutDir(const fs::path& dir, std::ostream& err) {
  if (const std::string problem = OutDirProblem(dir); !problem.empty()) {
    err << "error: --out: " << problem << "\n";
    return std::nullopt;
  }
  std::string why;
  std::optional<OutDirLock> lock = OutDirLock::Acquire(dir, why);
  if (!why.empty()) err << (lock ? "warning: --out: " : "error: --out: ") << why << "\n";
  return lock;
}

}  // namespace brakelab
