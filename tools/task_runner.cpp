#include "tools/task_runner.hpp"

#include <elf.h>
#include <fcntl.h>
#include <link.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <regex>
#include <sstream>

#include "launcher/programs.hpp"
#include "tools/sweep_command.hpp"

#ifndef AUVSIM_VERSION
#define AUVSIM_VERSION "unknown"
#endif

namespace auvsim::cli {

namespace fs = std::filesystem;
using tasks::json;
using Clock = std::chrono::steady_clock;

namespace {

/// The linker's GNU build ID of this executable (a hash of its contents: `readelf -n`), in hex;
/// empty if it has none.
std::string GnuBuildId() {
  std::string id;
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t /*size*/, void* out) -> int {
        for (ElfW(Half) k = 0; k < info->dlpi_phnum; ++k) {
          const ElfW(Phdr)& ph = info->dlpi_phdr[k];
          if (ph.p_type != PT_NOTE) continue;
          const auto* p = reinterpret_cast<const unsigned char*>(info->dlpi_addr + ph.p_vaddr);
          const unsigned char* end = p + ph.p_memsz;
          while (p + sizeof(ElfW(Nhdr)) <= end) {
            const auto* note = reinterpret_cast<const ElfW(Nhdr)*>(p);
            const unsigned char* name = p + sizeof(ElfW(Nhdr));
            const unsigned char* desc = name + ((note->n_namesz + 3U) & ~3U);
            if (note->n_type == NT_GNU_BUILD_ID && note->n_namesz == 4 &&
                std::memcmp(name, "GNU", 4) == 0) {
              auto* hex = static_cast<std::string*>(out);
              for (ElfW(Word) b = 0; b < note->n_descsz; ++b) {
                char buf[3];
                std::snprintf(buf, sizeof buf, "%02x", desc[b]);
                *hex += buf;
              }
              return 1;
            }
            p = desc + ((note->n_descsz + 3U) & ~3U);
          }
        }
        return 1;  // the first object is the executable: stop there
      },
      &id);
  return id;
}

}  // namespace

const std::string& VersionString() {
  static const std::string version = [] {
    const std::string id = GnuBuildId();
    return std::string("auvsim " AUVSIM_VERSION " build ") + (id.empty() ? "unknown" : id);
  }();
  return version;
}

namespace {

std::string FormatDuration(double s) {
  char buf[32];
  if (s < 60.0) {
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  } else if (s < 3600.0) {
    std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s / 60.0),
                  static_cast<int>(s) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s / 3600.0),
                  (static_cast<int>(s) / 60) % 60);
  }
  return buf;
}

/// The progress line: runs done of the sweep (those resumed included), the ETA from the pace
/// of this invocation's runs. At most two lines a second; calls are serialised by the caller.
class Progress {
 public:
  Progress(const RunnerOptions& o, std::size_t total, std::size_t before)
      : o_(o), total_(total), before_(before) {}
  void Done(std::size_t ran_here) {
    if (o_.quiet) return;
    const std::size_t done = before_ + ran_here;
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0_).count();
    if (done < total_ && elapsed - last_print_ < 0.5) return;
    last_print_ = elapsed;
    const double eta = elapsed / static_cast<double>(std::max<std::size_t>(ran_here, 1)) *
                       static_cast<double>(total_ - done);
    std::fprintf(stderr, "\r%s: %zu/%zu runs (%3.0f%%), %s elapsed, ETA %s   ", o_.label.c_str(),
                 done, total_, 100.0 * static_cast<double>(done) / static_cast<double>(total_),
                 FormatDuration(elapsed).c_str(), FormatDuration(eta).c_str());
    std::fflush(stderr);
  }
  [[nodiscard]] double Elapsed() const {
    return std::chrono::duration<double>(Clock::now() - t0_).count();
  }

 private:
  const RunnerOptions& o_;
  std::size_t total_;
  std::size_t before_;
  Clock::time_point t0_ = Clock::now();
  double last_print_ = -1.0;
};

/// Runs the cluster client (python/auvsim_py/cluster.py) on `task_file`; every record line it
/// prints for one of `keys` (index -> key) goes to the sink. Returns the records received.
/// Throws ClusterError.
std::size_t RunClusterClient(const RunnerOptions& o, const fs::path& task_file,
                             const std::map<std::size_t, std::string>& keys, const RecordSink& sink,
                             Progress& progress) {
  const std::string package = FindShared("auvsim_py/cluster.py");
  if (package.empty()) {
    throw ClusterError("the cluster client auvsim_py/cluster.py is not in share/auvsim", true);
  }
  const std::string pythonpath = fs::path(package).parent_path().parent_path().string();
  const std::string python = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
  std::vector<std::string> args = {python,
                                   "-m",
                                   "auvsim_py.cluster",
                                   "--scheduler",
                                   o.cluster,
                                   "--tasks",
                                   task_file.string(),
                                   "--worker-auvsim",
                                   o.worker_auvsim,
                                   "--connect-timeout",
                                   std::to_string(o.cluster_timeout_s)};
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    throw ClusterError(std::string("pipe: ") + std::strerror(errno), false);
  }
  std::cout.flush();
  const pid_t pid = fork();
  if (pid < 0) throw ClusterError(std::string("fork: ") + std::strerror(errno), false);
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);  // the client dies with this process
    dup2(fds[1], STDOUT_FILENO);
    const int null_in = open("/dev/null", O_RDONLY);
    if (null_in >= 0) dup2(null_in, STDIN_FILENO);
    setenv("PYTHONPATH", pythonpath.c_str(), 1);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    const std::string msg = "auvsim: cannot run " + python + "\n";
    (void)!write(STDERR_FILENO, msg.data(), msg.size());
    _exit(127);
  }
  close(fds[1]);
  FILE* in = fdopen(fds[0], "r");
  std::string error;
  std::size_t ran = 0;
  char* line = nullptr;
  std::size_t cap = 0;
  while (getline(&line, &cap, in) > 0) {
    const json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) continue;
    if (j.contains("error")) {
      error = j["error"].is_string() ? j["error"].get<std::string>() : j["error"].dump();
      continue;
    }
    if (!j.contains("i") || !j["i"].is_number_unsigned() || !j.contains("key") ||
        !j.contains("record")) {
      continue;
    }
    const auto it = keys.find(j["i"].get<std::size_t>());
    if (it == keys.end() || j["key"] != it->second) continue;  // not one of ours
    try {
      sink(it->first, j["record"]);
    } catch (...) {  // the record cannot be kept (a full disk, a record unread): stop the client
      kill(pid, SIGTERM);
      free(line);
      fclose(in);
      while (waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
      }
      throw;
    }
    progress.Done(++ran);
  }
  free(line);
  fclose(in);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (rc == 0 && error.empty()) return ran;
  if (error.empty()) {
    error = rc == 127 ? "cannot start the cluster client (" + python + ")"
                      : "the cluster client ended with status " + std::to_string(rc);
  }
  throw ClusterError(error, rc == 2 || rc == 127);
}

}  // namespace

void CheckSchedulerAddress(const std::string& address) {
  static const std::regex re(R"(^(tcp://)?[A-Za-z0-9_.\-\[\]:]+:[0-9]{1,5}$)");
  if (!std::regex_match(address, re)) {
    throw ClusterError("--cluster '" + address + "': expected a scheduler address tcp://HOST:PORT",
                       true);
  }
}

double RunTasks(const tasks::TaskSet& set, const std::vector<std::size_t>& indices,
                const RunnerOptions& o, const std::function<json(std::size_t)>& run_local,
                const RecordSink& sink, const fs::path& work_dir, std::size_t total,
                std::size_t before) {
  Progress progress(o, total, before);
  if (indices.empty()) return 0.0;
  if (o.cluster.empty()) {
    ParallelFor(
        indices.size(), o.jobs, [&](std::size_t k) { sink(indices[k], run_local(indices[k])); },
        [&](std::size_t done) { progress.Done(done); });
  } else {
    CheckSchedulerAddress(o.cluster);
    std::map<std::size_t, std::string> keys;
    for (const std::size_t i : indices) keys[i] = RunKey(set.runs.at(i));
    const fs::path task_file = work_dir / "cluster_tasks.jsonl";
    WriteTaskFile(task_file, set, VersionString(), indices);
    std::size_t received = 0;
    try {
      received = RunClusterClient(o, task_file, keys, sink, progress);
    } catch (...) {
      std::error_code ec;
      fs::remove(task_file, ec);
      if (!o.quiet) std::fprintf(stderr, "\n");
      throw;
    }
    std::error_code ec;
    fs::remove(task_file, ec);
    if (received < indices.size()) {
      throw ClusterError("the cluster client ended with " +
                             std::to_string(indices.size() - received) + " runs not done",
                         false);
    }
  }
  if (!o.quiet) std::fprintf(stderr, "\n");
  return progress.Elapsed();
}

double RunPending(const tasks::TaskSet& set, RunStore& store, const RunnerOptions& o,
                  const std::function<json(std::size_t)>& run_local) {
  return RunTasks(
      set, store.Pending(), o, run_local, [&store](std::size_t i, json r) { store.Add(i, r); },
      store.path().parent_path(), store.size(), store.done());
}

void AddTaskCommand(CLI::App& app, TaskOptions& o) {
  CLI::App* t = app.add_subcommand(
      "task", "Run one task of a sweep (its JSON on stdin, its record on stdout)");
  t->group("");  // for the cluster workers and array jobs, not for people
  t->add_option("--tasks", o.tasks_file, "A task file (DIR/tasks.jsonl): run some of its runs");
  t->add_option("--index", o.index, "With --tasks: the runs A or A-B (0-based), one line each");
  t->add_flag("--serve", o.serve,
              "Tasks on stdin, one JSON line each, until it closes; one line out per task");
}

namespace {

/// "A" or "A-B" into [first, last]; false if malformed.
bool ParseIndexRange(const std::string& text, std::size_t* first, std::size_t* last) {
  static const std::regex re(R"(^([0-9]+)(-([0-9]+))?$)");
  std::smatch m;
  if (!std::regex_match(text, m, re)) return false;
  *first = std::stoul(m[1]);
  *last = m[3].matched ? std::stoul(m[3]) : *first;
  return *first <= *last;
}

int RunTaskFile(const TaskOptions& o) {
  std::size_t first = 0, last = 0;
  if (!ParseIndexRange(o.index, &first, &last)) {
    std::cerr << "auvsim task: --index '" << o.index << "': expected A or A-B (0-based)\n";
    return kExitBadInput;
  }
  std::ifstream in(o.tasks_file);
  std::string line;
  if (!in || !std::getline(in, line)) {
    std::cerr << "auvsim task: cannot read " << o.tasks_file << '\n';
    return kExitBadInput;
  }
  const json header = json::parse(line, nullptr, false);
  if (header.is_discarded() || !header.contains("auvsim_tasks")) {
    std::cerr << "auvsim task: " << o.tasks_file << " is not a task file\n";
    return kExitBadInput;
  }
  if (header.value("version", "") != VersionString()) {
    std::cerr << "auvsim task: " << o.tasks_file << " was written by '"
              << header.value("version", "") << "', this is '" << VersionString() << "'\n";
    return kExitBadInput;
  }
  for (std::size_t n = 0; std::getline(in, line); ++n) {
    if (n < first || n > last) continue;
    const json r = json::parse(line, nullptr, false);
    if (r.is_discarded() || !r.contains("run")) {
      std::cerr << "auvsim task: " << o.tasks_file << ": line " << n + 2 << " is not a run\n";
      return kExitBadInput;
    }
    const json task = {{"kind", header["kind"]}, {"common", header["common"]}, {"run", r["run"]}};
    const json out = {{"i", r["i"]}, {"key", r["key"]}, {"record", tasks::RunTask(task)}};
    std::cout << out.dump() << '\n' << std::flush;
  }
  return kExitOk;
}

/// --serve: a task a line, {"record": ...} or {"task_error": "..."} a line, until stdin closes.
/// Ends with its parent (the worker that started it).
int ServeTasks() {
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  std::string line;
  while (std::getline(std::cin, line)) {
    if (line.empty()) continue;
    json out;
    const json task = json::parse(line, nullptr, false);
    if (task.is_discarded()) {
      out = {{"task_error", "the task is not JSON"}};
    } else {
      try {
        out = {{"record", tasks::RunTask(task)}};
      } catch (const tasks::TaskError& e) {
        out = {{"task_error", e.what()}};
      }
    }
    std::cout << out.dump() << '\n' << std::flush;
  }
  return kExitOk;
}

}  // namespace

int RunTaskCommand(const TaskOptions& o) {
  try {
    if (o.serve) return ServeTasks();
    if (!o.tasks_file.empty()) return RunTaskFile(o);
    const std::string text((std::istreambuf_iterator<char>(std::cin)),
                           std::istreambuf_iterator<char>());
    const json task = json::parse(text, nullptr, false);
    if (task.is_discarded()) {
      std::cerr << "auvsim task: the task on stdin is not JSON\n";
      return kExitBadInput;
    }
    std::cout << tasks::RunTask(task).dump() << '\n';
    return kExitOk;
  } catch (const tasks::TaskError& e) {
    std::cerr << "auvsim task: " << e.what() << '\n';
    return kExitBadInput;
  }
}

}  // namespace auvsim::cli
