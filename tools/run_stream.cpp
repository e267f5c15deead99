#include "tools/run_stream.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <stdio.h>

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <filesystem>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "common/experiments/run_output.hpp"

namespace auvsim::cli {

namespace {

constexpr const char* kFiles[] = {"trajectory.csv", "scenario.yaml", "summary.json"};

}  // namespace

struct RunDirectoryStream::Impl {
  // Samples handed over before a waiting writer is woken: each wake is a system call on the
  // engine's thread and, on a virtual machine, tens of microseconds on both CPUs.
  static constexpr std::size_t kBatch = 128;

  Impl(std::string run_dir, const Scenario& scenario) : dir(std::move(run_dir)), sc(scenario) {
    for (const VehicleSpec& v : sc.vehicles) ids.push_back(v.id);
    std::error_code ec;
    created = std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error(dir + ": cannot create run directory: " + ec.message());
    try {
      // Opened here, so that the file's buffer comes from this thread's heap.
      csv.emplace(Partial("trajectory.csv"), sc, ids);
      writer = std::thread([this] { Write(); });
    } catch (...) {
      csv.reset();
      RemovePartials();
      throw;
    }
    StartElsewhere();
  }

  [[nodiscard]] std::string Path(const char* name) const { return dir + "/" + name; }
  [[nodiscard]] std::string Partial(const char* name) const { return Path(name) + ".partial"; }

  /// A new thread is queued on its creator's CPU, and with the other CPUs idle the kernel may
  /// leave it there for milliseconds before one of them takes it (1.6 ms seen on a 2-CPU
  /// virtual machine), while the engine runs on that CPU: the writer is sent to the other CPUs
  /// at once, and allowed back on all of them once it runs (Write).
  void StartElsewhere() {
    SendAway();
    placed.store(true);
    placed.notify_one();
  }
  void SendAway() {
    if (pthread_getaffinity_np(pthread_self(), sizeof allowed, &allowed) != 0) return;
    const int cpu = sched_getcpu();
    if (cpu < 0 || CPU_COUNT(&allowed) < 2) return;
    const auto here = static_cast<std::size_t>(cpu);
    if (!CPU_ISSET(here, &allowed)) return;
    cpu_set_t others = allowed;
    CPU_CLR(here, &others);
    if (pthread_setaffinity_np(writer.native_handle(), sizeof others, &others) == 0) moved = true;
  }

  /// The writer's thread: scenario.yaml, then the rows as they are handed over, until the
  /// stream is closed and every row is written. After a failed write it writes nothing more.
  void Write() {
    placed.wait(false);  // StartElsewhere is done with this thread's CPUs
    if (moved.load()) pthread_setaffinity_np(pthread_self(), sizeof allowed, &allowed);
    try {
      WriteScenarioYaml(Partial("scenario.yaml"), sc);
    } catch (...) {
      error = std::current_exception();
    }
    std::size_t done = 0;
    for (bool last = false; !last;) {
      std::size_t available = 0;
      {
        std::unique_lock lock(mutex);
        rows_ready.wait(
            lock, [&] { return closed || head.load(std::memory_order_acquire) - done >= kBatch; });
        available = head.load(std::memory_order_acquire);
        last = closed;
      }
      for (; done < available && !error; ++done) {
        try {
          csv->Row(times[done], TruthRows::Row(cells + done * ids.size(), ids.size()));
        } catch (...) {
          error = std::current_exception();
        }
      }
    }
    if (!error) {
      try {
        csv->Close();
      } catch (...) {
        error = std::current_exception();
      }
    }
  }

  void Push(const RunRecord& rec) {
    if (rec.t.empty() || rec.ids != ids || rec.rows.size() != rec.t.size()) {
      throw std::logic_error("RunDirectoryStream: a record of other vehicles than the scenario's");
    }
    const std::size_t k = rec.t.size() - 1;  // the newest sample
    if (k == 0) {
      record = &rec;
      times = rec.t.data();
      cells = rec.rows[0].data();
    } else if (&rec != record || rec.t.data() != times ||
               rec.rows[k].data() != cells + k * ids.size()) {
      // Another record, or this one moved: the writer may be reading the old samples
      // (EngineOptions::on_sample says the engine keeps them in place).
      throw std::logic_error("RunDirectoryStream: the record moved during the run");
    }
    head.store(k + 1, std::memory_order_release);
    if ((k + 1) % kBatch == 0) {
      const std::lock_guard lock(mutex);
      rows_ready.notify_one();
    }
  }

  /// Tells the writer that no more samples come (it then writes the rest and ends).
  void Close() {
    const std::lock_guard lock(mutex);
    closed = true;
    rows_ready.notify_one();
  }

  void Join() {
    Close();
    if (writer.joinable()) writer.join();
  }

  /// <name>.partial becomes <name>. An earlier file of that name is swapped out and removed
  /// rather than renamed over: ext4 writes a file out to the disk before it replaces another by
  /// rename (auto_da_alloc), 1.5 ms for a paper run's trajectory.csv.
  void MoveIntoPlace(const char* name) const {
    const std::string from = Partial(name), to = Path(name);
    if (renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_EXCHANGE) == 0) {
      std::error_code ec;
      std::filesystem::remove(from, ec);  // the earlier file; left behind if it cannot go
      return;
    }
    std::error_code ec;
    std::filesystem::rename(from, to, ec);  // none yet, or no swapping on this file system
    if (ec) throw std::runtime_error(to + ": cannot move into place: " + ec.message());
  }

  void RemovePartials() noexcept {
    std::error_code ec;
    for (const char* name : kFiles) std::filesystem::remove(Partial(name), ec);
    if (created) std::filesystem::remove(dir, ec);  // only if empty
  }

  std::string dir;
  const Scenario& sc;
  std::vector<int> ids;
  bool created = false;   // the stream made `dir`
  bool finished = false;  // the files are in place
  std::optional<TrajectoryCsvWriter> csv;
  // The record's samples, read in place: the writer reads the first `head` of them, which the
  // engine no longer writes, and nothing of the record's vectors themselves.
  const RunRecord* record = nullptr;
  const double* times = nullptr;
  const TruthRow* cells = nullptr;
  std::atomic<std::size_t> head{0};  // samples handed over
  std::mutex mutex;
  std::condition_variable rows_ready;
  bool closed = false;              // under mutex
  std::exception_ptr error;         // the writer's; read after it has been joined
  cpu_set_t allowed{};              // the creator's CPUs (StartElsewhere)
  std::atomic<bool> moved{false};   // the writer was sent away from the creator's CPU
  std::atomic<bool> placed{false};  // StartElsewhere has finished
  std::thread writer;
};

RunDirectoryStream::RunDirectoryStream(std::string dir, const Scenario& sc)
    : impl_(std::make_unique<Impl>(std::move(dir), sc)) {}

RunDirectoryStream::~RunDirectoryStream() {
  impl_->Join();
  if (!impl_->finished) impl_->RemovePartials();
}

void RunDirectoryStream::Push(const RunRecord& rec) { impl_->Push(rec); }

RunMetrics RunDirectoryStream::Finish(const RunRecord& rec) {
  Impl& s = *impl_;
  s.Close();
  const RunMetrics m = ComputeMetrics(s.sc, rec);
  WriteSummaryJson(s.Partial("summary.json"), s.sc, rec, m);
  s.Join();
  if (s.error) std::rethrow_exception(s.error);
  if (s.head.load() != rec.t.size()) {
    throw std::logic_error("RunDirectoryStream: " + std::to_string(rec.t.size()) +
                           " samples recorded, " + std::to_string(s.head.load()) + " handed over");
  }
  for (const char* name : kFiles) s.MoveIntoPlace(name);
  s.finished = true;
  return m;
}

}  // namespace auvsim::cli
