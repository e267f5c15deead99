#include "common/engine/engine.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace auvsim {

Engine::Engine(const Scenario& scenario, EngineOptions options)
    : scenario_(scenario), options_(std::move(options)) {
  trajectory_ = MakeTrajectory(scenario_.leader_trajectory);
  continuous_ = scenario_.communication.mode == CommunicationSpec::Mode::kContinuous;
  const std::size_t n = scenario_.vehicles.size();
  agents_.reserve(n);
  for (const VehicleSpec& spec : scenario_.vehicles) {
    agents_.push_back(std::make_unique<VehicleAgent>(scenario_, spec, trajectory_));
  }
  {
    // The scenario's channel, the same model and per-link seeds the link emulator uses. The
    // engine reads no files: a named profile comes resolved (ResolveScenarioChannel). In the
    // continuous exchange nothing goes through it: its links only report zero counters.
    if (!continuous_ && !options_.make_link && !options_.profile &&
        scenario_.communication.link_profile != "ideal") {
      throw std::invalid_argument("link_profile '" + scenario_.communication.link_profile +
                                  "' is not resolved: give EngineOptions::profile "
                                  "(ResolveScenarioChannel)");
    }
    const channel::LinkProfile profile =
        options_.profile && !continuous_ ? *options_.profile : channel::IdealProfile();
    // Nothing can change an ideal run's links (no profile, no schedule): the ideal link.
    LinkFactory make_link = options_.make_link;
    if (continuous_ || (!make_link && !options_.profile && scenario_.link_schedule.empty())) {
      make_link = IdealLinkFactory();
    }
    channel_ = MakeChannel(profile, scenario_, make_link);
  }
  leader_index_.assign(n, -1);

  seq_.assign(n, 0);
  inputs_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const VehicleSpec& spec = scenario_.vehicles[i];
    inputs_.emplace_back(spec.leader.value_or(0), spec.leader_input);
    if (!spec.leader) continue;
    for (std::size_t j = 0; j < n; ++j) {
      if (scenario_.vehicles[j].id == *spec.leader) leader_index_[i] = static_cast<int>(j);
    }
    if (leader_index_[i] < 0) {
      throw std::invalid_argument("vehicle " + std::to_string(spec.id) + ": unknown leader");
    }
  }
  if (!continuous_ && !scenario_.link_schedule.empty()) {
    // The same schedule semantics as the link emulator (link_schedule.hpp), over the channel's
    // links (ScenarioLinks order: vehicle order).
    schedule_ = std::make_unique<LinkScheduler>(channel_->links(), channel_->BaseProfile());
    schedule_->AddScenarioSchedule(scenario_);
  }
  for (std::size_t i = 0; i < n; ++i) index_of_[scenario_.vehicles[i].id] = i;
  x_.resize(n);
  for (std::size_t i = 0; i < n; ++i) x_[i] = agents_[i]->InitialState();
  stage_a_ = stage_b_ = x_;
  slopes_.resize(x_.size());
  std::vector<std::size_t> batch;
  const auto close_batch = [&] {
    if (batch.empty()) return;
    std::vector<const VehicleAgent*> members;
    for (const std::size_t i : batch) members.push_back(agents_[i].get());
    kernels_.emplace_back(std::move(members));
    kernel_vehicles_.push_back(std::move(batch));
    batch.clear();
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (!options_.fleet_kernel || !FleetKernel::Supports(*agents_[i])) {
      single_vehicles_.push_back(i);
      continue;
    }
    batch.push_back(i);
    if (batch.size() == static_cast<std::size_t>(kFleetLanes)) close_batch();
  }
  close_batch();
  // A fleet of one batch in the continuous exchange steps whole in the lanes.
  if (continuous_ && single_vehicles_.empty() && kernels_.size() == 1) {
    fleet_steps_whole_ = true;
    for (std::size_t i = 0; i < n; ++i) {
      fleet_x_.push_back(&x_[i]);
      fleet_leader_lanes_.push_back(leader_index_[i]);  // the batch is vehicles 0..n-1
    }
  }
}

Vec3 Engine::LeaderPositionAt(std::size_t i, double t,
                              const std::vector<AgentVector>& stage) const {
  const int li = leader_index_[i];
  if (li < 0) return Vec3::Zero();
  if (continuous_) {
    const auto l = static_cast<std::size_t>(li);
    return agents_[l]->PositionEstimate(stage[l]);
  }
  const LeaderInput& in = inputs_[i];
  return in.has_sample() ? in.Estimate(t) : agents_[i]->NoInformationLeader(stage[i]);
}

namespace {

/// The event of a profile change of the link_schedule (common/base/run_record.hpp RunEvent).
RunEvent ProfileEvent(const LinkProfileChange& c, const std::string& kind, std::string text) {
  RunEvent e(c.t, kind, std::move(text));
  e.link = LinkName(c.key);
  e.from = c.from;
  e.to = c.to;
  e.issuer = c.origin;
  return e;
}

}  // namespace

void Engine::ApplySchedule() {
  if (!schedule_) return;
  for (const LinkProfileChange& c : schedule_->Advance(t_)) {
    const std::string refused = channel_->Apply(c);
    events_.push_back(refused.empty()
                          ? ProfileEvent(c, "link_profile", c.Describe())
                          : ProfileEvent(c, "link_profile_refused", c.Describe() + ": " + refused));
  }
}

void Engine::Exchange() {
  if (continuous_) return;
  ApplySchedule();
  const std::size_t n = agents_.size();
  const double period = 1.0 / scenario_.communication.rate_hz;
  const double first = scenario_.communication.first_send_s;
  // Vehicles send at t = first_send_s + k / rate_hz (the first step at or after each instant):
  // on pipes the leaders, on the shared medium every vehicle (its followers listen, the others
  // overhear).
  const auto instant = [&](long k) { return first + static_cast<double>(k) * period; };
  const bool send = t_ + 1e-9 >= instant(next_send_step_);
  if (send) {
    while (instant(next_send_step_) <= t_ + 1e-9) ++next_send_step_;
    // The channel ranges every send at the true positions now (a pipe: both ends; the medium:
    // each sender at its latest report).
    for (std::size_t i = 0; i < n; ++i) channel_->UpdatePosition(agents_[i]->id(), x_[i].head<3>());
    for (std::size_t i = 0; i < n; ++i) {
      ++seq_[i];  // per-sender sequence, the same value on every outgoing link
      if (!channel_->Carries(agents_[i]->id())) continue;
      PositionSample s;
      s.src = agents_[i]->id();
      s.seq = seq_[i];
      s.t_tx = t_;
      s.p_N = agents_[i]->PositionEstimate(x_[i]);  // a sender knows only its estimate
      channel_->Submit(s, x_[i].head<3>(), t_, WriterId{}, nullptr);
    }
  }
  for (const PositionDelivery& d : channel_->TakeDue(t_, nullptr)) {
    const auto it = index_of_.find(d.dst);
    if (it != index_of_.end()) inputs_[it->second].Offer(d.sample, t_);
  }
}

void Engine::Step() {
  const double dt = scenario_.step_s;
  const std::size_t n = agents_.size();
  Exchange();
  const double t = t_;
  if (fleet_steps_whole_) {
    // The four stages and CommitStep (which on the kernel's path only normalises the
    // quaternion) in the lanes.
    const bool check = kernels_.front().Step(t, dt, fleet_x_.data(), fleet_leader_lanes_.data());
    ++step_index_;
    t_ = static_cast<double>(step_index_) * dt;
    if (check) CheckFinite();
    return;
  }
  // One pass over all vehicles' units of work (below): called directly on this thread
  // (inlined, no std::function), or split by options_.parallel_for as a VehicleRange holding
  // only a reference to the pass (kept in place by std::function: no allocation per stage).
  const std::size_t units = kernels_.size() + single_vehicles_.size();
  const auto pass = [this, n, units](const auto& body) {
    if (options_.parallel_for && n >= options_.parallel_min_vehicles) {
      options_.parallel_for(units, VehicleRange(std::cref(body)));
    } else {
      body(std::size_t{0}, units);
    }
  };
  // RK4 over all vehicles at once, stage by stage (Rk4Stage, the agent process's stepping
  // too); in continuous mode the followers see their leaders' stage states. Each pass
  // evaluates one stage for its vehicles and writes the next stage's state; a pass reads only
  // the buffer the previous one wrote.
  //
  // The units are first the FleetKernel batches (Rk4Stage of all their vehicles at once),
  // then the vehicles evaluated one by one.
  const std::size_t batches = kernels_.size();
  const auto stage = [&](int s, std::vector<AgentVector>& y, std::vector<AgentVector>& next) {
    const double ts = Rk4StageTime(s, t, dt);
    pass([&, s, ts](std::size_t begin, std::size_t end) {
      for (std::size_t unit = begin; unit < end; ++unit) {
        if (unit >= batches) {
          const std::size_t i = single_vehicles_[unit - batches];
          Rk4Stage(*agents_[i], s, t, dt, y[i], LeaderPositionAt(i, ts, y), slopes_[i], x_[i],
                   next[i]);
          continue;
        }
        const std::vector<std::size_t>& members = kernel_vehicles_[unit];
        const AgentVector* states[kFleetLanes];
        Vec3 leaders[kFleetLanes];
        AgentVector* starts[kFleetLanes];
        AgentVector* nexts[kFleetLanes];
        for (std::size_t j = 0; j < members.size(); ++j) {
          const std::size_t i = members[j];
          states[j] = &y[i];
          leaders[j] = LeaderPositionAt(i, ts, y);
          starts[j] = &x_[i];
          nexts[j] = &next[i];
        }
        kernels_[unit].Stage(s, t, dt, states, leaders, starts, nexts);
      }
    });
  };
  stage(0, x_, stage_a_);
  stage(1, stage_a_, stage_b_);
  stage(2, stage_b_, stage_a_);
  stage(3, stage_a_, stage_b_);
  ++step_index_;
  t_ = static_cast<double>(step_index_) * dt;
  for (std::size_t i = 0; i < n; ++i) {
    agents_[i]->CommitStep(t_, x_[i], LeaderPositionAt(i, t_, x_));
  }
  CheckFinite();
}

void Engine::CheckFinite() {
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    if (const auto what = Divergence(x_[i])) {
      std::ostringstream os;
      os << "vehicle " << agents_[i]->id() << " diverged at t = " << t_ << " s (" << *what << ")";
      failure_ = os.str();
      return;
    }
  }
}

void Engine::Record(RunRecord& rec) {
  const std::size_t n = agents_.size();
  std::vector<TruthRow> rows(n);
  // What the controller asked and the point it tracked: from the kernels for their vehicles
  // (the same doubles), from Evaluate for the others.
  for (std::size_t b = 0; b < kernels_.size(); ++b) {
    const std::vector<std::size_t>& members = kernel_vehicles_[b];
    const AgentVector* states[kFleetLanes];
    Vec3 leaders[kFleetLanes], u[kFleetLanes], desired[kFleetLanes];
    for (std::size_t j = 0; j < members.size(); ++j) {
      states[j] = &x_[members[j]];
      leaders[j] = LeaderPositionAt(members[j], t_, x_);
    }
    kernels_[b].Outputs(t_, states, leaders, u, desired);
    for (std::size_t j = 0; j < members.size(); ++j) {
      TruthRow& r = rows[members[j]];
      r.u = u[j];
      r.u_delivered = u[j];  // no actuators: tau = B^T u as asked
      r.p_desired = desired[j];
    }
  }
  for (const std::size_t i : single_vehicles_) {
    const AgentEval e = agents_[i]->Evaluate(t_, x_[i], LeaderPositionAt(i, t_, x_));
    rows[i].u = e.control.u;
    rows[i].u_delivered = ControlAxes(e.tau_delivered);
    rows[i].p_desired = e.desired.p;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const PlantState p = UnpackPlant(x_[i]);
    TruthRow& r = rows[i];
    r.p_N = p.p_N;
    r.euler = EulerFromRotation(p.q_NB.toRotationMatrix());
    r.nu = p.nu;
    r.p_estimate = agents_[i]->PositionEstimate(x_[i]);
    r.info_age_s = (leader_index_[i] < 0 || continuous_) ? 0.0 : inputs_[i].InformationAge(t_);
    r.valid = true;
  }
  rec.t.push_back(t_);
  rec.rows.push_back(std::move(rows));
  if (options_.on_sample) options_.on_sample(rec);
}

RunRecord Engine::Run() {
  RunRecord rec;
  Run(rec);
  return rec;
}

void Engine::Run(RunRecord& rec) {
  rec = RunRecord{};
  rec.mode = "in_process";
  for (const auto& a : agents_) rec.ids.push_back(a->id());
  const double dt = scenario_.step_s;
  const long steps = std::lround(scenario_.duration_s / dt);
  const long record_every = std::max(1L, std::lround(1.0 / (scenario_.record_hz * dt)));
  const long progress_every = std::max(1L, std::lround(1.0 / dt));
  if (options_.record) {
    // Every sample's room from the start: the record does not move during the run, which
    // on_sample's readers rely on.
    const auto samples = static_cast<std::size_t>(steps / record_every + 2);
    rec.t.reserve(samples);
    rec.rows.reserve(samples);
  }
  while (step_index_ < steps) {
    if (options_.record && step_index_ % record_every == 0) Record(rec);
    if (options_.on_progress && step_index_ % progress_every == 0) options_.on_progress(t_);
    Step();
    if (diverged()) break;
  }
  if (!diverged() && options_.record && step_index_ % record_every == 0) Record(rec);
  rec.events.insert(rec.events.end(), events_.begin(), events_.end());
  if (diverged()) {
    rec.complete = false;
    rec.diverged = true;
    rec.failure = failure_;
  }
  if (auto medium = channel_->Record()) rec.medium = std::move(*medium);
  for (const LinkKey& k : channel_->links()) {
    LinkRecord lr;
    lr.src = k.src;
    lr.dst = k.dst;
    lr.counters = channel_->Counters(k);
    lr.delay_mean_s = lr.counters.delay_mean_s;
    lr.delay_p50_s = lr.counters.delay_p50_s;
    lr.delay_p99_s = lr.counters.delay_p99_s;
    lr.delay_max_s = lr.counters.delay_max_s;
    rec.links.push_back(lr);
  }
}

}  // namespace auvsim
