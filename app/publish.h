// Crash-safe outputs (docs/running.md "Hardening"). Every output file is written under a temporary
// name beside its final one (DIR/.NAME.tmp.PID), fsynced, and renamed into place, then DIR is
// fsynced. Files that belong together (a run's trace.csv and summary.json) are published as one
// unit: the old marker (summary.json) is removed first and the new one renamed last, so at no
// moment does DIR hold a summary.json beside a trace.csv that is not its own. A folder without
// summary.json holds a run that is being written or was interrupted.
//
// Temporary files are removed on every exit path that runs code: by destructors on an exception
// or an early return, and by a SIGINT/SIGTERM handler that unlinks the registered paths (unlink is
// async-signal-safe) before the signal's default action ends the process.
#ifndef BRAKELAB_APP_PUBLISH_H_
#define BRAKELAB_APP_PUBLISH_H_

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace brakelab {

// Registers `path` for removal should this process be stopped by SIGINT or SIGTERM (the handlers
// are installed on first use, unless the signal is ignored, as under nohup). Returns the slot for
// UnregisterTempPath, or -1 if the table is full or the path too long (it is then only removed by
// destructors).
int RegisterTempPath(const std::filesystem::path& path);
void UnregisterTempPath(int slot);

// Installs the SIGINT/SIGTERM handlers where the signal's action is the default (RegisterTempPath
// does this once by itself); idempotent.
void InstallTempFileCleanup();

// How many temporary paths are registered now (tests: every exit path leaves none).
int RegisteredTempPaths();

// A temporary file beside `final_path`, removed on destruction unless renamed into place.
class TempFile {
 public:
  explicit TempFile(std::filesystem::path final_path);
  TempFile(TempFile&& other) noexcept;
  TempFile& operator=(TempFile&&) = delete;
  TempFile(const TempFile&) = delete;
  ~TempFile();

  const std::filesystem::path& path() const { return tmp_; }
  const std::filesystem::path& final_path() const { return final_; }
  // Writes `contents` as the whole file (the file may instead be written through path()).
  void Write(const std::string& contents) const;
  // Flushes the file's data to the disk (fsync). Throws std::runtime_error.
  void Sync() const;
  // Renames the file onto its final path (after Sync). Throws std::runtime_error.
  void RenameIntoPlace();

 private:
  std::filesystem::path final_, tmp_;
  int slot_ = -1;
  bool live_ = true;  // the temporary file is ours to remove
};

// fsyncs a folder, so the renames inside it survive a power loss.
void SyncDir(const std::filesystem::path& dir);

// The files of one folder published together; `marker` (one of the names) is renamed last.
class Publication {
 public:
  Publication(std::filesystem::path dir, std::string marker);

  // Where to write `name`: a temporary file in the folder, written whole or progressively (a
  // streamed trace), removed unless Commit() publishes it.
  std::filesystem::path TempPath(const std::string& name);
  // Writes `name` whole.
  void Write(const std::string& name, const std::string& contents);
  // Removes `name` from the folder on Commit, while the old marker is gone and before any new
  // file is renamed in: a file of the previous outputs that these do not replace (a trace of the
  // other sim.trace_format), which must not stay beside the new marker.
  void Remove(const std::string& name);
  // fsyncs every file; removes the old marker (and fsyncs the folder), renames the other files,
  // then the marker; fsyncs the folder. Throws std::runtime_error (the temporary files are then
  // removed by the destructor).
  void Commit();

 private:
  std::filesystem::path dir_;
  std::string marker_;
  std::vector<std::pair<std::string, TempFile>> files_;
  std::vector<std::string> removed_;
};

}  // namespace brakelab

#endif  // BRAKELAB_APP_PUBLISH_H_
