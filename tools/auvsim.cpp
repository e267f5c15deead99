// auvsim: the front end. One subcommand per job; see `auvsim --help`. It links no middleware:
// the in-process commands (sim, sweep, report, scenario, soak --in-process, view) start without
// loading Fast DDS, and `auvsim link`, the one command that talks DDS itself, is parsed here
// (same help, same errors) and then run by the auvsim-dds executable next to this one
// (tools/auvsim_dds.cpp). `run` and the distributed `soak` start the DDS processes as before.
#include <CLI/CLI.hpp>
#include <iostream>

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

int main(int argc, char** argv) {
  using namespace auvsim::cli;
  CLI::App app{
      "auvsim: multi-AUV formation control (Bian & Xiang 2019) under emulated "
      "acoustic communication"};
  app.require_subcommand(1);
  app.set_version_flag(
      "--version", [] { return VersionString(); },
      "Print the version and build id (what the cluster's workers must match)");
  SimOptions sim;
  AddSimCommand(app, sim);
  SweepOptions sweep;
  AddSweepCommand(app, sweep);
  RunOptions run;
  AddRunCommand(app, run);
  SoakOptions soak;
  AddSoakCommand(app, soak);
  ReportOptions report;
  AddReportCommand(app, report);
  ScenarioOptions scenario;
  AddScenarioCommand(app, scenario);
  SecurityOptions security;
  AddSecurityCommand(app, security);
  DesignOptions design;
  AddDesignCommand(app, design);
  TaskOptions task;
  AddTaskCommand(app, task);
  ViewOptions view;
  AddViewCommand(app, view);
#ifdef AUVSIM_HAVE_DDS
  LinkOptions link;
  AddLinkCommand(app, link);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }
  if (app.got_subcommand("sim")) return RunSim(sim);
  if (app.got_subcommand("sweep")) return RunSweepCommand(sweep);
  if (app.got_subcommand("run")) return RunDistributed(run);
  if (app.got_subcommand("report")) return RunReport(report);
  if (app.got_subcommand("soak")) return RunSoak(soak);
  if (app.got_subcommand("scenario")) return RunScenarioCommand(scenario);
  if (app.got_subcommand("security")) return RunSecurityCommand(security);
  if (app.got_subcommand("design")) return RunDesignCommand(design);
  if (app.got_subcommand("task")) return RunTaskCommand(task);
  if (app.got_subcommand("view")) return RunViewCommand(view);
#ifdef AUVSIM_HAVE_DDS
  if (app.got_subcommand("link")) return ExecSibling(kDdsExecutable, argc, argv);
#endif
  return kExitBadInput;
}
