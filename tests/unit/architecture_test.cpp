// The layers of the source tree, checked on every file:
//  * the wall between the pure core and the middleware: no file in common/ includes a Fast DDS,
//    Fast CDR or generated-message header, a clock, a thread or a logger;
//  * each top-level folder includes only the folders of its own layer and below (the table in
//    kAllowed, the same as the comment in the top-level CMakeLists.txt), and every folder with
//    C++ in it is in that table, so a new one cannot slip past;
//  * no CMake target is given a folder of the source tree to include from: each exports only
//    its own folder (cmake/IncludeFolders.cmake), which makes a file that includes from a
//    target its target does not link fail to compile (tests/layering shows it does);
//  * no source file (C++, Python, shell) is over kMaxLines lines: a file that grows past it is
//    split by subject;
//  * the `auvsim` executable, which runs the in-process commands, loads no middleware or
//    security library.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

bool IsCpp(const fs::path& p) {
  const auto ext = p.extension();
  return ext == ".hpp" || ext == ".cpp";
}

/// Who may include whom: folder -> the project folders its files may include from.
const std::map<std::string, std::set<std::string>>& Allowed() {
  static const std::map<std::string, std::set<std::string>> kAllowed = {
      {"common", {"common"}},
      {"runtime", {"runtime", "common"}},
      {"recording", {"recording", "runtime", "common"}},
      {"view", {"view", "recording", "runtime", "common"}},
      {"idl", {"idl", "runtime", "common"}},
      {"agents", {"agents", "idl", "runtime", "common"}},
      {"link_emulator", {"link_emulator", "idl", "runtime", "common"}},
      {"monitor", {"monitor", "view", "recording", "idl", "runtime", "common"}},
      {"launcher", {"launcher", "recording", "idl", "runtime", "common"}},
      {"tools", {"tools", "launcher", "view", "recording", "idl", "runtime", "common"}},
      {"bench",
       {"bench", "tools", "launcher", "link_emulator", "view", "recording", "idl", "runtime",
        "common"}},
      {"tests", {}},  // the tests may include anything
  };
  return kAllowed;
}

/// The rooms of the pure core (common/<room>/, each a target of its own): who may include whom.
const std::map<std::string, std::set<std::string>>& CoreRooms() {
  static const std::map<std::string, std::set<std::string>> kRooms = {
      {"base", {"base"}},
      {"model", {"model", "base"}},
      {"channel", {"channel", "model", "base"}},
      {"config", {"config", "channel", "model", "base"}},
      {"engine", {"engine", "channel", "model", "base"}},
      {"experiments", {"experiments", "engine", "config", "channel", "model", "base"}},
  };
  return kRooms;
}

/// The files of the source tree that `keep` accepts (build trees, hidden folders, node_modules
/// and __pycache__ left out).
std::vector<fs::path> TreeFiles(const std::function<bool(const fs::path&)>& keep) {
  std::vector<fs::path> out;
  for (auto it = fs::recursive_directory_iterator(AUVSIM_SOURCE_DIR);
       it != fs::recursive_directory_iterator(); ++it) {
    const std::string name = it->path().filename().string();
    if (it->is_directory() && (name.rfind("build", 0) == 0 || name.front() == '.' ||
                               name == "node_modules" || name == "__pycache__")) {
      it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file() && keep(it->path())) out.push_back(it->path());
  }
  return out;
}

/// The build files of the source tree (CMakeLists.txt, *.cmake).
std::vector<fs::path> BuildFiles() {
  return TreeFiles([](const fs::path& p) {
    return p.filename() == "CMakeLists.txt" || p.extension() == ".cmake";
  });
}

/// Top-level folders of the source tree that hold C++ files (build trees left out).
std::vector<std::string> CppFolders() {
  std::vector<std::string> out;
  for (const auto& top : fs::directory_iterator(AUVSIM_SOURCE_DIR)) {
    const std::string name = top.path().filename().string();
    if (!top.is_directory() || name.rfind("build", 0) == 0 || name.front() == '.') continue;
    for (const auto& e : fs::recursive_directory_iterator(top.path())) {
      if (e.is_regular_file() && IsCpp(e.path())) {
        out.push_back(name);
        break;
      }
    }
  }
  return out;
}

/// Checks every project include of the C++ files under `root` whose first folder (the regex's
/// group 1) is a key of `table`: it must be in `allowed`. `what` names the folder in messages
/// ("common/model/"). Returns how many includes it checked.
int CheckIncludes(const fs::path& root, const std::regex& include,
                  const std::map<std::string, std::set<std::string>>& table,
                  const std::set<std::string>& allowed, const std::string& what,
                  const std::string& prefix) {
  int checked = 0;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!IsCpp(e.path())) continue;
    std::ifstream f(e.path());
    int line_no = 0;
    for (std::string line; std::getline(f, line);) {
      ++line_no;
      std::smatch m;
      if (!std::regex_search(line, m, include)) continue;
      ++checked;
      const std::string target = m[1].str();
      if (table.count(target) == 0) continue;  // not a project folder (e.g. CLI/, Eigen/)
      EXPECT_TRUE(allowed.count(target) == 1)
          << fs::relative(e.path(), AUVSIM_SOURCE_DIR).string() << ":" << line_no << ": " << what
          << " may not include from " << prefix << target << "/: " << line;
    }
  }
  return checked;
}

}  // namespace

TEST(ArchitectureTest, CoreKnowsNothingOfDdsClocksOrThreads) {
  const std::regex forbidden(
      R"(#\s*include\s*[<"](fastdds/|fastrtps/|fastcdr/|idl/|msgs/|spdlog/|thread|chrono|mutex|condition_variable)[^>"]*[>"])");
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(AUVSIM_SOURCE_DIR "/common")) {
    if (!IsCpp(e.path())) continue;
    ++files;
    std::ifstream f(e.path());
    int line_no = 0;
    for (std::string line; std::getline(f, line);) {
      ++line_no;
      EXPECT_FALSE(std::regex_search(line, forbidden))
          << e.path() << ":" << line_no << ": " << line;
    }
  }
  EXPECT_GT(files, 10);
}

TEST(ArchitectureTest, EveryFolderWithCodeHasItsAllowedDependencies) {
  const auto folders = CppFolders();
  EXPECT_GE(folders.size(), 9u);
  for (const auto& folder : folders) {
    EXPECT_TRUE(Allowed().count(folder) == 1)
        << folder << "/ holds C++ but has no row in the dependency table of this test";
  }
}

TEST(ArchitectureTest, EachFolderIncludesOnlyItsLayers) {
  const std::regex project_include(R"(^\s*#\s*include\s*"([A-Za-z0-9_]+)/)");
  int checked = 0;
  for (const auto& [folder, allowed] : Allowed()) {
    if (folder == "tests") continue;
    const fs::path root = fs::path(AUVSIM_SOURCE_DIR) / folder;
    ASSERT_TRUE(fs::is_directory(root)) << root;
    checked += CheckIncludes(root, project_include, Allowed(), allowed, folder + "/", "");
  }
  EXPECT_GT(checked, 200);
}

TEST(ArchitectureTest, EachRoomOfTheCoreIncludesOnlyTheRoomsBelowIt) {
  const fs::path common = fs::path(AUVSIM_SOURCE_DIR) / "common";
  for (const auto& e : fs::directory_iterator(common)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file()) {
      EXPECT_FALSE(IsCpp(e.path())) << "common/" << name << ": every file of the core is in a room";
    } else if (e.is_directory()) {
      EXPECT_TRUE(CoreRooms().count(name) == 1)
          << "common/" << name << "/ has no row in the table of the core's rooms";
    }
  }
  const std::regex room_include(R"(^\s*#\s*include\s*"common/([A-Za-z0-9_]+)/)");
  int checked = 0;
  for (const auto& [room, allowed] : CoreRooms()) {
    checked += CheckIncludes(common / room, room_include, CoreRooms(), allowed,
                             "common/" + room + "/", "common/");
  }
  EXPECT_GT(checked, 100);
}

TEST(ArchitectureTest, NoSourceFileIsOverTheLineLimit) {
  constexpr int kMaxLines = 700;
  const auto files = TreeFiles([](const fs::path& p) {
    return IsCpp(p) || p.extension() == ".py" || p.extension() == ".sh";
  });
  for (const fs::path& file : files) {
    std::ifstream f(file);
    int lines = 0;
    for (std::string line; std::getline(f, line);) ++lines;
    EXPECT_LE(lines, kMaxLines) << fs::relative(file, AUVSIM_SOURCE_DIR).string() << " has "
                                << lines << " lines: split it by subject";
  }
  EXPECT_GT(files.size(), 150U);
}

TEST(ArchitectureTest, NoTargetIncludesFromTheSourceTree) {
  // A target given the source tree (or a folder of it) as an include directory would reach
  // every folder under it, whatever it links.
  const std::regex call(R"(target_include_directories\s*\(([^)]*)\))");
  const std::regex source_dir(R"(\$\{(PROJECT_|CMAKE_|CMAKE_CURRENT_|auvsim_)SOURCE_DIR\})");
  const auto files = BuildFiles();
  EXPECT_GE(files.size(), 12u);
  for (const fs::path& file : files) {
    std::ifstream f(file);
    const std::string text{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
    for (std::sregex_iterator m(text.begin(), text.end(), call), end; m != end; ++m) {
      EXPECT_FALSE(std::regex_search((*m)[1].str(), source_dir))
          << fs::relative(file, AUVSIM_SOURCE_DIR).string() << ": " << (*m)[0].str()
          << " (give the target its folders with auvsim_include_folders)";
    }
  }
}

// `auvsim sim`, `sweep` and the other in-process commands start as fast as the executable
// loads: it links no Fast DDS, Fast CDR, libcrypto or libssl (`auvsim link` execs auvsim-dds;
// `auvsim run` loads libcrypto only when it makes the run's certificates). The dynamic loader
// lists what the executable would load (LD_TRACE_LOADED_OBJECTS, as ldd does) without running it.
TEST(ArchitectureTest, TheFrontEndLoadsNoMiddlewareOrSecurityLibrary) {
  const std::string exe = std::string(AUVSIM_BIN_DIR) + "/auvsim";
  ASSERT_TRUE(fs::exists(exe)) << exe;
  std::FILE* p = popen(("LD_TRACE_LOADED_OBJECTS=1 '" + exe + "' 2>&1").c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string listing;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr) listing += buf;
  ASSERT_EQ(pclose(p), 0) << listing;
  // libc is in every listing (libstdc++ is not: outside the sanitizer build it is linked in).
  EXPECT_NE(listing.find("libc.so"), std::string::npos) << "no listing: " << listing;
  for (const char* lib : {"libfastrtps", "libfastcdr", "libfastdds", "libcrypto", "libssl"}) {
    EXPECT_EQ(listing.find(lib), std::string::npos) << lib << " in\n" << listing;
  }
}
