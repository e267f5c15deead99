// `auvsim sim SCENARIO`: the in-process engine (deterministic, faster than real time).
#include "tools/sim_command.hpp"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>

#include "common/config/config.hpp"
#include "common/engine/engine.hpp"
#include "common/experiments/run_output.hpp"
#include "launcher/programs.hpp"
#include "tools/run_stream.hpp"
#include "tools/stage_pool.hpp"

namespace auvsim::cli {

void AddSimCommand(CLI::App& app, SimOptions& o) {
  CLI::App* sim = app.add_subcommand("sim",
                                     "Run a scenario in one process (no DDS), as fast as "
                                     "the machine allows, and write its run directory");
  sim->add_option("scenario", o.scenario, "Scenario file (YAML)")->required();
  sim->add_option("--out", o.out, "Run directory (default runs/<timestamp>-<scenario>)");
  sim->add_flag("--plot", o.plot, "Also write the plots (Python 3 + matplotlib)");
  sim->add_flag("--validate-only", o.validate_only,
                "Load and check the scenario, print nothing else, exit 0 or 2");
  sim->add_flag("--dump-scenario", o.dump, "Print the resolved scenario (YAML) and exit");
  sim->add_flag("-q,--quiet", o.quiet, "No progress line");
  sim->add_option("--threads", o.threads,
                  "2: split each RK4 stage over two threads from 64 vehicles on (bit-identical; "
                  "only faster on otherwise idle cores)")
      ->check(CLI::Range(1, 2));
}

int RunSim(const SimOptions& o) {
  Scenario sc;
  try {
    sc = LoadScenario(o.scenario);
  } catch (const ConfigError& e) {
    std::cerr << e.what() << '\n';
    return kExitBadInput;
  }
  if (o.validate_only) {
    std::cout << o.scenario << ": ok (" << sc.vehicles.size() << " vehicles)\n";
    return kExitOk;
  }
  if (o.dump) {
    std::cout << DumpScenario(sc);
    return kExitOk;
  }
  EngineOptions eo;
  if (!o.quiet) {
    eo.on_progress = [&sc](double t) {
      if (static_cast<long>(t) % 10 == 0) {
        std::fprintf(stderr, "\rsim %s: t = %6.1f / %.1f s", sc.name.c_str(), t, sc.duration_s);
      }
    };
  }
  // Many vehicles: the RK4 stages on both cores (bit-identical to one thread).
  std::optional<StagePool> pool;
  if (o.threads == 2 && sc.vehicles.size() >= eo.parallel_min_vehicles) {
    pool.emplace();
    eo.parallel_for = pool->AsParallelFor();
  }
  // The run directory is written while the engine runs, on the other core
  // (RunDirectoryStream), and completed after it.
  const std::string dir = o.out.empty() ? DefaultRunDirectory(sc) : o.out;
  RunRecord rec;  // outlives `out`, which reads its samples in place
  std::optional<RunDirectoryStream> out;
  eo.on_sample = [&out](const RunRecord& r) { out->Push(r); };
  const auto t0 = std::chrono::steady_clock::now();
  try {
    eo.profile = ResolveScenarioChannel(sc);
    Engine engine(sc, eo);
    try {
      out.emplace(dir, sc);
    } catch (const std::exception& e) {
      std::cerr << "auvsim sim: " << e.what() << '\n';
      return kExitRunFailed;
    }
    engine.Run(rec);
  } catch (const std::exception& e) {
    out.reset();  // stops the writer and removes what it had written
    std::cerr << "auvsim sim: " << e.what() << '\n';
    return kExitBadInput;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!o.quiet) std::fprintf(stderr, "\n");
  const double simulated = rec.t.empty() ? 0.0 : rec.t.back();
  rec.numbers["wall_time_s"] = wall;
  rec.numbers["real_time_factor"] = wall > 0.0 ? simulated / wall : 0.0;
  RunMetrics m;
  try {
    m = out->Finish(rec);
  } catch (const std::exception& e) {
    std::cerr << "auvsim sim: " << e.what() << '\n';
    return kExitRunFailed;
  }
  std::printf("run directory: %s\n", dir.c_str());
  std::printf("simulated %.1f s in %.3f s wall (real-time factor %.0f)\n", simulated, wall,
              rec.numbers["real_time_factor"]);
  std::printf("leader tracking RMS %.3f m; worst pair RMS %.3f m (vehicle %d); shape RMS %.3f m\n",
              m.leader_rms, m.worst_pair_rms, m.worst_pair_id, m.shape_rms);
  if (!rec.medium.schedule.empty()) std::printf("%s\n", rec.medium.schedule.c_str());
  std::printf("converged: %s (%s)\n", m.converged ? "yes" : "no",
              HoldCriterionText(sc.metrics).c_str());
  for (const VehicleMetrics& v : m.vehicles) {
    std::printf("  vehicle %d: %s, mean u %+.3f m/s, %s error RMS %.3f m\n", v.id, v.travel.c_str(),
                v.mean_u_mps, v.leader ? "pair" : "tracking", v.tracking.rms);
  }
  if (o.plot) MakePlots(dir, o.quiet);
  if (rec.diverged) {
    std::cerr << "auvsim sim: run failed: " << rec.failure << '\n';
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace auvsim::cli
