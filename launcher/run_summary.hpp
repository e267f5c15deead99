// What the launcher adds to summary.json (the monitor writes the rest): how every process
// ended and what it used, what the processes rejected from the wire, and whether the machine
// kept up with the agents' deadlines.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "launcher/process_group.hpp"

namespace auvsim::cli {

/// The stats file a process wrote at exit (RUN_DIR/logs/...), or an empty object.
nlohmann::json ReadStats(const std::string& dir, const Child& c);

/// What every process rejected from the wire (per process and in total, per reason), and a
/// vehicle that stopped because it diverged: summary.json's `rejections`, `diverged`, `failure`.
void AddRejections(const std::string& dir, const std::vector<Child>& children,
                   nlohmann::json& summary);

/// Whether the machine kept up: the deadline-miss rate over all agents (missed / (on time +
/// missed) ticks, from each agent's stats) and the slowest agents, as summary.json's
/// `saturation`. Returns the overall miss rate (0 when no agent reported).
double AddSaturation(const std::string& dir, const std::vector<Child>& children,
                     double max_miss_rate, nlohmann::json& summary);

/// summary.json's `processes`: how each ended, its restarts, CPU and memory (null, with the
/// reason, where /proc could not see the program: a host's command such as ssh), and its host
/// when the run has several.
nlohmann::json ProcessesJson(const std::vector<Child>& children);

}  // namespace auvsim::cli
