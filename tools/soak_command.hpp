// `auvsim soak SCENARIO --duration D [--schedule FILE] [--time-scale X] [--thresholds FILE]`:
// a long distributed run under a cycle of link degradations, judged against thresholds.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace auvsim::cli {

struct SoakOptions {
  std::string scenario;
  std::string duration = "600";  // seconds, or with a unit: 90m, 2h, 45s
  std::string schedule;          // default: deploy/schedules/mixed.yaml (shipped copy)
  std::string thresholds;        // default: deploy/thresholds/default.yaml (shipped copy)
  double time_scale = 10.0;
  std::string out;
  std::string transport = "shm";
  bool in_process = false;  // the in-process engine instead of processes (the reference)
  bool insecure = false;    // no DDS-Security (as auvsim run --insecure)
  bool event_log = false;   // record every sample's fate (recording.sqlite, link_events)
};

void AddSoakCommand(CLI::App& app, SoakOptions& options);
int RunSoak(const SoakOptions& options);

/// "3600", "60m", "1.5h", "45s" -> seconds; throws std::invalid_argument naming the text.
double ParseDuration(const std::string& text);

}  // namespace auvsim::cli
