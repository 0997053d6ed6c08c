#include "brakelab/app/parallel_runs.h"

#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <iostream>
#include <optional>
#include <span>
#include <thread>
#include <type_traits>
#include <variant>

#include "brakelab/app/fd_io.h"
#include "brakelab/app/scene_session.h"
#include "brakelab/plugin/core/car_run.h"
#include "brakelab/plugin/core/metrics.h"
#include "brakelab/plugin/core/text_format.h"
#include "brakelab/scenes/registry.h"

namespace brakelab {
namespace {

static_assert(std::is_trivially_copyable_v<TraceRow>, "trace rows travel as raw bytes");
static_assert(std::is_trivially_copyable_v<PlantLedger>, "the ledger travels as raw bytes");

// The wire format between a worker and the parent: a status byte, then either the error text or
// the result (strings length-prefixed, plain fields and the trace rows as raw bytes: both ends
// are the same executable).
class Writer {
 public:
  void Bytes(const void* p, size_t n) {
    if (n == 0) return;  // an empty vector's data() may be null
    const auto* c = static_cast<const char*>(p);
    buf_.append(c, n);
  }
  template <typename T>
  void Pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    Bytes(&v, sizeof v);
  }
  void String(const std::string& s) {
    Pod(static_cast<std::uint64_t>(s.size()));
    Bytes(s.data(), s.size());
  }
  const std::string& data() const { return buf_; }

 private:
  std::string buf_;
};

class Reader {
 public:
  explicit Reader(const std::string& data) : data_(data) {}
  void Bytes(void* p, size_t n) {
    if (n > data_.size() - at_) throw std::runtime_error("truncated result from a worker");
    if (n == 0) return;  // an empty vector's data() may be null (memcpy's arguments must not be)
    std::memcpy(p, data_.data() + at_, n);
    at_ += n;
  }
  template <typename T>
  T Pod() {
    T v;
    Bytes(&v, sizeof v);
    return v;
  }
  std::string String() {
    std::string s(Pod<std::uint64_t>(), '\0');
    Bytes(s.data(), s.size());
    return s;
  }

 private:
  const std::string& data_;
  size_t at_ = 0;
};

// Every metric of the table travels, so a parallel run's summary is the sequential one's.
// (The summary's metrics and each wheel's, from their tables in plugin/core/metrics.h.)
template <typename S>
struct EncodeField {
  Writer& w;
  const S& s;
  void operator()(std::string S::*f) const { w.String(s.*f); }
  template <typename T>
  void operator()(T S::*f) const {
    w.Pod(s.*f);
  }
};
template <typename S>
struct DecodeField {
  Reader& in;
  S& s;
  void operator()(std::string S::*f) const { s.*f = in.String(); }
  template <typename T>
  void operator()(T S::*f) const {
    s.*f = in.Pod<T>();
  }
};

std::string Encode(const RunResult& r) {
  Writer w;
  w.Pod(std::uint8_t{1});
  for (const MetricDef& m : Metrics()) std::visit(EncodeField<RunSummary>{w, r.summary}, m.field);
  w.Pod(static_cast<std::uint64_t>(r.summary.wheels.size()));
  for (const WheelSummary& ws : r.summary.wheels) {
    for (const WheelMetricDef& m : WheelMetrics())
      std::visit(EncodeField<WheelSummary>{w, ws}, m.field);
  }
  w.Pod(static_cast<std::uint64_t>(r.table.columns.size()));
  for (const std::string& c : r.table.columns) w.String(c);
  w.Pod(static_cast<std::uint64_t>(r.table.values.size()));
  w.Bytes(r.table.values.data(), r.table.values.size() * sizeof(double));
  w.Pod(r.ledger);
  w.Pod(static_cast<std::uint64_t>(r.trace.size()));
  w.Bytes(r.trace.data(), r.trace.size() * sizeof(TraceRow));
  return w.data();
}

RunResult Decode(const std::string& data) {
  Reader in(data);
  RunResult r;
  for (const MetricDef& m : Metrics()) std::visit(DecodeField<RunSummary>{in, r.summary}, m.field);
  r.summary.wheels.resize(in.Pod<std::uint64_t>());
  for (WheelSummary& ws : r.summary.wheels) {
    for (const WheelMetricDef& m : WheelMetrics())
      std::visit(DecodeField<WheelSummary>{in, ws}, m.field);
  }
  r.table.columns.resize(in.Pod<std::uint64_t>());
  for (std::string& c : r.table.columns) c = in.String();
  r.table.values.resize(in.Pod<std::uint64_t>());
  in.Bytes(r.table.values.data(), r.table.values.size() * sizeof(double));
  r.ledger = in.Pod<PlantLedger>();
  r.trace.resize(in.Pod<std::uint64_t>());
  in.Bytes(r.trace.data(), r.trace.size() * sizeof(TraceRow));
  return r;
}

struct Child {
  pid_t pid = -1;
  int fd = -1;
  size_t index = 0;
  std::string data;
};

Child Start(const std::function<RunResult()>& body, size_t index) {
  int p[2];
  if (pipe(p) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  // A worker that calls exit() (a plug-in may) flushes its copy of stdio's buffers: empty them
  // first, so nothing the parent printed comes out twice.
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    close(p[0]);
    // The worker ends with its parent: a parent killed by SIGKILL leaves no run going on.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    std::string out;
    try {
      out = Encode(body());
    } catch (const std::exception& e) {
      Writer w;
      w.Pod(std::uint8_t{0});
      w.String(e.what());
      out = w.data();
    }
    _exit(WriteAll(p[1], out.data(), out.size()) ? 0 : 3);
  }
  close(p[1]);
  return {pid, p[0], index, {}};
}

// Reads what the child wrote, reaps it, and turns it into a result or a failure message.
std::optional<std::string> Finish(Child& c, RunResult& result) {
  int status = 0;
  waitpid(c.pid, &status, 0);
  close(c.fd);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return WIFSIGNALED(status) ? "worker crashed: signal " + std::to_string(WTERMSIG(status)) +
                                     " (" + strsignal(WTERMSIG(status)) + ")"
                               : "worker exited with code " + std::to_string(WEXITSTATUS(status));
  }
  if (c.data.empty()) return std::string("worker exited with code 0 before its run ended");
  if (c.data[0] != 1) {
    Reader in(c.data);
    in.Pod<std::uint8_t>();
    return in.String();
  }
  result = Decode(c.data.substr(1));
  return std::nullopt;
}

}  // namespace

RunResult RunScene(const Scene& scene, TraceSink* sink) {
  SceneSession session(scene, CommandSource::kScene, sink);
  while (!session.done()) session.Step();
  return session.TakeResult();
}

RunResult RunInWorker(const std::function<RunResult()>& body) {
  Child c = Start(body, 0);
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = read(c.fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    c.data.append(buf, static_cast<size_t>(n));
  }
  RunResult result;
  if (std::optional<std::string> failure = Finish(c, result)) throw std::runtime_error(*failure);
  return result;
}

std::vector<RunResult> RunScenesKeepGoing(const std::vector<Scene>& scenes, int jobs,
                                          std::vector<std::optional<std::string>>& failures) {
  std::vector<RunResult> results(scenes.size());
  failures.assign(scenes.size(), std::nullopt);
  if (jobs <= 0) jobs = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  // A C plug-in may crash, abort or exit: its runs always go to workers, even one at a time.
  const bool plugin = std::any_of(scenes.begin(), scenes.end(),
                                  [](const Scene& s) { return !PluginLibraryPath(s).empty(); });
  if (!plugin && (jobs == 1 || scenes.size() <= 1)) {
    for (size_t i = 0; i < scenes.size(); ++i) {
      try {
        results[i] = RunScene(scenes[i]);
      } catch (const std::exception& e) {
        failures[i] = e.what();
      }
    }
    return results;
  }
  std::vector<Child> running;
  size_t next = 0;
  try {
    while (next < scenes.size() || !running.empty()) {
      while (next < scenes.size() && static_cast<int>(running.size()) < jobs) {
        const Scene& scene = scenes[next];
        running.push_back(Start([&scene] { return RunScene(scene); }, next));
        ++next;
      }
      std::vector<pollfd> fds;
      for (const Child& c : running) fds.push_back({c.fd, POLLIN, 0});
      if (poll(fds.data(), fds.size(), -1) < 0) {
        if (errno == EINTR) continue;
        throw std::runtime_error(std::string("poll: ") + std::strerror(errno));
      }
      for (size_t k = running.size(); k-- > 0;) {
        if (!(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        Child& c = running[k];
        char buf[1 << 16];
        const ssize_t n = read(c.fd, buf, sizeof buf);
        if (n < 0 && errno == EINTR) continue;
        if (n > 0) {
          c.data.append(buf, static_cast<size_t>(n));
          continue;
        }
        failures[c.index] = Finish(c, results[c.index]);
        running.erase(running.begin() + static_cast<long>(k));
      }
    }
  } catch (...) {
    for (Child& c : running) {
      kill(c.pid, SIGKILL);
      waitpid(c.pid, nullptr, 0);
      close(c.fd);
    }
    throw;
  }
  return results;
}

std::vector<RunResult> RunScenes(const std::vector<Scene>& scenes, int jobs) {
  std::vector<std::optional<std::string>> failures;
  std::vector<RunResult> results = RunScenesKeepGoing(scenes, jobs, failures);
  for (size_t i = 0; i < scenes.size(); ++i) {
    if (failures[i]) throw RunFailure(i, *failures[i]);
  }
  return results;
}

}  // namespace brakelab
