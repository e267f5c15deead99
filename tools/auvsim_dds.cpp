// auvsim-dds: the commands of the front end that talk DDS themselves, run by `auvsim` (which
// loads no middleware) with its own command line once it has parsed it: `auvsim link`.
#include <CLI/CLI.hpp>

#include "launcher/programs.hpp"
#include "tools/link_command.hpp"

int main(int argc, char** argv) {
  using namespace auvsim::cli;
  CLI::App app{"auvsim-dds: the DDS commands of auvsim (run as `auvsim link ...`)"};
  app.require_subcommand(1);
  LinkOptions link;
  AddLinkCommand(app, link);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }
  return RunLinkCommand(link);
}
