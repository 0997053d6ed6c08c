#include "brakelab/app/worker_pool.h"

#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "brakelab/app/fd_io.h"

namespace brakelab {
namespace {

using Clock = std::chrono::steady_clock;

// A job's answer on its worker's result pipe: a kind byte, the length as 8 bytes, then the job's
// bytes or its exception's text. Both ends are the same executable, so the length travels raw.
constexpr std::uint8_t kReturned = 0, kThrew = 1;
constexpr size_t kHeader = 1 + sizeof(std::uint64_t);

struct Worker {
  pid_t pid = -1;
  int cmd = -1;  // the next job's index to the worker; -1 once no job will follow
  int res = -1;  // the answers from it
  std::optional<size_t> busy;
  Clock::time_point started;     // of the busy job
  bool killed_for_time = false;  // job_timeout_s ran out on the busy job
  std::string in;                // what has arrived of the busy job's answer
};

std::runtime_error SystemError(const char* call) {
  return std::runtime_error(std::string(call) + ": " + std::strerror(errno));
}

[[noreturn]] void WorkerMain(size_t job, int cmd, int res,
                             const std::function<std::string(size_t)>& work) {
  // The worker ends with its parent: a parent killed by SIGKILL leaves no run going on.
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  signal(SIGPIPE, SIG_DFL);
  for (;;) {
    std::uint8_t kind = kReturned;
    std::string bytes;
    try {
      bytes = work(job);
    } catch (const std::exception& e) {
      kind = kThrew;
      bytes = e.what();
    }
    const std::uint64_t n = bytes.size();
    if (!WriteAll(res, &kind, sizeof kind) || !WriteAll(res, &n, sizeof n) ||
        !WriteAll(res, bytes.data(), bytes.size())) {
      _exit(3);
    }
    std::uint64_t next = 0;
    if (cmd < 0 || !ReadAll(cmd, &next, sizeof next)) _exit(0);
    job = static_cast<size_t>(next);
  }
}

// Forks a worker on `job`; with `more`, it waits for further jobs on a command socket after it.
Worker Spawn(size_t job, bool more, const std::vector<Worker>& others,
             const std::function<std::string(size_t)>& work) {
  int res[2], cmd[2] = {-1, -1};
  if (pipe(res) != 0) throw SystemError("pipe");
  // A socket, not a pipe: send's MSG_NOSIGNAL makes a dead worker an error, not a SIGPIPE here.
  if (more && socketpair(AF_UNIX, SOCK_STREAM, 0, cmd) != 0) {
    const std::runtime_error e = SystemError("socketpair");
    close(res[0]);
    close(res[1]);
    throw e;
  }
  // A worker that calls exit() (a plug-in may) flushes its copy of stdio's buffers: empty them
  // first, so nothing the parent printed comes out twice.
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    const std::runtime_error e = SystemError("fork");
    for (int fd : {res[0], res[1], cmd[0], cmd[1]}) {
      if (fd >= 0) close(fd);
    }
    throw e;
  }
  if (pid == 0) {
    // Every other worker's descriptors closed, so that their ends reach the parent.
    for (const Worker& w : others) {
      if (w.cmd >= 0) close(w.cmd);
      close(w.res);
    }
    close(res[0]);
    if (cmd[0] >= 0) close(cmd[0]);
    WorkerMain(job, cmd[1], res[1], work);
  }
  close(res[1]);
  if (cmd[1] >= 0) close(cmd[1]);
  Worker w;
  w.pid = pid;
  w.cmd = cmd[0];
  w.res = res[0];
  w.busy = job;
  w.started = Clock::now();
  return w;
}

void Dispatch(Worker& w, size_t job, bool last) {
  const std::uint64_t index = job;
  w.busy = job;
  w.started = Clock::now();
  // A worker that died meanwhile does not take it: its end then costs it this job.
  while (send(w.cmd, &index, sizeof index, MSG_NOSIGNAL) < 0 && errno == EINTR) {
  }
  if (last) {
    close(w.cmd);  // no job follows: the worker exits after this one
    w.cmd = -1;
  }
}

// The busy job's answer, once all of it has arrived.
std::optional<JobEnd> TakeAnswer(Worker& w) {
  if (w.in.size() < kHeader) return std::nullopt;
  std::uint64_t n = 0;
  std::memcpy(&n, w.in.data() + 1, sizeof n);
  if (w.in.size() - kHeader < n) {
    w.in.reserve(kHeader + n);
    return std::nullopt;
  }
  const bool returned = static_cast<std::uint8_t>(w.in[0]) == kReturned;
  std::string payload = w.in.substr(kHeader, n);
  w.in.erase(0, kHeader + n);
  JobEnd end;
  if (returned) {
    end.bytes = std::move(payload);
  } else {
    end.failure = std::move(payload);
  }
  return end;
}

std::string HowItEnded(int status) {
  if (WIFSIGNALED(status)) {
    return "worker crashed: signal " + std::to_string(WTERMSIG(status)) + " (" +
           strsignal(WTERMSIG(status)) + ")";
  }
  const int code = WEXITSTATUS(status);
  return "worker exited with code " + std::to_string(code) +
         (code == 0 ? " before its run ended" : "");
}

// With a timeout: kills every worker past it, and returns how long poll may wait for the next
// one to fall due (-1: no timeout, or nothing running).
int KillLateWorkers(std::vector<Worker>& workers, double timeout_s) {
  if (!(timeout_s > 0)) return -1;
  const Clock::time_point now = Clock::now();
  int wait_ms = -1;
  for (Worker& w : workers) {
    if (!w.busy || w.killed_for_time) continue;
    const double left_s = timeout_s - std::chrono::duration<double>(now - w.started).count();
    if (left_s <= 0) {
      kill(w.pid, SIGKILL);  // its pipe then reads EOF, and the job is recorded as timed out
      w.killed_for_time = true;
      continue;
    }
    const int ms = static_cast<int>(std::ceil(std::min(left_s, 3600.0) * 1000.0));
    wait_ms = wait_ms < 0 ? ms : std::min(wait_ms, ms);
  }
  return wait_ms;
}

}  // namespace

void RunInWorkers(size_t count, const WorkerPoolDef& def,
                  const std::function<std::string(size_t job)>& work,
                  const std::function<void(size_t job, JobEnd end)>& done) {
  const size_t slots = static_cast<size_t>(std::max(1, def.workers));
  std::vector<Worker> workers;
  size_t next = 0;
  const auto start = [&] {
    const size_t job = next++;
    workers.push_back(Spawn(job, !def.process_per_job && next < count, workers, work));
  };
  try {
    while (next < count && workers.size() < slots) start();
    while (!workers.empty()) {
      const int wait_ms = KillLateWorkers(workers, def.job_timeout_s);
      std::vector<pollfd> fds;
      for (const Worker& w : workers) fds.push_back({w.res, POLLIN, 0});
      if (poll(fds.data(), fds.size(), wait_ms) < 0) {
        if (errno == EINTR) continue;
        throw SystemError("poll");
      }
      // Backwards: a worker that ends is erased, and its replacement appended behind the rest.
      for (size_t i = workers.size(); i-- > 0;) {
        if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        Worker& w = workers[i];
        char buf[1 << 16];
        const ssize_t n = read(w.res, buf, sizeof buf);
        if (n < 0 && errno == EINTR) continue;
        if (n > 0) {
          w.in.append(buf, static_cast<size_t>(n));
          std::optional<JobEnd> end = w.busy ? TakeAnswer(w) : std::nullopt;
          if (!end) continue;
          const size_t job = *w.busy;
          w.busy.reset();
          // The next job first, so that the worker runs it while this process records this one;
          // none to a worker killed for time just after it answered (it is replaced instead).
          if (w.cmd >= 0 && next < count && !w.killed_for_time) {
            Dispatch(w, next, next + 1 == count);
            ++next;
          } else if (w.cmd >= 0) {
            close(w.cmd);  // no job follows: the worker exits
            w.cmd = -1;
          }
          done(job, std::move(*end));
          continue;
        }
        // End of file: the worker exited (no job left for it) or died during its job.
        int status = 0;
        waitpid(w.pid, &status, 0);
        close(w.res);
        if (w.cmd >= 0) close(w.cmd);
        const std::optional<size_t> lost = w.busy;
        const bool timed_out = w.killed_for_time;
        workers.erase(workers.begin() + static_cast<long>(i));
        if (lost) {
          JobEnd end;
          end.timed_out = timed_out;
          if (timed_out) {
            std::ostringstream limit;
            limit << "timed out after " << def.job_timeout_s << " s";
            end.failure = limit.str();
          } else {
            end.failure = HowItEnded(status);
          }
          done(*lost, std::move(end));
        }
        if (next < count) start();
      }
    }
  } catch (...) {
    for (Worker& w : workers) {
      kill(w.pid, SIGKILL);
      waitpid(w.pid, nullptr, 0);
      close(w.res);
      if (w.cmd >= 0) close(w.cmd);
    }
    throw;
  }
}

}  // namespace brakelab
