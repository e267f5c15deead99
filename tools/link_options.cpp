// The options of `auvsim link` (no DDS here): the front end parses them to give the same help
// and errors as any command, then hands the command line to auvsim-dds, which parses them
// again and runs the command (tools/link_command.cpp).
#include "tools/link_command.hpp"

namespace auvsim::cli {

namespace {

void AddTargetOptions(CLI::App* cmd, LinkOptions& o) {
  cmd->add_option("--run", o.run_dir, "Run directory of a live `auvsim run`");
  cmd->add_option("--domain", o.domain, "DDS domain of the run (with --scenario)")
      ->check(CLI::Range(0, 232));
  cmd->add_option("--scenario", o.scenario, "The run's scenario (with --domain)");
  cmd->add_option("--transport", o.transport, "With --domain: shm (default) | loopback | udp")
      ->check(CLI::IsMember({"shm", "loopback", "udp", "profile"}));
  cmd->add_option("--security", o.security_dir,
                  "With --domain: the run's DDS-Security directory (uses its operator identity)");
  cmd->add_option("--timeout", o.timeout_s, "Seconds to wait for the link emulator (default 10)")
      ->check(CLI::PositiveNumber);
}

}  // namespace

void AddLinkCommand(CLI::App& app, LinkOptions& o) {
  CLI::App* link =
      app.add_subcommand("link", "Change or show the emulated links of a running distributed run");
  link->require_subcommand(1);
  CLI::App* set = link->add_subcommand("set", "Switch links to another profile");
  AddTargetOptions(set, o);
  set->add_option("--links", o.links, "all (default) | S-D | vehicle:N");
  set->add_option("--profile", o.profile, "Profile name, file or inline YAML");
  set->add_option("--loss", o.loss, "Bernoulli loss probability (instead of --profile)");
  set->add_option("--delay-ms", o.delay_ms, "Fixed latency, ms (with --loss)");
  set->add_option("--jitter-ms", o.jitter_ms, "Uniform jitter [0, J) ms (with --loss)");
  set->add_option("--noise-offset-db", o.noise_offset_db,
                  "Shared medium: noise offset in dB, -100..100 (applied to the scenario's medium "
                  "profile, or to --profile's)");
  set->add_option("--at", o.at, "Sim time to take effect (default now)");
  set->add_option("--duration", o.duration, "Sim seconds it lasts (default: until cleared)");
  set->callback([&o] { o.action = "set"; });
  CLI::App* clear = link->add_subcommand("clear", "Return links to the scenario's profile");
  AddTargetOptions(clear, o);
  clear->add_option("--links", o.links, "all (default) | S-D | vehicle:N");
  clear->add_option("--at", o.at, "Sim time to take effect (default now)");
  clear->callback([&o] { o.action = "clear"; });
  CLI::App* show = link->add_subcommand("show", "Print every link's profile and counters");
  AddTargetOptions(show, o);
  show->callback([&o] { o.action = "show"; });
}

}  // namespace auvsim::cli
