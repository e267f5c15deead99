#include "common/engine.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "common/channel_link.hpp"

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
  const bool scheduled = !continuous_ && !scenario_.link_schedule.empty();
  if (!options_.make_link && !continuous_ &&
      (options_.profile || scenario_.communication.link_profile != "ideal" || scheduled)) {
    // The scenario's channel, the same model and per-link seeds the link emulator uses.
    // The engine reads no files: a named profile comes resolved (ResolveScenarioChannel).
    if (!options_.profile && scenario_.communication.link_profile != "ideal") {
      throw std::invalid_argument("link_profile '" + scenario_.communication.link_profile +
                                  "' is not resolved: give EngineOptions::profile "
                                  "(ResolveScenarioChannel)");
    }
    const channel::LinkProfile profile =
        options_.profile ? *options_.profile : channel::IdealProfile();
    if (profile.medium.present) {
      medium_ = std::make_unique<MediumChannel>(profile, scenario_);
    } else {
      const std::uint64_t seed = scenario_.seed;
      options_.make_link = [profile, seed](int src, int dst) -> std::unique_ptr<Link> {
        return std::make_unique<ChannelLink>(profile, seed, src, dst);
      };
    }
  }
  leader_index_.assign(n, -1);
  links_.resize(n);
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
    if (medium_) continue;  // the medium carries every leader's frames
    links_[i] = options_.make_link ? options_.make_link(*spec.leader, spec.id)
                                   : std::make_unique<IdealLink>();
  }
  if (scheduled) {
    // The same schedule semantics as the link emulator (link_schedule.hpp), over the links in
    // ScenarioLinks order (vehicle order).
    std::vector<LinkKey> keys;
    for (std::size_t i = 0; i < n; ++i) {
      if (!links_[i] && !(medium_ && leader_index_[i] >= 0)) continue;
      keys.push_back({*scenario_.vehicles[i].leader, scenario_.vehicles[i].id});
      schedule_vehicle_.push_back(i);
    }
    const auto* first =
        keys.empty() ? nullptr : dynamic_cast<ChannelLink*>(links_[schedule_vehicle_[0]].get());
    channel::LinkProfile base = medium_            ? medium_->medium().profile()
                                : first != nullptr ? first->model().profile()
                                                   : channel::IdealProfile();
    schedule_ = std::make_unique<LinkScheduler>(std::move(keys), std::move(base));
    schedule_->AddScenarioSchedule(scenario_);
  }
  x_.resize(n);
  for (std::size_t i = 0; i < n; ++i) x_[i] = agents_[i]->InitialState();
  stage_a_ = stage_b_ = x_;
  slopes_.resize(x_.size());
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

/// The event of a profile change of the link_schedule (common/run_record.hpp RunEvent).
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
    if (medium_) {
      const std::string refused = medium_->Apply(c);
      events_.push_back(
          refused.empty() ? ProfileEvent(c, "link_profile", c.Describe())
                          : ProfileEvent(c, "link_profile_refused", c.Describe() + ": " + refused));
      continue;
    }
    if (c.profile->medium.present) {  // the pipes cannot become one shared channel mid-run
      events_.push_back(ProfileEvent(c, "link_profile_refused",
                                     c.Describe() + ": a shared-medium profile needs the run to "
                                                    "start on one (communication.link_profile)"));
      continue;
    }
    auto* link = dynamic_cast<ChannelLink*>(links_[schedule_vehicle_[c.link]].get());
    if (link == nullptr) continue;  // a custom factory's link: profiles do not apply
    link->SetProfile(*c.profile);
    events_.push_back(ProfileEvent(c, "link_profile", c.Describe()));
  }
}

void Engine::Exchange() {
  if (continuous_) return;
  ApplySchedule();
  const std::size_t n = agents_.size();
  const double period = 1.0 / scenario_.communication.rate_hz;
  // Leaders send at t = k / rate_hz (the first step at or after each instant).
  const bool send = t_ + 1e-9 >= static_cast<double>(next_send_step_) * period;
  if (send) {
    while (static_cast<double>(next_send_step_) * period <= t_ + 1e-9) ++next_send_step_;
  }
  if (medium_) {
    ExchangeMedium(send);
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const int li = leader_index_[i];
    if (li < 0) continue;
    const auto l = static_cast<std::size_t>(li);
    if (send) {
      PositionSample s;
      s.src = agents_[l]->id();
      s.seq = seq_[l] + 1;  // per-sender sequence, same value on every outgoing link
      s.t_tx = t_;
      s.p_N = agents_[l]->PositionEstimate(x_[l]);  // a leader knows only its estimate
      const double range = (x_[l].segment<3>(0) - x_[i].segment<3>(0)).norm();
      links_[i]->Send(s, t_, range);
    }
    LeaderInput& in = inputs_[i];
    links_[i]->Deliver(t_, [&in, this](const PositionSample& s, double /*t_rx*/,
                                       bool /*duplicate*/) { in.Offer(s, t_); });
  }
  if (send) {
    for (std::size_t i = 0; i < n; ++i) ++seq_[i];
  }
}

void Engine::ExchangeMedium(bool send) {
  const std::size_t n = agents_.size();
  const auto hand_over = [&](const std::vector<channel::MediumDelivery>& due) {
    for (const channel::MediumDelivery& d : due) {
      for (std::size_t i = 0; i < n; ++i) {
        if (agents_[i]->id() == d.dst) inputs_[i].Offer(d.sample, t_);
      }
    }
  };
  if (positions_.size() != n) {
    positions_.resize(n);
    for (std::size_t i = 0; i < n; ++i) positions_[i] = x_[i].segment<3>(0);
  }
  if (send) {
    // As the link emulator does: every event before the stamp first (a MAC event at T takes
    // the newest sample stamped at or before T), with the positions of the previous reports.
    hand_over(medium_->Advance(channel::Medium::SettledBefore(t_), positions_));
    for (std::size_t i = 0; i < n; ++i) {
      // Every vehicle broadcasts its position (its followers listen, the others overhear);
      // the medium ranges each vehicle at its true position at its latest report.
      positions_[i] = x_[i].segment<3>(0);
      PositionSample s;
      s.src = agents_[i]->id();
      s.seq = ++seq_[i];
      s.t_tx = t_;
      s.p_N = agents_[i]->PositionEstimate(x_[i]);  // what it believes; the medium uses the truth
      medium_->Offer(s, t_);
    }
  }
  hand_over(medium_->Advance(t_, positions_));
}

void Engine::ForEachVehicle(const VehicleRange& body) {
  const std::size_t n = agents_.size();
  if (options_.parallel_for && n >= options_.parallel_min_vehicles) {
    options_.parallel_for(n, body);
  } else {
    body(0, n);
  }
}

void Engine::Step() {
  const double dt = scenario_.step_s;
  const std::size_t n = agents_.size();
  Exchange();
  const double t = t_;
  // One pass over all vehicles: called directly on this thread (inlined, no std::function),
  // or split by ForEachVehicle as a VehicleRange holding only a reference to the pass (kept
  // in place by std::function: no allocation per stage).
  const auto pass = [this, n](const auto& body) {
    if (options_.parallel_for && n >= options_.parallel_min_vehicles) {
      ForEachVehicle(VehicleRange(std::cref(body)));
    } else {
      body(std::size_t{0}, n);
    }
  };
  // RK4 over all vehicles at once, stage by stage (Rk4Stage, the agent process's stepping
  // too); in continuous mode the followers see their leaders' stage states. Each pass
  // evaluates one stage for its vehicles and writes the next stage's state; a pass reads only
  // the buffer the previous one wrote.
  const auto stage = [&](int s, std::vector<AgentVector>& y, std::vector<AgentVector>& next) {
    const double ts = Rk4StageTime(s, t, dt);
    pass([&, s, ts](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) {
        Rk4Stage(*agents_[i], s, t, dt, y[i], LeaderPositionAt(i, ts, y), slopes_[i], x_[i],
                 next[i]);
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

void Engine::Record(RunRecord& rec) const {
  const std::size_t n = agents_.size();
  std::vector<TruthRow> rows(n);
  for (std::size_t i = 0; i < n; ++i) {
    const AgentEval e = agents_[i]->Evaluate(t_, x_[i], LeaderPositionAt(i, t_, x_));
    const PlantState p = UnpackPlant(x_[i]);
    TruthRow& r = rows[i];
    r.p_N = p.p_N;
    r.euler = EulerFromRotation(p.q_NB.toRotationMatrix());
    r.nu = p.nu;
    r.u = e.control.u;
    r.u_delivered = ControlAxes(e.tau_delivered);
    r.p_estimate = agents_[i]->PositionEstimate(x_[i]);
    r.p_desired = e.desired.p;
    r.info_age_s = (leader_index_[i] < 0 || continuous_) ? 0.0 : inputs_[i].InformationAge(t_);
    r.valid = true;
  }
  rec.t.push_back(t_);
  rec.rows.push_back(std::move(rows));
}

RunRecord Engine::Run() {
  RunRecord rec;
  rec.mode = "in_process";
  for (const auto& a : agents_) rec.ids.push_back(a->id());
  const double dt = scenario_.step_s;
  const long steps = std::lround(scenario_.duration_s / dt);
  const long record_every = std::max(1L, std::lround(1.0 / (scenario_.record_hz * dt)));
  const long progress_every = std::max(1L, std::lround(1.0 / dt));
  if (options_.record) rec.rows.reserve(static_cast<std::size_t>(steps / record_every + 2));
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
  if (medium_) rec.medium = medium_->Record();
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    if (leader_index_[i] < 0 || (!links_[i] && !medium_)) continue;
    LinkRecord lr;
    lr.src = scenario_.vehicles[static_cast<std::size_t>(leader_index_[i])].id;
    lr.dst = agents_[i]->id();
    lr.counters = medium_ ? medium_->Counters(lr.src, lr.dst) : links_[i]->counters();
    lr.delay_mean_s = lr.counters.delay_mean_s;
    lr.delay_p50_s = lr.counters.delay_p50_s;
    lr.delay_p99_s = lr.counters.delay_p99_s;
    lr.delay_max_s = lr.counters.delay_max_s;
    rec.links.push_back(lr);
  }
  return rec;
}

}  // namespace auvsim
