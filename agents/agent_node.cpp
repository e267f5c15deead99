#include "agents/agent_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "auvsim_msgs.h"
#include "common/base/messages.hpp"
#include "common/channel/channel_link.hpp"
#include "common/config/config.hpp"
#include "idl/bridge/convert.hpp"
#include "runtime/security.hpp"
#include "runtime/startup.hpp"

namespace auvsim {

namespace {
double WallNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

AgentNode::AgentNode(const AgentOptions& options, std::atomic<bool>& stop)
    : options_(options),
      scenario_(LoadScenario(options.cli.scenario_path)),
      input_(0, LeaderInputPolicy::kHold),
      clock_(options.cli.epoch, options.cli.time_scale),
      stop_(stop) {
  spec_ = scenario_.Find(options.id);
  if (spec_ == nullptr) {
    throw std::invalid_argument(options.cli.scenario_path + ": no vehicle with id " +
                                std::to_string(options.id));
  }
  if (options_.duration_s < 0.0) options_.duration_s = scenario_.duration_s;
  std::shared_ptr<const DesiredTrajectory> trajectory = MakeTrajectory(scenario_.leader_trajectory);
  agent_ = std::make_unique<VehicleAgent>(scenario_, *spec_, trajectory);
  x_ = agent_->InitialState();
  next_position_t_ = scenario_.communication.first_send_s;
  PositionLimits limits;
  limits.max_future_s = ClockToleranceS(scenario_.step_s, options.cli.time_scale);
  if (spec_->leader) {
    if (const VehicleSpec* leader = scenario_.Find(*spec_->leader)) {
      limits.start = leader->initial.position_m;
    }
  }
  input_ = LeaderInput(spec_->leader.value_or(0), spec_->leader_input, limits);

  Join(options.cli.participant_id);
}

void AgentNode::Join(int participant_id) {
  dds::ParticipantOptions po =
      ParticipantFromCli(options_.cli, "auv_agent[" + std::to_string(options_.id) + "]",
                         dds::AgentIdentity(options_.id));
  po.participant_id = participant_id;
  po.listener = discovery_.get();
  participant_ = std::make_unique<dds::Participant>(po);
  // A vehicle that leads no one has no link out: it publishes no position at all, except on a
  // shared medium, where every vehicle's modem transmits as in-process (its frames take their
  // TDMA slot, collide, and are overheard).
  const bool leads = std::any_of(scenario_.vehicles.begin(), scenario_.vehicles.end(),
                                 [&](const VehicleSpec& v) { return v.leader == options_.id; });
  position_writer_ = nullptr;
  if (leads || OnSharedMedium(scenario_)) {
    position_writer_ = participant_->CreateWriter(dds::TopicKind::kPositionTx);
  }
  truth_writer_ = participant_->CreateWriter(dds::TopicKind::kTruth);
  rx_reader_ = nullptr;
  if (spec_->leader) rx_reader_ = participant_->CreatePositionRxReader(options_.id);
}

bool AgentNode::RejoinIfAsked(double waited_s) {
  if (options_.cli.ready_file.empty()) return false;
  const std::string path = RejoinRequestPath(options_.cli.ready_file);
  std::ifstream f(path);
  if (!f) return false;
  std::string text;
  std::getline(f, text);
  f.close();
  std::error_code ec;
  std::filesystem::remove(path, ec);
  int id = -1;
  const auto [end, err] = std::from_chars(text.data(), text.data() + text.size(), id);
  if (err != std::errc() || end != text.data() + text.size() || id < 0 || id > kMaxParticipantId) {
    spdlog::error("{}: '{}' is not a participant id (0..{}): not joining again", path, text,
                  kMaxParticipantId);
    return false;
  }
  spdlog::warn(
      "not matched after {:.0f} s: joining again as participant id {} (the launcher "
      "asked; the first participant stays until the end)",
      waited_s, id);
  // The old participant keeps its writers and readers: nothing it made is deleted.
  retired_discovery_.push_back(std::move(discovery_));
  retired_.push_back(std::move(participant_));
  discovery_ = std::make_unique<dds::DiscoveryCounter>();
  Join(id);
  ++rejoins_;
  return true;
}

bool AgentNode::WaitForPeers() {
  const double start = WallNow();
  const double deadline = start + options_.discovery_timeout_s;
  double next_report = start + 5.0;
  while (!stop_.load()) {
    eprosima::fastdds::dds::PublicationMatchedStatus pos{}, truth{};
    if (position_writer_ != nullptr) position_writer_->get_publication_matched_status(pos);
    truth_writer_->get_publication_matched_status(truth);
    // truth is read by the link emulator and the monitor: wait for both (with DDS-Security each
    // pair of participants authenticates on its own, and a loaded machine can delay one pair
    // by seconds, so one match does not imply the other).
    bool ok = (position_writer_ == nullptr || pos.current_count >= 1) && truth.current_count >= 2;
    if (rx_reader_ != nullptr) {
      eprosima::fastdds::dds::SubscriptionMatchedStatus rx{};
      rx_reader_->get_subscription_matched_status(rx);
      ok = ok && rx.current_count >= 1;
    }
    if (ok) {
      TouchReadyFile(options_.cli.ready_file);
      return true;
    }
    const double now = WallNow();
    RejoinIfAsked(now - start);
    if (now > next_report || now > deadline) {  // what is missing, in the agent's log
      eprosima::fastdds::dds::SubscriptionMatchedStatus rx{};
      if (rx_reader_ != nullptr) rx_reader_->get_subscription_matched_status(rx);
      spdlog::warn(
          "not matched yet after {:.0f} s: position_tx readers {}, truth readers {} "
          "(of 2), position_rx writers {}",
          now - start, pos.current_count, truth.current_count, rx.current_count);
      next_report = now + 5.0;
    }
    if (now > deadline) return false;
    // 20 polls a second: 250 agents polling at 100 Hz kept a core busy while they waited, and
    // starved the discovery they wait for (docs/design.md "Discovery").
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

bool AgentNode::WaitForEpoch() {
  if (options_.cli.epoch_file.empty()) return true;
  double epoch = 0.0;
  if (!WaitForEpochFile(options_.cli.epoch_file, stop_, options_.cli.epoch_timeout_s, epoch)) {
    return false;
  }
  options_.cli.epoch = epoch;
  clock_.Reset(epoch, options_.cli.time_scale);
  return true;
}

AgentNode::~AgentNode() = default;

void AgentNode::DrainDeliveries(double t_now) {
  if (rx_reader_ == nullptr) return;
  // One message for the whole run (a generated constructor with type objects, which the build
  // no longer makes, re-registered them all: ~45 us a call, most of a follower's tick).
  static thread_local msgs::PositionDelivery msg;
  while (dds::TakeNext(rx_reader_, msg)) {
    const PositionDelivery d = dds::FromMsg(msg);
    // A delivery addressed elsewhere (only a foreign writer in this vehicle's partition can
    // send one): count it as rejected.
    PositionSample s = d.sample;
    if (d.dst != options_.id) s.src = -1;
    input_.Offer(s, t_now);
  }
}

void AgentNode::PublishPosition(double t) {
  PositionSample s;
  s.src = options_.id;
  s.seq = ++seq_;
  s.t_tx = t;
  s.p_N = agent_->PositionEstimate(x_);  // a leader knows only its estimate
  // Its true position rides along for the emulator's medium (ranges, as in-process); the
  // emulator strips it: position_rx carries only the estimate.
  msgs::PositionSample msg = dds::ToMsg(s, Vec3(x_.segment<3>(0)));
  position_writer_->write(&msg);
}

void AgentNode::PublishTruth(double t) {
  const AgentEval e = agent_->Evaluate(t, x_, LeaderAt(t));
  const PlantState p = UnpackPlant(x_);
  VehicleTruth v;
  v.id = options_.id;
  v.t = t;
  v.eta.head<3>() = p.p_N;
  v.eta.tail<3>() = EulerFromRotation(p.q_NB.toRotationMatrix());
  v.nu = p.nu;
  v.tau = e.control.u;
  v.p_desired = e.desired.p;
  v.p_estimate = agent_->PositionEstimate(x_);
  v.tau_delivered = ControlAxes(e.tau_delivered);
  v.ticks = counters_.ticks;
  v.overruns = counters_.overruns;
  v.worst_tick_s = counters_.worst_tick_s;
  v.accepted = input_.counters().accepted;
  v.stale = input_.counters().stale;
  v.rejected = input_.counters().rejected;
  v.info_age_s = (spec_->leader && input_.has_sample()) ? input_.InformationAge(t) : -1.0;
  v.leader_id = spec_->leader.value_or(0);
  msgs::VehicleTruth msg = dds::ToMsg(v);
  if (truth_writer_->write(&msg)) ++truth_published_;
}

void AgentNode::LogStatus(double t) const {
  spdlog::info(
      "t={:.1f} ticks={} overruns={} worst_tick={:.2f}ms accepted={} stale={} "
      "rejected={} info_age={:.3f}s",
      t, counters_.ticks, counters_.overruns, counters_.worst_tick_s * 1e3,
      input_.counters().accepted, input_.counters().stale, input_.counters().rejected,
      spec_->leader ? input_.InformationAge(t) : 0.0);
}

Vec3 AgentNode::LeaderAt(double t) const {
  return input_.has_sample() ? input_.Estimate(t) : agent_->NoInformationLeader(x_);
}

void AgentNode::PublishDue(double t) {
  if (position_writer_ != nullptr && t + 1e-9 >= next_position_t_) {
    PublishPosition(t);
    next_position_t_ += 1.0 / scenario_.communication.rate_hz;
  }
  if (t + 1e-9 >= next_truth_t_) {
    PublishTruth(t);
    next_truth_t_ += 1.0 / scenario_.monitor_hz;
  }
}

void AgentNode::Step(double t) {
  // RK4, control evaluated at every stage. A follower uses its leader input by the scenario's
  // policy; before any sample, it holds its virtual point.
  Rk4Step(*agent_, t, scenario_.step_s, x_, [this](double ts) { return LeaderAt(ts); });
}

bool AgentNode::Diverged(double t) {
  const auto what = Divergence(x_);
  if (!what) return false;
  spdlog::error("vehicle {} diverged at t = {:.3f} s ({}): stopping", options_.id, t, *what);
  diverged_at_ = t;
  return true;
}

long AgentNode::CatchUp(long k, long steps) {
  // An overrun: the next deadline has already passed. Re-phase instead of waiting: the
  // plant integrates the missed interval now (physics stays continuous in sim time), and
  // each missed deadline is counted. The position samples due in it are still sent, late
  // but stamped with their own measurement times, so every sample of the exchange exists
  // however loaded the machine is (the shared medium takes, at each MAC event, the newest
  // sample stamped before it: common/channel/medium_channel.hpp); so are the truth reports due
  // in it, each the true state at its own time, so that the recording has every one.
  const double dt = scenario_.step_s;
  const double now = clock_.Now();
  if (now <= static_cast<double>(k) * dt + dt) return k;
  const long target = std::min(steps, static_cast<long>(std::floor(now / dt)));
  while (k < target) {
    const double t_k = static_cast<double>(k) * dt;
    PublishDue(t_k);
    Step(t_k);
    ++k;
    ++counters_.overruns;
  }
  return k;
}

int AgentNode::Run() {
  const double dt = scenario_.step_s;
  const long steps = std::lround(options_.duration_s / dt);
  long k = 0;  // the plant is at sim time k * dt
  long next_log = 0;
  const long log_every = std::max(1L, std::lround(1.0 / dt));
  int status = 0;
  while (k < steps && !stop_.load()) {
    const double t = static_cast<double>(k) * dt;
    // Wait for the tick's absolute deadline on the shared clock.
    if (!clock_.SleepUntil(t, stop_)) break;
    wake_late_.Add((clock_.Now() - t) / options_.cli.time_scale);
    const double w0 = WallNow();
    DrainDeliveries(t);
    PublishDue(t);
    Step(t);  // the plant by one step
    ++k;
    ++counters_.ticks;
    if (Diverged(t + dt)) {
      status = 1;
      break;
    }
    k = CatchUp(k, steps);
    const double busy = WallNow() - w0;
    tick_duration_.Add(busy);
    counters_.worst_tick_s = std::max(counters_.worst_tick_s, busy);
    if (k >= next_log) {
      LogStatus(t);
      next_log += log_every;
    }
  }
  if (status == 0 && k >= steps) PublishTruth(static_cast<double>(k) * dt);
  // The last truth samples are acknowledged (or 1 s passes) before the writer goes, so that a
  // sample the transport dropped at the end can still be repaired.
  truth_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0));
  LogStatus(static_cast<double>(k) * dt);
  WriteStats();
  return status;
}

void AgentNode::WriteStats() const {
  if (options_.cli.stats_out.empty()) return;
  const LeaderInputCounters& c = input_.counters();
  nlohmann::json j = {{"id", options_.id},
                      {"ticks", counters_.ticks},
                      {"overruns", counters_.overruns},
                      {"worst_tick_s", counters_.worst_tick_s},
                      {"wake_late_p50_s", wake_late_.Quantile(0.5)},
                      {"wake_late_p99_s", wake_late_.Quantile(0.99)},
                      {"wake_late_max_s", wake_late_.max()},
                      {"tick_p50_s", tick_duration_.Quantile(0.5)},
                      {"tick_p99_s", tick_duration_.Quantile(0.99)},
                      {"accepted", c.accepted},
                      {"stale", c.stale},
                      {"rejected", c.rejected},
                      {"truth_published", truth_published_},
                      {"participants_discovered", discovery_->discovered()},
                      {"rejoins", rejoins_},
                      {"rejected_by", nlohmann::json::object()}};
  for (int r = 0; r < kRejectReasons; ++r) {
    const std::uint64_t n = c.rejected_by[static_cast<std::size_t>(r)];
    if (n > 0)
      j["rejected_by"]
       [std::string("position_rx/") + RejectReasonName(static_cast<RejectReason>(r))] = n;
  }
  if (diverged_at_) j["diverged_at"] = *diverged_at_;
  std::ofstream(options_.cli.stats_out) << j.dump() << '\n';
}

}  // namespace auvsim
