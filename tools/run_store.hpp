// What a sweep has finished, on disk as it finishes: DIR/runs.jsonl, append-only, one JSON
// line per run, so an interrupted sweep (Ctrl-C, a killed process, a lost cluster) resumes
// from its directory without redoing a finished run (`--resume`).
//
//   line 1   {"auvsim_runs": 1, "kind": K, "runs": N, "definition": H, "version": V}
//   then     {"i": INDEX, "key": KEY, "record": {...}}   in the order the runs finished
//
// KEY is a hash of the run's task (sweep_tasks.hpp), H a hash of the whole task set (kind,
// common part, every run), V the `auvsim --version` of the build that made it. On resume the
// header must match this sweep's (else the directory is another sweep's, or another build's,
// and it is refused); a record counts only if its key is that of run INDEX; a last line cut
// short by a kill is dropped. Each record is one write(2) on an O_APPEND descriptor.
//
// DIR/tasks.jsonl is the task set itself (WriteTaskFile): what the cluster client and a Slurm
// array job (deploy/slurm/sweep_array.sh) read.
#pragma once

#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "tools/sweep_tasks.hpp"

namespace auvsim::cli {

/// The store cannot be opened or does not belong to this sweep; the message names the file.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// FNV-1a 64 of `text`, as 16 hex digits.
std::string HashText(std::string_view text, std::uint64_t h = 0xcbf29ce484222325ULL);

class RunStore {
 public:
  static constexpr const char* kFileName = "runs.jsonl";

  /// Opens DIR/runs.jsonl (DIR is made if missing). Without `resume` it starts anew (an
  /// earlier file is replaced); with it, the file must exist and be this sweep's.
  RunStore(const std::filesystem::path& dir, const tasks::TaskSet& set, const std::string& version,
           bool resume);
  ~RunStore();
  RunStore(const RunStore&) = delete;
  RunStore& operator=(const RunStore&) = delete;

  [[nodiscard]] std::size_t size() const { return keys_.size(); }
  [[nodiscard]] const std::string& Key(std::size_t i) const { return keys_.at(i); }
  [[nodiscard]] bool Has(std::size_t i) const;
  /// The record of a finished run (Has(i)).
  [[nodiscard]] const tasks::json& Record(std::size_t i) const;
  [[nodiscard]] std::size_t done() const;
  [[nodiscard]] std::size_t resumed() const { return resumed_; }  // records found on opening
  [[nodiscard]] std::vector<std::size_t> Pending() const;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

  /// Keeps run i's record and appends it to the file. Safe from several threads at once.
  /// Throws StoreError when the write fails.
  void Add(std::size_t i, tasks::json record);

 private:
  std::filesystem::path path_;
  std::vector<std::string> keys_;
  std::vector<std::optional<tasks::json>> records_;
  std::size_t resumed_ = 0;
  int fd_ = -1;
  mutable std::mutex mutex_;
};

/// Writes the task set's runs `indices` to `path` (header: kind, version, common part; then
/// {"i", "key", "run"} per run), atomically (a temporary file renamed).
void WriteTaskFile(const std::filesystem::path& path, const tasks::TaskSet& set,
                   const std::string& version, const std::vector<std::size_t>& indices);

/// The key of a run (its task's run part): what the store and the task file name it by.
std::string RunKey(const tasks::json& run);

}  // namespace auvsim::cli
