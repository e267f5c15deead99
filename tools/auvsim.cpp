// auvsim: the front end. One subcommand per job; see `auvsim --help`.
#include <CLI/CLI.hpp>
#include <iostream>

#include "tools/cli_common.hpp"
#include "tools/sim_command.hpp"

int main(int argc, char** argv) {
  using namespace auvsim::cli;
  CLI::App app{"auvsim: multi-AUV formation control (Bian & Xiang 2019) under emulated "
               "acoustic communication"};
  app.require_subcommand(1);
  SimOptions sim;
  AddSimCommand(app, sim);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }
  if (app.got_subcommand("sim")) return RunSim(sim);
  return kExitBadInput;
}
