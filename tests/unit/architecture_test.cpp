// The wall between the pure core and the middleware: no file in common/ includes a Fast DDS,
// Fast CDR or generated-message header, a clock, a thread or a logger.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

TEST(ArchitectureTest, CoreKnowsNothingOfDdsClocksOrThreads) {
  const std::regex forbidden(
      R"(#\s*include\s*[<"](fastdds/|fastrtps/|fastcdr/|idl/|msgs/|spdlog/|thread|chrono|mutex|condition_variable)[^>"]*[>"])");
  int files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(AUVSIM_SOURCE_DIR "/common")) {
    const auto ext = e.path().extension();
    if (ext != ".hpp" && ext != ".cpp") continue;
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
