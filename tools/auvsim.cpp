// auvsim: the front end. One subcommand per job; see `auvsim --help`. It links no middleware:
// the in-process commands (sim, sweep, report, scenario, soak --in-process, view) start without
// loading Fast DDS, and `auvsim link`, the one command that talks DDS itself, is parsed here
// (same help, same errors) and then run by the auvsim-dds executable next to this one
// (tools/auvsim_dds.cpp). `run` and the distributed `soak` start the DDS processes as before.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <string>
#include <string_view>

#include "launcher/programs.hpp"
#include "tools/design_command.hpp"
#ifdef AUVSIM_HAVE_DDS
#include "tools/link_command.hpp"
#endif
#include "tools/report_command.hpp"
#include "tools/run_command.hpp"
#include "tools/scenario_command.hpp"
#include "tools/security_command.hpp"
#include "tools/sim_command.hpp"
#include "tools/soak_command.hpp"
#include "tools/sweep_command.hpp"
#include "tools/task_runner.hpp"
#include "tools/view_command.hpp"

namespace {

using namespace auvsim::cli;

/// The options of every subcommand, filled by the parse.
struct Options {
  SimOptions sim;
  SweepOptions sweep;
  RunOptions run;
  SoakOptions soak;
  ReportOptions report;
  ScenarioOptions scenario;
  SecurityOptions security;
  DesignOptions design;
  TaskOptions task;
  ViewOptions view;
#ifdef AUVSIM_HAVE_DDS
  LinkOptions link;
#endif
};

/// A subcommand: its name, how it adds its options to the command line, how it runs.
struct Subcommand {
  std::string_view name;
  void (*add)(CLI::App& app, Options& o);
  int (*run)(const Options& o, int argc, char** argv);
};

/// The subcommand `name`: kAdd adds its options (o.*kField), kRun runs it with them.
template <auto kField, auto kAdd, auto kRun>
constexpr Subcommand Entry(std::string_view name) {
  return {name, [](CLI::App& a, Options& o) { kAdd(a, o.*kField); },
          [](const Options& o, int, char**) { return kRun(o.*kField); }};
}

// In the order `auvsim --help` lists them.
constexpr Subcommand kSubcommands[] = {
    Entry<&Options::sim, AddSimCommand, RunSim>("sim"),
    Entry<&Options::sweep, AddSweepCommand, RunSweepCommand>("sweep"),
    Entry<&Options::run, AddRunCommand, RunDistributed>("run"),
    Entry<&Options::soak, AddSoakCommand, RunSoak>("soak"),
    Entry<&Options::report, AddReportCommand, RunReport>("report"),
    Entry<&Options::scenario, AddScenarioCommand, RunScenarioCommand>("scenario"),
    Entry<&Options::security, AddSecurityCommand, RunSecurityCommand>("security"),
    Entry<&Options::design, AddDesignCommand, RunDesignCommand>("design"),
    Entry<&Options::task, AddTaskCommand, RunTaskCommand>("task"),
    Entry<&Options::view, AddViewCommand, RunViewCommand>("view"),
#ifdef AUVSIM_HAVE_DDS
    // Parsed here, run by auvsim-dds with the same command line.
    {"link", [](CLI::App& a, Options& o) { AddLinkCommand(a, o.link); },
     [](const Options&, int argc, char** argv) { return ExecSibling(kDdsExecutable, argc, argv); }},
#endif
};

/// Parses the command line and runs the subcommand it chose. Building a subcommand's options
/// is most of the start-up (CLI11 makes each option's names, checks and help text: 2 M
/// instructions for all of them, against 0.9 M for the rest of `auvsim --version`), so unless
/// `all`, only the subcommands an argument names are built. CLI11 chooses a subcommand by its exact
/// name only, so a subcommand not named cannot be reached and the parse, its errors and the version
/// are the same without it; only a help lists the subcommands: it parses again with them all.
int ParseAndRun(int argc, char** argv, bool all) {
  Options options;
  CLI::App app{
      "auvsim: multi-AUV formation control (Bian & Xiang 2019) under emulated "
      "acoustic communication"};
  app.require_subcommand(1);
  app.set_version_flag(
      "--version", [] { return VersionString(); },
      "Print the version and build id (what the cluster's workers must match)");
  for (const Subcommand& s : kSubcommands) {
    if (all || std::any_of(argv + 1, argv + argc, [&s](const char* a) { return s.name == a; })) {
      s.add(app, options);
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const bool help = dynamic_cast<const CLI::CallForHelp*>(&e) != nullptr ||
                      dynamic_cast<const CLI::CallForAllHelp*>(&e) != nullptr;
    if (help && !all) return ParseAndRun(argc, argv, true);
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }
  const std::string& chosen = app.get_subcommands().front()->get_name();  // exactly one
  for (const Subcommand& s : kSubcommands) {
    if (s.name == chosen) return s.run(options, argc, argv);
  }
  return kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) { return ParseAndRun(argc, argv, false); }
