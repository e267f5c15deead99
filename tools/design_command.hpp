// `auvsim design SCENARIO --vehicles 2-24 --modem P1,P2 ...`: the communication-design search
// (common/experiments/design_search.hpp) on the in-process engine, on `--jobs` threads, with
// progress and an ETA; what is done is kept in DIR/points.csv, so an interrupted search (Ctrl-C)
// resumes where it stopped when run again with the same DIR (DIR/search.json says which scenario,
// modems, seeds and build the points are of: another search is refused). With --cluster the
// points run on a Dask cluster, in rounds: each round the next size of every walk still going.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "tools/task_runner.hpp"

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
  RunnerOptions runner;  // --cluster ADDR: the points on a Dask cluster (docs/cluster/README.md)
  std::string out;
  bool plot = true;
  bool quiet = false;
};

void AddDesignCommand(CLI::App& app, DesignOptions& options);
int RunDesignCommand(const DesignOptions& options);

}  // namespace auvsim::cli
