#include "tools/run_store.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

namespace auvsim::cli {

namespace fs = std::filesystem;
using tasks::json;

std::string HashText(std::string_view text, std::uint64_t h) {
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

namespace {

json Header(const tasks::TaskSet& set, const std::vector<std::string>& keys,
            const std::string& version) {
  std::string all = std::string(tasks::KindName(set.kind)) + '\n' + set.common.dump() + '\n';
  for (const std::string& k : keys) all += k + '\n';
  return {{"auvsim_runs", 1},
          {"kind", tasks::KindName(set.kind)},
          {"runs", keys.size()},
          {"definition", HashText(all)},
          {"version", version}};
}

void WriteAll(int fd, const std::string& text, const fs::path& path) {
  std::size_t off = 0;
  while (off < text.size()) {
    const ssize_t n = write(fd, text.data() + off, text.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw StoreError("cannot write " + path.string() + ": " + std::strerror(errno));
    off += static_cast<std::size_t>(n);
  }
}

/// `text` into `path` by a temporary file renamed over it.
void WriteAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << text;
    f.close();
    if (!f) throw StoreError("cannot write " + tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw StoreError("cannot rename " + tmp.string() + ": " + ec.message());
}

/// What differs between the file's header and this sweep's, for the refusal.
std::string Difference(const json& file, const json& mine) {
  const auto str = [](const json& j, const char* k) {
    return j.contains(k) ? (j[k].is_string() ? j[k].get<std::string>() : j[k].dump()) : "?";
  };
  if (str(file, "kind") != str(mine, "kind")) {
    return "it holds the runs of an `auvsim " + str(file, "kind") + "` search, this is a " +
           str(mine, "kind") + " search";
  }
  if (str(file, "version") != str(mine, "version")) {
    return "it was made by '" + str(file, "version") + "', this is '" + str(mine, "version") +
           "' (a sweep is finished by the build that began it)";
  }
  return "it holds another sweep (" + str(file, "runs") + " runs, definition " +
         str(file, "definition") + "; this one: " + str(mine, "runs") + " runs, definition " +
         str(mine, "definition") +
         "): the scenario, the axes, the seeds, the policies or the profiles differ";
}

}  // namespace

RunStore::RunStore(const fs::path& dir, const tasks::TaskSet& set, const std::string& version,
                   bool resume)
    : path_(dir / kFileName) {
  keys_.reserve(set.runs.size());
  for (const json& r : set.runs) keys_.push_back(RunKey(r));
  records_.resize(keys_.size());
  const json header = Header(set, keys_, version);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw StoreError("cannot create " + dir.string() + ": " + ec.message());
  std::string text = header.dump() + '\n';
  if (resume) {
    std::ifstream in(path_);
    if (!in) {
      throw StoreError("--resume: " + path_.string() +
                       " not found: nothing to resume (run without --resume to start)");
    }
    std::string line;
    json file_header;
    if (std::getline(in, line)) file_header = json::parse(line, nullptr, false);
    if (file_header.is_discarded() || !file_header.is_object() ||
        !file_header.contains("auvsim_runs")) {
      throw StoreError("--resume: " + path_.string() + " is not a sweep's run store");
    }
    if (file_header != header) {
      throw StoreError("--resume: " + path_.string() +
                       " is not this sweep's: " + Difference(file_header, header) +
                       "; use another --out, or run without --resume to start again");
    }
    while (std::getline(in, line)) {
      const json r = json::parse(line, nullptr, false);  // a line cut short: discarded
      if (r.is_discarded() || !r.is_object() || !r.contains("i") || !r.contains("key") ||
          !r.contains("record") || !r["i"].is_number_unsigned()) {
        continue;
      }
      const auto i = r["i"].get<std::size_t>();
      if (i >= keys_.size() || r["key"] != keys_[i] || records_[i]) continue;
      records_[i] = r["record"];
      ++resumed_;
      text += r.dump() + '\n';
    }
  }
  WriteAtomically(path_, text);  // the header and the valid records, nothing cut short
  fd_ = open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) throw StoreError("cannot open " + path_.string() + ": " + std::strerror(errno));
}

RunStore::~RunStore() {
  if (fd_ >= 0) close(fd_);
}

bool RunStore::Has(std::size_t i) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return records_.at(i).has_value();
}

const json& RunStore::Record(std::size_t i) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return *records_.at(i);
}

std::size_t RunStore::done() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::size_t n = 0;
  for (const auto& r : records_) n += r ? 1U : 0U;
  return n;
}

std::vector<std::size_t> RunStore::Pending() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < records_.size(); ++i) {
    if (!records_[i]) out.push_back(i);
  }
  return out;
}

void RunStore::Add(std::size_t i, json record) {
  const std::string line = json{{"i", i}, {"key", keys_.at(i)}, {"record", record}}.dump() + '\n';
  const std::lock_guard<std::mutex> lock(mutex_);
  if (records_.at(i)) return;  // a run redone elsewhere (a lost worker): the first record stays
  WriteAll(fd_, line, path_);
  records_[i] = std::move(record);
}

std::string RunKey(const json& run) { return HashText(run.dump()); }

void WriteTaskFile(const fs::path& path, const tasks::TaskSet& set, const std::string& version,
                   const std::vector<std::size_t>& indices) {
  std::string text = json{{"auvsim_tasks", 1},
                          {"kind", tasks::KindName(set.kind)},
                          {"version", version},
                          {"common", set.common}}
                         .dump() +
                     '\n';
  for (const std::size_t i : indices) {
    text += json{{"i", i}, {"key", RunKey(set.runs.at(i))}, {"run", set.runs.at(i)}}.dump() + '\n';
  }
  WriteAtomically(path, text);
}

}  // namespace auvsim::cli
