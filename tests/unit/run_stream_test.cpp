// `auvsim sim`'s run directory written while the run goes on (tools/run_stream.hpp): the same
// files as WriteRunDirectory's, an earlier run's files kept whole when a run fails, and what it
// refuses.
#include "tools/run_stream.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>

#include "common/config/config.hpp"
#include "common/engine/engine.hpp"
#include "common/experiments/run_output.hpp"
#include "tests/unit/run_dir_test_support.hpp"

namespace auvsim::cli {
namespace {

Scenario Paper() {
  return LoadScenario(std::string(AUVSIM_SOURCE_DIR "/deploy/scenarios/paper_prism.yaml"));
}

using run_dir_test::ReadFile;

std::string TempDir(const std::string& name) {
  return run_dir_test::TempDir("auvsim_run_stream_test", name);
}

// The run directory written while the run goes on (RunDirectoryStream, `auvsim sim`) is byte
// for byte the one written from the finished record: a paper run (1001 samples, not a whole
// number of the writer's batches) into a directory holding an earlier run's files, and a run
// shorter than one batch into a new one. No .partial file is left.
TEST(RunDirectoryStream, WritesWhatWriteRunDirectoryWrites) {
  for (const double duration : {100.0, 3.0}) {
    Scenario sc = Paper();
    sc.duration_s = duration;
    const std::string streamed = TempDir("streamed"), written = TempDir("written");
    if (duration > 10.0) {
      std::filesystem::create_directories(streamed);
      for (const char* f : {"trajectory.csv", "summary.json", "scenario.yaml"}) {
        std::ofstream(streamed + "/" + f) << "an earlier run's " << f << '\n';
      }
    }
    RunRecord rec;
    std::optional<RunDirectoryStream> out;
    EngineOptions eo;
    eo.on_sample = [&out](const RunRecord& r) { out->Push(r); };
    Engine engine(sc, eo);
    out.emplace(streamed, sc);
    engine.Run(rec);
    const RunMetrics m = out->Finish(rec);
    out.reset();
    const RunRecord again = Engine(sc).Run();
    const RunMetrics m_again = WriteRunDirectory(written, sc, again);
    EXPECT_EQ(m.worst_pair_rms, m_again.worst_pair_rms);
    for (const char* f : {"trajectory.csv", "summary.json", "scenario.yaml"}) {
      EXPECT_EQ(ReadFile(streamed + "/" + f), ReadFile(written + "/" + f)) << f << ", " << duration;
    }
    std::size_t files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(streamed)) {
      EXPECT_NE(entry.path().extension(), ".partial") << entry.path();
      ++files;
    }
    EXPECT_EQ(files, 3U) << duration;
    std::filesystem::remove_all(streamed);
    std::filesystem::remove_all(written);
  }
}

// A run that fails part way (here its sample callback throws after 300 samples, while the
// writer is busy) leaves an earlier run's files as they were and no .partial file; a directory
// the stream created is removed again.
TEST(RunDirectoryStream, AFailedRunLeavesTheDirectoryAsItWas) {
  const Scenario sc = Paper();
  for (const bool existed : {true, false}) {
    const std::string dir = TempDir("failed");
    if (existed) {
      std::filesystem::create_directories(dir);
      std::ofstream(dir + "/trajectory.csv") << "an earlier run\n";
    }
    RunRecord rec;
    std::optional<RunDirectoryStream> out;
    EngineOptions eo;
    eo.on_sample = [&out](const RunRecord& r) {
      if (r.t.size() > 300) throw std::runtime_error("stopped");
      out->Push(r);
    };
    Engine engine(sc, eo);
    out.emplace(dir, sc);
    EXPECT_THROW(engine.Run(rec), std::runtime_error);
    out.reset();
    if (existed) {
      EXPECT_EQ(ReadFile(dir + "/trajectory.csv"), "an earlier run\n");
      std::size_t files = 0;
      for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++files;
      EXPECT_EQ(files, 1U);
    } else {
      EXPECT_FALSE(std::filesystem::exists(dir));
    }
    std::filesystem::remove_all(dir);
  }
}

// A run directory that cannot be made (a file where it would be) is refused before the run,
// naming it; a record of other samples than those handed over is refused at the end.
TEST(RunDirectoryStream, RefusesWhatItCannotWrite) {
  const Scenario sc = Paper();
  const std::string file = TempDir("in_the_way");
  std::ofstream(file) << "x";
  try {
    RunDirectoryStream out(file + "/run", sc);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file + "/run: cannot create run directory"),
              std::string::npos)
        << e.what();
  }
  std::filesystem::remove(file);
  const std::string dir = TempDir("short");
  {
    RunDirectoryStream out(dir, sc);
    Scenario short_run = sc;
    short_run.duration_s = 1.0;
    EXPECT_THROW(out.Finish(Engine(short_run).Run()), std::logic_error);
  }
  EXPECT_FALSE(std::filesystem::exists(dir));
}

}  // namespace
}  // namespace auvsim::cli
