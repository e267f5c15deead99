// `auvsim design SCENARIO --vehicles 2-24 --modem P1,P2 ...`: the communication-design search
// (common/design_search.hpp) on the in-process engine, on `--jobs` threads, with progress and
// an ETA; what is done is kept in DIR/points.csv, so an interrupted search (Ctrl-C) resumes
// where it stopped when run again with the same DIR.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace auvsim::cli {

struct DesignOptions {
  std::string scenario;
  std::string vehicles = "2-24";
  std::string modems;
  std::string topologies = "chain,tree2,tree3,star";
  std::string transmitters = "all,listened";
  std::string schedules = "order,formation";
  std::string encodings = "fixed,compact";
  std::string estimators = "predict,alpha_beta";
  int seeds = 3;
  int jobs = 2;
  std::string out;
  bool plot = true;
  bool quiet = false;
};

void AddDesignCommand(CLI::App& app, DesignOptions& options);
int RunDesignCommand(const DesignOptions& options);

}  // namespace auvsim::cli
