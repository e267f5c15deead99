// The in-process engine: every vehicle of a scenario stepped together by RK4 with the control
// law evaluated at every stage, in pure sim time, deterministically, with no DDS, clock or
// thread. Followers get their leader's position through a Link (link.hpp): in the
// `continuous` communication mode each follower sees its leader's stage position (the paper's
// continuous-time exchange); in `sampled` mode leaders send samples at the scenario's rate
// through one Link per directed edge, and followers hold or predict them (leader_input.hpp).
// The engine starts no thread itself: a caller may hand it a ParallelFor (tools/stage_pool.hpp
// runs one on two threads) over which each RK4 stage is split by vehicle; the results are
// bit-identical to the single-threaded run (every vehicle's arithmetic is the same, only its
// thread differs).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "common/base/run_record.hpp"
#include "common/channel/channel_link.hpp"
#include "common/channel/formation_channel.hpp"
#include "common/channel/link.hpp"
#include "common/channel/link_schedule.hpp"
#include "common/model/agent.hpp"
#include "common/model/fleet_kernel.hpp"
#include "common/model/leader_input.hpp"
#include "common/model/scenario.hpp"

namespace auvsim {

/// Makes the link that carries samples from src to dst (sampled mode).

/// Calls body(begin, end) on parts of [0, n) that together cover it exactly once, possibly on
/// several threads at once, and returns when every part is done.
using VehicleRange = std::function<void(std::size_t begin, std::size_t end)>;
using ParallelFor = std::function<void(std::size_t n, const VehicleRange& body)>;

struct EngineOptions {
  LinkFactory make_link;  // empty: ChannelLinks of `profile`, or ideal links without one
  // The channel to run (when make_link is empty): the scenario's link_profile resolved by the
  // caller (ResolveScenarioChannel; the engine reads no files), or another one. Required when
  // the scenario names a profile other than "ideal". A medium block runs the shared medium.
  std::optional<channel::LinkProfile> profile;
  bool record = true;                         // fill the RunRecord at scenario.record_hz
  std::function<void(double t)> on_progress;  // called about once per simulated second
  // Called on the engine's thread after each recorded sample, with the record it was appended
  // to (rec.t.back(), rec.rows.back()): a writer can take the rows as the run makes them. The
  // record's samples do not move during the run (their room is reserved at the start), so
  // another thread may read the samples it has been given while the run goes on, until the
  // record is destroyed (Run(RunRecord&) keeps it with the caller, also when the run throws).
  std::function<void(const RunRecord& rec)> on_sample;
  // Splits the RK4 stages by vehicle (empty: all on the calling thread), used only from
  // parallel_min_vehicles vehicles on (below, the hand-over costs more than it saves).
  ParallelFor parallel_for;
  std::size_t parallel_min_vehicles = 64;
  // Evaluate the vehicles FleetKernel supports in batches of its lanes (the same doubles as
  // one by one, fewer instructions; off: every vehicle through VehicleAgent::Evaluate).
  bool fleet_kernel = true;
};

class Engine {
 public:
  explicit Engine(const Scenario& scenario, EngineOptions options = {});

  /// Runs from t = 0 to the scenario's duration (or until divergence).
  RunRecord Run();
  /// The same into `rec` (emptied first), which the caller keeps: also when the run throws, so
  /// that a reader of its samples (on_sample) can be stopped before they are freed.
  void Run(RunRecord& rec);

  /// Single steps, for tests and benchmarks.
  void Step();
  [[nodiscard]] double time() const { return t_; }
  [[nodiscard]] const std::vector<AgentVector>& states() const { return x_; }
  [[nodiscard]] const VehicleAgent& agent(std::size_t i) const { return *agents_[i]; }
  /// What vehicle i has received of its leader (sampled exchange): the same LeaderInput an
  /// agent process keeps from its deliveries.
  [[nodiscard]] const LeaderInput& leader_input(std::size_t i) const { return inputs_[i]; }
  [[nodiscard]] std::size_t size() const { return agents_.size(); }
  [[nodiscard]] bool diverged() const { return !failure_.empty(); }
  [[nodiscard]] const std::string& failure() const { return failure_; }
  /// Profile changes applied so far (scenario link_schedule), as recorded in RunRecord.events.
  [[nodiscard]] const std::vector<RunEvent>& events() const { return events_; }
  /// The shared medium, when the profile has a medium block (else null): its counters, and
  /// its per-(emission, receiver) fates once EnableRecords was called on it.
  [[nodiscard]] ScenarioMedium* medium() { return channel_->shared_medium(); }

 private:
  void Exchange();       // sampled mode: send due samples, deliver due ones
  void ApplySchedule();  // sampled mode: switch link profiles (link_schedule)
  void Record(RunRecord& rec);
  [[nodiscard]] Vec3 LeaderPositionAt(std::size_t i, double t,
                                      const std::vector<AgentVector>& stage) const;
  void CheckFinite();

  Scenario scenario_;
  EngineOptions options_;
  std::shared_ptr<const DesiredTrajectory> trajectory_;
  std::vector<std::unique_ptr<VehicleAgent>> agents_;
  std::vector<int> leader_index_;  // index of each vehicle's leader, -1 for the global leader
  std::vector<LeaderInput> inputs_;
  // The channel between the vehicles (in the continuous mode ideal links that carry nothing).
  std::unique_ptr<Channel> channel_;
  std::map<int, std::size_t> index_of_;  // vehicle id -> index
  std::vector<std::uint32_t> seq_;
  // The scenario's link_schedule over the ChannelLinks (empty when there is none).
  std::unique_ptr<LinkScheduler> schedule_;
  std::vector<RunEvent> events_;
  // Two stage buffers: a stage reads one while it writes the next into the other, so the
  // vehicles of one stage never wait for each other within it.
  std::vector<AgentVector> x_, stage_a_, stage_b_;
  std::vector<Rk4Slopes> slopes_;
  // The units of work of a stage: batches of vehicles for a FleetKernel (their indices),
  // then the vehicles evaluated one by one.
  std::vector<FleetKernel> kernels_;
  std::vector<std::vector<std::size_t>> kernel_vehicles_;
  std::vector<std::size_t> single_vehicles_;
  // The whole fleet is one batch and the exchange is continuous: FleetKernel::Step.
  bool fleet_steps_whole_ = false;
  std::vector<AgentVector*> fleet_x_;
  std::vector<int> fleet_leader_lanes_;
  double t_ = 0.0;
  long step_index_ = 0;
  long next_send_step_ = 0;
  bool continuous_ = false;
  std::string failure_;
};

}  // namespace auvsim
