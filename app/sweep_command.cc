#include "brakelab/app/sweep_command.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <ostream>
#include <set>
#include <sstream>
#include <thread>

#include "brakelab/app/commands.h"
#include "brakelab/app/fd_io.h"
#include "brakelab/app/out_dir.h"
#include "brakelab/app/output.h"
#include "brakelab/app/parallel_runs.h"
#include "brakelab/app/progress.h"
#include "brakelab/app/publish.h"
#include "brakelab/app/worker_pool.h"
#include "brakelab/config/scene_loader.h"
#include "brakelab/config/sweep.h"
#include "brakelab/sim/run.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;

// results.csv: run id, the axes, status and error, then the sweep's metrics
// (sim/metrics.h).
// The columns follow the base scene's vehicle: the car adds its heading, yaw-rate and lateral
// metrics (a sweep cannot vary vehicle.type, so every run has the base's layout).
bool SweepIsCar(const Sweep& sw) {
  try {
    return LoadScene(sw.base_path, sw.base_overrides).is_car();
  } catch (const SceneError&) {
    return false;  // the base alone does not load: its runs fail and are recorded as such
  }
}
std::string MetricHeader(bool car) { return "status,error," + MetricColumns(kInSweep, car); }
size_t SweepMetricCount(bool car) {
  size_t n = 0;
  for (const MetricDef& m : Metrics()) n += (m.uses & kInSweep) && Reports(m, car) ? 1 : 0;
  return n;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c == '\n' || c == '\r' ? ' ' : c;
  }
  return out + "\"";
}

// A TOML value as a CSV cell: strings lose their quotes.
std::string Cell(const std::string& toml_value) {
  if (toml_value.size() < 2 || toml_value.front() != '"' || toml_value.back() != '"') {
    return toml_value;
  }
  std::string out;
  for (size_t i = 1; i + 1 < toml_value.size(); ++i) {
    if (toml_value[i] == '\\' && i + 2 < toml_value.size()) ++i;  // unescape \\ and \"
    out += toml_value[i];
  }
  return out;
}

std::string Header(const Sweep& sw) {
  std::string h = "run_id";
  for (const auto& c : sw.columns) h.append(",").append(CsvField(c));
  return h + "," + MetricHeader(SweepIsCar(sw));
}

std::string RowPrefix(const SweepRun& r) {
  std::string row = std::to_string(r.id);
  for (const auto& [k, v] : r.values) row.append(",").append(CsvField(Cell(v)));
  return row;
}

std::string FailedRow(const SweepRun& r, const std::string& error, bool car) {
  return RowPrefix(r) + ",failed," + CsvField(error) + std::string(SweepMetricCount(car), ',') +
         "\n";
}

// One sweep run's results row; a run that fails throws (its row is then FailedRow).
std::string RunOne(const Sweep& sw, const SweepRun& r, bool car) {
  const Scene scene = LoadSweepRunScene(sw, r);
  if (scene.is_car() != car) {
    throw std::runtime_error("vehicle.type differs from the base scene's (it cannot be swept)");
  }
  DiscardTrace no_trace;  // a results row needs only the summary
  const RunResult res = RunScene(scene, &no_trace);
  const RunSummary& s = res.summary;
  std::string row = RowPrefix(r) + ",ok,";
  for (const MetricDef& m : Metrics()) {
    if (!(m.uses & kInSweep) || !Reports(m, car)) continue;
    row += ',';
    row += CsvField(MetricCsvValue(m, s));
  }
  return row + "\n";
}

// The status field of a results row: after run_id and the `axes` axis values, which CsvField
// quotes when they hold a comma or a quote.
std::string StatusOf(const std::string& row, size_t axes) {
  size_t i = 0;  // start of the current field
  for (size_t field = 0; field < axes + 1 && i < row.size(); ++field) {
    if (row[i] == '"') {  // quoted: runs to the quote not followed by another ("" escapes one)
      ++i;
      while (i < row.size() && !(row[i] == '"' && (i + 1 == row.size() || row[i + 1] != '"'))) {
        i += row[i] == '"' ? 2 : 1;
      }
      ++i;  // the closing quote
    } else {
      while (i < row.size() && row[i] != ',') ++i;
    }
    ++i;  // the comma
  }
  if (i >= row.size()) return {};
  return row.substr(i, row.find(',', i) - i);
}

struct Existing {
  std::string header;
  std::map<long, std::string> rows;  // run_id → full line with '\n'
};

// Splits a line as CsvField writes it (a quoted field doubles its quotes); nothing if malformed.
std::optional<std::vector<std::string>> SplitCsv(const std::string& line) {
  std::vector<std::string> fields;
  size_t i = 0;
  for (;;) {
    std::string f;
    if (i < line.size() && line[i] == '"') {
      for (++i;; ++i) {
        if (i >= line.size()) return std::nullopt;  // no closing quote
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            f += '"';
            ++i;
            continue;
          }
          ++i;
          break;
        }
        f += line[i];
      }
      if (i < line.size() && line[i] != ',') return std::nullopt;
    } else {
      while (i < line.size() && line[i] != ',') f += line[i++];
    }
    fields.push_back(std::move(f));
    if (i >= line.size()) return fields;
    ++i;  // the comma
  }
}

constexpr const char* kStatuses[] = {"ok", "failed"};

// What a results row must be to count as a run: the header's field count, a
// run id that is an integer of the sweep (and, resuming, of this shard, with that run's axis
// values), and a known status. Anything else (a garbled or foreign line) is dropped.
struct RowCheck {
  long total_runs = 0;
  const Sweep* sweep = nullptr;  // resuming: the sweep whose runs the rows must be
  int shard_k = 1, shard_m = 1;
};

std::string RowProblem(const std::string& row, const std::vector<std::string>& header,
                       const RowCheck& c) {
  const auto fields = SplitCsv(row);
  if (!fields) return "a quoted field is not closed";
  if (fields->size() != header.size()) {
    return std::to_string(fields->size()) + " fields where the header has " +
           std::to_string(header.size());
  }
  const std::string& id_text = fields->front();
  if (id_text.empty() || id_text.size() > 12 ||
      id_text.find_first_not_of("0123456789") != std::string::npos) {
    return "run_id '" + id_text + "' is not a run number";
  }
  const long id = std::stol(id_text);
  if (id >= c.total_runs) {
    return "run_id " + id_text + " is beyond the sweep's " + std::to_string(c.total_runs) + " runs";
  }
  if (c.sweep) {
    if (id % c.shard_m != c.shard_k - 1) {
      return "run " + id_text + " is not in shard " + std::to_string(c.shard_k) + "/" +
             std::to_string(c.shard_m);
    }
    const std::string prefix = RowPrefix(c.sweep->runs[static_cast<size_t>(id)]) + ",";
    if (row.compare(0, prefix.size(), prefix) != 0) {
      return "its axis values are not those of run " + id_text;
    }
  }
  const auto status = std::find(header.begin(), header.end(), "status");
  if (status != header.end()) {
    const std::string& s = (*fields)[static_cast<size_t>(status - header.begin())];
    if (std::find(std::begin(kStatuses), std::end(kStatuses), s) == std::end(kStatuses)) {
      return "status '" + s + "' is neither ok nor failed";
    }
  }
  return "";
}

// Reads a results journal; a torn last line (interrupted write) is dropped and truncated away.
// A row that fails RowCheck is dropped with a warning on `warn` (`fate` says what follows).
Existing ReadResults(const fs::path& path, bool truncate_torn, const RowCheck& check,
                     std::ostream& warn, const std::string& fate) {
  Existing e;
  std::ifstream in(path, std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t complete = all.rfind('\n');
  complete = complete == std::string::npos ? 0 : complete + 1;
  if (truncate_torn && complete < all.size()) fs::resize_file(path, complete);
  std::istringstream lines(all.substr(0, complete));
  std::string line;
  std::vector<std::string> header;
  for (long number = 1; std::getline(lines, line); ++number) {
    if (number == 1) {
      e.header = line;
      header = SplitCsv(line).value_or(std::vector<std::string>{});
      continue;
    }
    if (line.empty()) continue;
    if (const std::string why = RowProblem(line, header, check); !why.empty()) {
      warn << "warning: " << path.string() << ":" << number
           << ": dropped a row that is not a row of this sweep (" << why << "); " << fate << "\n";
      continue;
    }
    const long id = std::strtol(line.c_str(), nullptr, 10);
    e.rows.insert_or_assign(id, line + "\n");  // a retried run: its latest row counts
  }
  return e;
}

std::string ManifestText(const Sweep& sw, int k, int m) {
  std::ostringstream o;
  o << "fingerprint = " << std::hex << sw.fingerprint << std::dec << "\nruns = " << sw.runs.size()
    << "\nshard = " << k << "/" << m << "\nsweep = " << sw.source << "\n";
  return o.str();
}

std::map<std::string, std::string> ReadManifest(const fs::path& p) {
  std::map<std::string, std::string> m;
  std::ifstream in(p);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find(" = ");
    if (eq != std::string::npos) m[line.substr(0, eq)] = line.substr(eq + 3);
  }
  return m;
}

std::string SortedFile(const std::string& header, const std::map<long, std::string>& rows) {
  std::string out = header + "\n";
  for (const auto& [id, row] : rows) out += row;
  return out;
}

}  // namespace

bool ParseShard(const std::string& text, int& k, int& m, std::string* why) {
  auto fail = [&](const std::string& message) {
    if (why) *why = message + ", got '" + text + "'";
    return false;
  };
  const auto slash = text.find('/');
  if (slash == std::string::npos) return fail("expected K/M with 1 <= K <= M");
  char* end = nullptr;
  errno = 0;
  const long a = std::strtol(text.c_str(), &end, 10);
  if (end != text.c_str() + slash || slash == 0 || errno)
    return fail("expected K/M with 1 <= K <= M");
  const long b = std::strtol(text.c_str() + slash + 1, &end, 10);
  if (*end != '\0' || end == text.c_str() + slash + 1 || errno) {
    return fail("expected K/M with 1 <= K <= M");
  }
  if (b < 1 || b > kMaxShards) {
    return fail("expected at most " + std::to_string(kMaxShards) +
                " shards (a sweep has at most that many runs)");
  }
  if (a < 1 || a > b) return fail("expected K/M with 1 <= K <= M");
  k = static_cast<int>(a);
  m = static_cast<int>(b);
  return true;
}

bool ParseRunTimeout(const std::string& text, double& seconds, std::string* why) {
  char* end = nullptr;
  const double s = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(s) || !(s > 0)) {
    if (why) *why = "expected a finite number of seconds > 0, got '" + text + "'";
    return false;
  }
  seconds = s;
  return true;
}

int SweepCommand(const SweepOptions& opts, std::ostream& out, std::ostream& err) {
  if (!(opts.run_timeout_s >= 0) || !std::isfinite(opts.run_timeout_s)) {
    err << "error: --run-timeout: expected a finite number of seconds > 0\n";
    return kExitBadInput;
  }
  Sweep sw;
  try {
    sw = LoadSweep(opts.sweep_path, opts.overrides);
  } catch (const SceneError& e) {
    err << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  const std::vector<SweepRun> runs = ShardRuns(sw, opts.shard_k, opts.shard_m);
  const fs::path dir(opts.out_dir);
  const fs::path results = dir / "results.csv", manifest = dir / "sweep.manifest";
  const bool car = SweepIsCar(sw);
  const std::string header = Header(sw),
                    manifest_text = ManifestText(sw, opts.shard_k, opts.shard_m);
  // One sweep at a time in DIR (two at once would both compute every run), from before it reads
  // the folder to the end.
  const auto lock = ClaimOutDir(dir, err);
  if (!lock) return kExitBadInput;

  // Resume: the folder must hold this very sweep and shard.
  std::set<long> done;
  const bool has_manifest = fs::exists(manifest), has_results = fs::exists(results);
  if (has_results && !has_manifest) {
    err << "error: " << results.string() << " has no sweep.manifest beside it (was it deleted?), "
        << "so which sweep wrote it cannot be checked; restore " << manifest.string()
        << " or use a new --out\n";
    return kExitBadInput;
  }
  if (has_manifest) {
    const auto m = ReadManifest(manifest);
    std::ostringstream fp;
    fp << std::hex << sw.fingerprint;
    const std::string shard = std::to_string(opts.shard_k) + "/" + std::to_string(opts.shard_m);
    if (m.count("fingerprint") == 0 || m.count("shard") == 0) {
      err << "error: " << manifest.string() << " is not a sweep manifest (no fingerprint or "
          << "shard line); use a new --out\n";
      return kExitBadInput;
    }
    if (m.at("fingerprint") != fp.str()) {
      err << "error: " << dir.string() << " holds results of another sweep (" << manifest.string()
          << "); use a new --out\n";
      return kExitBadInput;
    }
    if (m.at("shard") != shard) {
      err << "error: " << dir.string() << " holds shard " << m.at("shard") << " of this sweep, not "
          << shard << " (" << manifest.string() << "); use a new --out\n";
      return kExitBadInput;
    }
    if (has_results) {
      const RowCheck check{static_cast<long>(sw.runs.size()), &sw, opts.shard_k, opts.shard_m};
      const Existing e =
          ReadResults(results, /*truncate_torn=*/true, check, err, "its run will be run again");
      if (!e.header.empty() && e.header != header) {
        err << "error: " << results.string() << " has another header; use a new --out\n";
        return kExitBadInput;
      }
      for (const auto& [id, row] : e.rows) {
        if (!(opts.retry_failed && StatusOf(row, sw.columns.size()) == "failed")) done.insert(id);
      }
    }
  }
  std::vector<long> todo;
  for (size_t i = 0; i < runs.size(); ++i) {
    if (!done.count(runs[i].id)) todo.push_back(static_cast<long>(i));
  }

  try {
    WriteFileAtomic(manifest, manifest_text);
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return kExitRunFailed;
  }
  const int fd = open(results.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) {
    err << "error: cannot open " << results.string() << ": " << std::strerror(errno) << "\n";
    return kExitRunFailed;
  }
  if (lseek(fd, 0, SEEK_END) == 0) WriteAll(fd, (header + "\n").data(), header.size() + 1);

  const long already = static_cast<long>(runs.size() - todo.size());
  out << "sweep " << sw.source << ": " << sw.runs.size() << " runs, shard " << opts.shard_k << "/"
      << opts.shard_m << " has " << runs.size() << ", " << already << " already done\n";
  const int jobs = opts.jobs > 0
                       ? opts.jobs
                       : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  // A reader of `out` that goes away (a closed pipe) must not end the sweep: its rows still go to
  // results.csv.
  signal(SIGPIPE, SIG_IGN);
  ProgressBar bar("sweep", static_cast<long>(runs.size()), already);
  long finished = already, failed = 0;
  auto record = [&](const std::string& row) {
    WriteAll(fd, row.data(), row.size());  // one write per row: O_APPEND keeps rows whole
    ++finished;
    if (StatusOf(row, sw.columns.size()) == "failed") ++failed;
    bar.Update(finished);
  };
  // Persistent workers, one run after another; a run that crashes or times out costs its worker,
  // which is replaced.
  WorkerPoolDef pool;
  pool.workers = jobs;
  pool.job_timeout_s = opts.run_timeout_s;
  try {
    RunInWorkers(
        todo.size(), pool,
        [&](size_t job) {
          const SweepRun& r = runs[static_cast<size_t>(todo[job])];
          if (opts.before_run) opts.before_run(r.id);
          return RunOne(sw, r, car);
        },
        [&](size_t job, JobEnd end) {
          if (!end.failure) return record(end.bytes);
          const std::string why = end.timed_out ? *end.failure + " (--run-timeout)" : *end.failure;
          record(FailedRow(runs[static_cast<size_t>(todo[job])], why, car));
        });
  } catch (const std::exception& e) {
    close(fd);
    err << "error: " << e.what() << "\n";
    return kExitRunFailed;
  }
  bar.Finish();
  close(fd);

  // All runs of the shard are in: rewrite the journal sorted by run_id, atomically.
  const RowCheck check{static_cast<long>(sw.runs.size()), &sw, opts.shard_k, opts.shard_m};
  std::ostringstream dropped;  // already reported when the sweep resumed
  const Existing e = ReadResults(results, false, check, dropped, "");
  try {
    WriteFileAtomic(results, SortedFile(header, e.rows));
  } catch (const std::exception& ex) {
    err << "error: " << ex.what() << "\n";
    return kExitRunFailed;
  }
  out << "done: " << e.rows.size() << " rows (" << failed << " failed this time) in "
      << results.string() << "\n";
  // A sweep none of whose runs gave a result is a failure, not a result: exit 1, so a script
  // does not carry on with a table of errors.
  const bool any_ok = std::any_of(e.rows.begin(), e.rows.end(), [&](const auto& row) {
    return StatusOf(row.second, sw.columns.size()) == "ok";
  });
  if (!e.rows.empty() && !any_ok) {
    err << "error: every run of the sweep failed (their errors are in " << results.string()
        << ")\n";
    return kExitRunFailed;
  }
  return kExitOk;
}

namespace {

// Whether two folder names are one folder: the same canonical path, or the same file on disk.
bool SameFolder(const fs::path& a, const fs::path& b) {
  std::error_code ec1, ec2;
  if (fs::exists(a, ec1) && fs::exists(b, ec2)) return fs::equivalent(a, b, ec1);
  return fs::weakly_canonical(a, ec1) == fs::weakly_canonical(b, ec2) && !ec1 && !ec2;
}

}  // namespace

int MergeCommand(const std::string& out_dir, const std::vector<std::string>& shard_dirs,
                 std::ostream& out, std::ostream& err) {
  if (shard_dirs.empty()) {
    err << "error: merge: expected at least one shard folder\n";
    return kExitBadInput;
  }
  const fs::path dir(out_dir);
  // Merging into an input would overwrite it with the merge, losing its rows.
  for (const std::string& d : shard_dirs) {
    if (SameFolder(dir, d)) {
      err << "error: merge: --out " << out_dir << " is also an input (" << d
          << "); merge into a new folder\n";
      return kExitBadInput;
    }
  }
  const auto lock = ClaimOutDir(dir, err);
  if (!lock) return kExitBadInput;
  // ... and into a folder that already holds results, finished or not, would replace them.
  for (const char* name : {"results.csv", "sweep.manifest"}) {
    if (fs::exists(dir / name)) {
      err << "error: merge: --out " << out_dir << " already holds sweep results ("
          << (dir / name).string() << "); merge into a new folder\n";
      return kExitBadInput;
    }
  }
  std::string fingerprint, header, total;
  std::map<long, std::string> rows;
  for (const std::string& d : shard_dirs) {
    const auto m = ReadManifest(fs::path(d) / "sweep.manifest");
    if (!m.count("fingerprint") || !m.count("runs") || !fs::exists(fs::path(d) / "results.csv")) {
      err << "error: " << d << ": not a sweep output folder (sweep.manifest, results.csv)\n";
      return kExitBadInput;
    }
    if (fingerprint.empty()) {
      fingerprint = m.at("fingerprint");
      total = m.at("runs");
    } else if (m.at("fingerprint") != fingerprint) {
      err << "error: " << d << ": a different sweep than " << shard_dirs.front() << "\n";
      return kExitBadInput;
    }
    const RowCheck check{std::strtol(total.c_str(), nullptr, 10)};
    const Existing e =
        ReadResults(fs::path(d) / "results.csv", false, check, err, "it is not merged");
    if (header.empty()) header = e.header;
    if (e.header != header) {
      err << "error: " << d << ": results.csv has another header\n";
      return kExitBadInput;
    }
    for (const auto& [id, row] : e.rows) rows.emplace(id, row);  // first one wins
  }
  // The manifest last: a folder with a manifest holds the whole merge (app/publish.h).
  try {
    Publication pub(dir, "sweep.manifest");
    pub.Write("results.csv", SortedFile(header, rows));
    pub.Write("sweep.manifest",
              "fingerprint = " + fingerprint + "\nruns = " + total + "\nshard = merged\n");
    pub.Commit();
  } catch (const std::exception& e) {
    err << "error: merge: " << e.what() << "\n";
    return kExitRunFailed;
  }
  const long expected = std::strtol(total.c_str(), nullptr, 10);
  out << "merged " << shard_dirs.size() << " folders: " << rows.size() << " of " << expected
      << " runs into " << (dir / "results.csv").string() << "\n";
  if (static_cast<long>(rows.size()) < expected) {
    // The merged table is written, but it is not the whole sweep: exit 1.
    err << "error: merge: missing " << expected - static_cast<long>(rows.size())
        << " runs (re-run their shards; finished runs are skipped)\n";
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace brakelab
