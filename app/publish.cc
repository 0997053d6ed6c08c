#include "brakelab/app/publish.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <system_error>

#include "brakelab/app/fd_io.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;

// The registry the signal handler reads. The handler may run between any two instructions of
// the main thread, so a slot is filled completely before `used` is set, and `used` is cleared
// before the slot is reused (the signal fences keep the compiler from reordering those).
constexpr int kSlots = 64;
constexpr size_t kMaxPath = 4096;
struct Slot {
  volatile std::sig_atomic_t used = 0;
  pid_t pid = 0;  // the registering process: forked workers inherit the handler, not the files
  char path[kMaxPath] = {};
};
Slot g_slots[kSlots];
std::mutex g_mutex;  // registration against registration (the handler takes no lock)
bool g_installed = false;

extern "C" void RemoveTempFilesAndDie(int sig) {
  const pid_t self = getpid();
  for (Slot& s : g_slots) {
    if (s.used && s.pid == self) unlink(s.path);
  }
  // The default action (termination by `sig`), so the parent sees how this process ended.
  signal(sig, SIG_DFL);
  raise(sig);
}

int Fsync(const fs::path& p, int flags) {
  const int fd = open(p.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return errno;
  int rc = 0;
  while (fsync(fd) != 0) {
    if (errno != EINTR) {
      rc = errno;
      break;
    }
  }
  close(fd);
  return rc;
}

}  // namespace

void InstallTempFileCleanup() {
  for (int sig : {SIGINT, SIGTERM}) {
    struct sigaction old {};
    if (sigaction(sig, nullptr, &old) != 0) continue;
    if (old.sa_handler != SIG_DFL) continue;  // ignored (nohup, `&`), or ours already: keep it
    struct sigaction sa {};
    sa.sa_handler = RemoveTempFilesAndDie;
    sigemptyset(&sa.sa_mask);
    sigaction(sig, &sa, nullptr);
  }
}

int RegisterTempPath(const fs::path& path) {
  const std::string text = path.string();
  if (text.size() + 1 > kMaxPath) return -1;
  std::lock_guard<std::mutex> lock(g_mutex);
  if (!g_installed) {
    InstallTempFileCleanup();
    g_installed = true;
  }
  for (int i = 0; i < kSlots; ++i) {
    Slot& s = g_slots[i];
    if (s.used) continue;
    std::memcpy(s.path, text.c_str(), text.size() + 1);
    s.pid = getpid();
    std::atomic_signal_fence(std::memory_order_seq_cst);
    s.used = 1;
    return i;
  }
  return -1;
}

void UnregisterTempPath(int slot) {
  if (slot < 0 || slot >= kSlots) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  g_slots[slot].used = 0;
  std::atomic_signal_fence(std::memory_order_seq_cst);
}

int RegisteredTempPaths() {
  std::lock_guard<std::mutex> lock(g_mutex);
  int n = 0;
  for (const Slot& s : g_slots) n += s.used && s.pid == getpid();
  return n;
}

TempFile::TempFile(fs::path final_path) : final_(std::move(final_path)) {
  std::string name(1, '.');  // (built by appends: gcc 12 warns falsely on "." + string)
  name.append(final_.filename().string()).append(".tmp.").append(std::to_string(getpid()));
  tmp_ = final_.parent_path() / name;
  slot_ = RegisterTempPath(tmp_);
}

TempFile::TempFile(TempFile&& other) noexcept
    : final_(std::move(other.final_)),
      tmp_(std::move(other.tmp_)),
      slot_(other.slot_),
      live_(other.live_) {
  other.slot_ = -1;
  other.live_ = false;
}

TempFile::~TempFile() {
  if (live_) {
    std::error_code ec;
    fs::remove(tmp_, ec);
  }
  UnregisterTempPath(slot_);
}

void TempFile::Write(const std::string& contents) const {
  const int fd = open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw std::runtime_error("cannot write " + tmp_.string() + ": " + std::strerror(errno));
  const bool ok = WriteAll(fd, contents.data(), contents.size());
  const int err = errno;
  close(fd);
  if (!ok) throw std::runtime_error("write failed: " + tmp_.string() + ": " + std::strerror(err));
}

void TempFile::Sync() const {
  if (const int e = Fsync(tmp_, O_RDONLY)) {
    throw std::runtime_error("cannot fsync " + tmp_.string() + ": " + std::strerror(e));
  }
}

void TempFile::RenameIntoPlace() {
  if (std::rename(tmp_.c_str(), final_.c_str()) != 0) {
    throw std::runtime_error("cannot rename " + tmp_.string() + " to " + final_.string() + ": " +
                             std::strerror(errno));
  }
  live_ = false;
  UnregisterTempPath(slot_);
  slot_ = -1;
}

void SyncDir(const fs::path& dir) {
  if (const int e = Fsync(dir.empty() ? fs::path(".") : dir, O_RDONLY | O_DIRECTORY)) {
    throw std::runtime_error("cannot fsync folder " + dir.string() + ": " + std::strerror(e));
  }
}

Publication::Publication(fs::path dir, std::string marker)
    : dir_(std::move(dir)), marker_(std::move(marker)) {}

fs::path Publication::TempPath(const std::string& name) {
  for (const auto& [n, f] : files_) {
    if (n == name) return f.path();
  }
  files_.emplace_back(name, TempFile(dir_ / name));
  return files_.back().second.path();
}

void Publication::Write(const std::string& name, const std::string& contents) {
  TempPath(name);
  for (const auto& [n, f] : files_) {
    if (n == name) f.Write(contents);
  }
}

void Publication::Remove(const std::string& name) { removed_.push_back(name); }

void Publication::Commit() {
  for (const auto& [name, f] : files_) f.Sync();
  // The old marker goes first: from here until the new one is in place, the folder says "no
  // finished run" rather than pairing the old summary with the new trace.
  std::error_code ec;
  if (fs::remove(dir_ / marker_, ec) || ec) {
    if (ec)
      throw std::runtime_error("cannot remove " + (dir_ / marker_).string() + ": " + ec.message());
    SyncDir(dir_);
  }
  for (const std::string& name : removed_) {
    if (fs::remove(dir_ / name, ec) || ec) {
      if (ec)
        throw std::runtime_error("cannot remove " + (dir_ / name).string() + ": " + ec.message());
      SyncDir(dir_);
    }
  }
  for (auto& [name, f] : files_) {
    if (name != marker_) f.RenameIntoPlace();
  }
  for (auto& [name, f] : files_) {
    if (name == marker_) f.RenameIntoPlace();
  }
  SyncDir(dir_);
}

}  // namespace brakelab
