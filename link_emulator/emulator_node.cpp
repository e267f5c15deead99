#include "link_emulator/emulator_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <thread>
#include <utility>

#include "auvsim_msgs.h"
#include "common/channel/link_schedule.hpp"
#include "idl/bridge/convert.hpp"
#include "runtime/command_guard.hpp"

namespace auvsim {

namespace fdds = eprosima::fastdds::dds;

/// Dispatches every reader's callbacks to the node (runs on Fast DDS threads).
class EmulatorNode::Listener final : public fdds::DataReaderListener {
 public:
  explicit Listener(EmulatorNode& node) : node_(node) {}
  void on_data_available(fdds::DataReader* reader) override {
    if (reader == node_.tx_reader_) {
      node_.OnPositionTx();
    } else if (reader == node_.truth_reader_) {
      node_.OnTruth();
    } else if (reader == node_.command_reader_) {
      node_.OnLinkCommand();
    } else if (reader == node_.control_reader_) {
      node_.OnRunControl();
    }
  }
  void on_subscription_matched(fdds::DataReader* reader,
                               const fdds::SubscriptionMatchedStatus& status) override {
    node_.log_->debug("{}: {} writer(s) matched", reader->get_topicdescription()->get_name(),
                      status.current_count);
    // By topic, not by node_.tx_reader_: writers already discovered match while the reader
    // is being created, before that pointer is set, and every match must be seen.
    if (reader->get_topicdescription()->get_name() == dds::TopicName(dds::TopicKind::kPositionTx)) {
      node_.OnPositionWriter(status.last_publication_handle, status.current_count_change > 0);
    }
  }

 private:
  EmulatorNode& node_;
};

EmulatorNode::EmulatorNode(const EmulatorOptions& options, const Scenario& scenario,
                           const SimClock& clock, std::shared_ptr<spdlog::logger> log)
    : options_(options),
      clock_(clock),
      log_(std::move(log)),
      relay_(MakeChannel(options.base_profile, scenario)),
      rejections_(log_),
      listener_(std::make_unique<Listener>(*this)) {
  PositionLimits limits;
  limits.max_future_s = ClockToleranceS(scenario.step_s, clock_.time_scale());
  for (const VehicleSpec& v : scenario.vehicles) {
    limits.start = v.initial.position_m;
    validators_.emplace(v.id, PositionValidator(v.id, limits));
    truth_validators_.emplace(v.id, PositionValidator(v.id, limits));
    true_validators_.emplace(v.id, PositionValidator(v.id, limits));
  }
  auto scheduler = std::make_unique<LinkScheduler>(relay_.links(), options_.base_profile);
  scheduler->AddScenarioSchedule(scenario);
  relay_.SetScheduler(std::move(scheduler));
  log_->info("channel: {}", relay_.Describe());
  dds::ParticipantOptions po = options_.participant;
  if (po.listener == nullptr) po.listener = &discovery_;
  participant_ = std::make_unique<dds::Participant>(po);
  // One position_rx writer per destination, each in that destination's partition: a
  // delivery reaches only its follower's reader (no fan-out, no filter per sample). A
  // destination of an RxGroup has its writer on the group's participant, which only the
  // group's agents discover.
  std::map<int, dds::Participant*> rx_owner;
  for (const RxGroup& g : options_.rx_groups) {
    dds::ParticipantOptions gp = po;
    gp.name = fmt::format("link_emulator_rx{}", rx_participants_.size());
    gp.participant_id = g.participant_id;
    gp.announce_ids = g.announce_ids;
    gp.hub = false;  // it only writes, to a group's agents
    rx_participants_.push_back(std::make_unique<dds::Participant>(gp));
    for (const int v : g.vehicles) rx_owner.emplace(v, rx_participants_.back().get());
    log_->info("position_rx of vehicles {}: participant id {}, announced to ids {}",
               FormatIdList(g.vehicles), g.participant_id, FormatIdList(g.announce_ids));
  }
  for (const auto& l : relay_.links()) {
    if (rx_writers_.count(l.dst) != 0) continue;
    const auto owner = rx_owner.find(l.dst);
    dds::Participant& p = owner != rx_owner.end() ? *owner->second : *participant_;
    rx_writers_.emplace(l.dst, p.CreatePositionRxWriter(l.dst));
  }
  stats_writer_ = participant_->CreateWriter(dds::TopicKind::kLinkStats);
  // A shared medium has counters of its own (per node, per pair) beside the links'.
  if (relay_.Record()) medium_writer_ = participant_->CreateWriter(dds::TopicKind::kMediumStats);
  if (options_.event_log) {
    relay_.EnableEventLog();
    events_writer_ = participant_->CreateWriter(dds::TopicKind::kLinkEvents);
  }
  delivery_ = std::make_unique<DeliveryThread>(relay_, clock_, [this](const PositionDelivery& d) {
    msgs::PositionDelivery m = dds::ToMsg(d);
    const auto it = rx_writers_.find(d.dst);
    if (it == rx_writers_.end() || !it->second->write(&m)) {
      write_failures_.fetch_add(1, std::memory_order_relaxed);
    }
  });
  delivery_->Start();
  // Readers last: their callbacks use the writers and the delivery thread.
  truth_reader_ = participant_->CreateReader(dds::TopicKind::kTruth, listener_.get());
  command_reader_ = participant_->CreateReader(dds::TopicKind::kLinkCommand, listener_.get());
  control_reader_ = participant_->CreateReader(dds::TopicKind::kRunControl, listener_.get());
  tx_reader_ = participant_->CreateReader(dds::TopicKind::kPositionTx, listener_.get());
  for (const auto& l : relay_.links()) {
    log_->info("link {} -> {}: profile '{}'", l.src, l.dst, options_.base_profile.name);
  }
  for (std::size_t i = 0; i < scenario.link_schedule.size(); ++i) {
    const LinkScheduleEntry& e = scenario.link_schedule[i];
    log_->info("link_schedule[{}]: links {} at t={:.3f} s{}", i, e.links, e.at_s,
               e.duration_s ? fmt::format(" for {:.3f} s", *e.duration_s) : std::string());
  }
}

EmulatorNode::~EmulatorNode() {
  // The delivery thread writes through rx_writers_: stop it before the entities go.
  if (delivery_) delivery_->Stop();
  rx_participants_.clear();
  participant_.reset();
}

bool EmulatorNode::ValidatePosition(const PositionSample& s, const Vec3& p_true, double t_now) {
  std::lock_guard lock(validate_mutex_);
  // The estimate and the true position are each checked as a track of their own (finite,
  // reachable at the vehicle's speed, in time): a poisoned true position would move the
  // sender on the medium. Both tracks move on only when both pass (checked on copies).
  PositionSample truth = s;
  truth.p_N = p_true;
  const auto it = validators_.find(s.src);
  RejectReason why = RejectReason::kWrongSource;
  std::string what = "position_tx/";
  if (it != validators_.end()) {
    PositionValidator estimate = it->second;
    PositionValidator& true_track = true_validators_.at(s.src);
    PositionValidator true_next = true_track;
    if (estimate.Check(s, t_now, &why) != SampleVerdict::kRejected) {
      if (true_next.Check(truth, t_now, &why) != SampleVerdict::kRejected) {
        it->second = std::move(estimate);
        true_track = std::move(true_next);
        return true;
      }
      what += "p_true_N/";
    }
  }
  rejections_.Count(what + RejectReasonName(why), fmt::format("src {} seq {} t_tx {} at t={:.3f} s",
                                                              s.src, s.seq, s.t_tx, t_now));
  return false;
}

namespace {
WriterId WriterOf(const eprosima::fastdds::dds::InstanceHandle_t& handle) {
  WriterId id{};
  const eprosima::fastrtps::rtps::octet* v = handle.value;
  std::copy(v, v + id.size(), id.begin());
  return id;
}
}  // namespace

void EmulatorNode::OnPositionTx() {
  msgs::PositionSample m;
  fdds::SampleInfo info;
  bool any = false;
  while (dds::TakeNext(tx_reader_, m, &info)) {
    const PositionSample s = dds::FromMsg(m);
    const Vec3 p_true = dds::TruePosition(m);
    const double now = clock_.Now();
    if (ValidatePosition(s, p_true, now)) {
      any = relay_.Ingest(s, p_true, now, WriterOf(info.publication_handle)) || any;
    }
  }
  if (any) delivery_->Notify();
}

void EmulatorNode::OnPositionWriter(const eprosima::fastdds::dds::InstanceHandle_t& writer,
                                    bool matched) {
  if (matched) {
    relay_.WriterMatched(WriterOf(writer));
    return;
  }
  // The shared medium stops waiting for that writer's vehicle: wake the delivery side.
  relay_.WriterLost(WriterOf(writer));
  if (delivery_) delivery_->Notify();
}

void EmulatorNode::OnTruth() {
  msgs::VehicleTruth m;
  while (dds::TakeNext(truth_reader_, m)) {
    const auto& eta = m.eta();
    // Only the geometry is used here: the position of a known vehicle, checked like a
    // position sample (its tick count orders it).
    PositionSample s;
    s.src = m.id();
    s.seq = static_cast<std::uint32_t>(m.ticks());
    s.t_tx = m.t();
    s.p_N = Vec3(eta[0], eta[1], eta[2]);
    RejectReason why = RejectReason::kWrongSource;
    const auto it = truth_validators_.find(s.src);
    const SampleVerdict v = it == truth_validators_.end() ? SampleVerdict::kRejected
                                                          : it->second.Check(s, clock_.Now(), &why);
    if (v == SampleVerdict::kAccepted) {
      relay_.UpdatePosition(s.src, s.p_N);
    } else if (v == SampleVerdict::kRejected) {
      rejections_.Count(std::string("truth/") + RejectReasonName(why),
                        fmt::format("id {} t {}", s.src, s.t_tx));
    }
  }
}

void EmulatorNode::OnLinkCommand() {
  msgs::LinkCommand m;
  while (dds::TakeNext(command_reader_, m)) {
    const LinkCommand c = dds::FromMsg(m);
    if (const auto problem = dds::CheckLinkCommand(c)) {
      commands_refused_.fetch_add(1, std::memory_order_relaxed);
      rejections_.Count("link_command/" + problem->kind,
                        fmt::format("#{}: {}", c.cmd_seq, problem->message));
      continue;
    }
    const std::string error = ApplyCommand(c);
    if (error.empty()) {
      commands_applied_.fetch_add(1, std::memory_order_relaxed);
    } else {
      commands_refused_.fetch_add(1, std::memory_order_relaxed);
      log_->warn("link_command #{} from '{}' REFUSED (links keep their profiles): {}", c.cmd_seq,
                 c.issuer, error);
    }
  }
}

namespace {
std::string OneLine(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ';');
  return s;
}
}  // namespace

std::string EmulatorNode::ApplyCommand(const LinkCommand& c) {
  const dds::LinkCommandPlan plan = dds::PlanLinkCommand(c, relay_.links(), options_.profile_dirs);
  if (plan.refused()) return plan.refusal;
  const double now = clock_.Now();
  const double start = std::max(c.start_t, now);  // < 0 or in the past: now
  const std::string origin = "link_command #" + std::to_string(c.cmd_seq);
  if (!plan.profile) {
    relay_.WithScheduler([&](LinkScheduler& s) { s.Clear(start, plan.links, origin); });
    log_->info("{} from '{}': clear links '{}' at t={:.3f} s (back to '{}')", origin, c.issuer,
               c.selector, start, options_.base_profile.name);
    return {};
  }
  const channel::LinkProfile& profile = *plan.profile;
  if (const std::string unfit = relay_.Check(profile); !unfit.empty()) {
    return "profile '" + profile.name + "' cannot run on this channel: " + OneLine(unfit);
  }
  std::optional<double> duration;
  if (c.duration_s > 0.0) duration = c.duration_s;
  if (duration && c.start_t >= 0.0 && c.start_t + *duration <= now) {
    log_->info("{} from '{}': its window [{:.3f}, {:.3f}) s is over; nothing to do", origin,
               c.issuer, c.start_t, c.start_t + *duration);
    return {};
  }
  relay_.WithScheduler(
      [&](LinkScheduler& s) { s.Add(start, duration, plan.links, profile, origin); });
  log_->info("{} from '{}': links '{}' -> profile '{}' at t={:.3f} s, {}", origin, c.issuer,
             c.selector, profile.name, start,
             duration ? fmt::format("for {:.3f} s", *duration) : std::string("until cleared"));
  return {};
}

bool EmulatorNode::ApplySchedule(double t) {
  const std::vector<LinkProfileChange> changes = relay_.AdvanceSchedule(t);
  for (const LinkProfileChange& c : changes) {
    log_->info("t={:.3f} s: link {}: profile '{}' -> '{}' ({})", c.t, LinkName(c.key), c.from, c.to,
               c.origin);
  }
  for (const std::string& r : relay_.TakeRefusals()) {
    log_->warn("profile change REFUSED, the link keeps its profile: {}", OneLine(r));
  }
  return !changes.empty();
}

void EmulatorNode::OnRunControl() {
  msgs::RunControl m;
  while (dds::TakeNext(control_reader_, m)) {
    if (m.stop()) {
      log_->info("run_control #{}: stop requested ({})", m.cmd_seq(), m.reason());
      stop_requested_.store(true);
    }
  }
}

void EmulatorNode::PublishStats(double t) {
  std::uint64_t gaps = 0, sent = 0, delivered = 0, dropped = 0;
  for (const LinkStatsSample& s : relay_.Stats(t)) {
    msgs::LinkStats m = dds::ToMsg(s);
    if (!stats_writer_->write(&m)) write_failures_.fetch_add(1, std::memory_order_relaxed);
    log_->debug(
        "t={:.1f} link {}->{}: sent {} delivered {} dropped {} in flight {} gaps {} "
        "delay mean {:.6f} p99 {:.6f} max {:.6f} s",
        t, s.src, s.dst, s.sent, s.delivered, s.dropped, s.in_flight, s.unintended_gaps,
        s.delay_mean, s.delay_p99, s.delay_max);
    gaps += s.unintended_gaps;
    sent += s.sent;
    delivered += s.delivered;
    dropped += s.dropped;
  }
  if (medium_writer_ != nullptr) {
    MediumStatsSample ms;
    ms.t = t;
    ms.medium = relay_.Record().value_or(MediumRecord{});
    msgs::MediumStats m = dds::ToMsg(ms);
    if (!medium_writer_->write(&m)) write_failures_.fetch_add(1, std::memory_order_relaxed);
  }
  log_->debug(
      "t={:.1f} total sent {} delivered {} dropped {} unintended gaps {} out-of-order {} "
      "unrouted {} write failures {} worst lateness {:.6f} s",
      t, sent, delivered, dropped, gaps, relay_.out_of_order_inputs(), relay_.unrouted_inputs(),
      write_failures_.load(), delivery_->worst_lateness());
}

bool EmulatorNode::WaitForEventLogReader(double timeout_s, const std::atomic<bool>& stop) const {
  if (events_writer_ == nullptr) return false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!stop.load() && std::chrono::steady_clock::now() < deadline) {
    fdds::PublicationMatchedStatus st{};
    events_writer_->get_publication_matched_status(st);
    if (st.current_count > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

void EmulatorNode::PublishEvents() {
  if (events_writer_ == nullptr) return;
  const std::vector<LinkEvent> events = relay_.TakeEvents();
  constexpr std::size_t kBatch = 4096;  // the IDL bound
  for (std::size_t first = 0; first < events.size(); first += kBatch) {
    const std::size_t last = std::min(events.size(), first + kBatch);
    msgs::LinkEventBatch m;
    m.batch_seq(++event_batches_);
    std::vector<msgs::LinkEvent> batch;
    batch.reserve(last - first);
    for (std::size_t i = first; i < last; ++i) batch.push_back(dds::ToMsg(events[i]));
    m.events(std::move(batch));
    if (!events_writer_->write(&m)) write_failures_.fetch_add(1, std::memory_order_relaxed);
    events_published_ += last - first;
  }
}

void EmulatorNode::Run(const std::atomic<bool>& stop) {
  const double period = options_.stats_period_s;
  double t_next = std::ceil(clock_.Now() / period) * period;
  int reports = 0;
  while (!stop.load() && !stop_requested_.load()) {
    const double now = clock_.Now();
    // Profile changes (schedule, commands): applied, logged, and reported at once so the
    // monitor sees the new profile at the time it took effect.
    if (ApplySchedule(now)) PublishStats(now);
    PublishEvents();
    if (now >= t_next) {
      PublishStats(t_next);
      if (++reports % 10 == 0) {
        log_->info(
            "t={:.0f} s: {} samples released, write failures {}, link commands applied {} "
            "refused {}, unintended gaps by link in link_stats",
            t_next, delivery_->released(), write_failures_.load(), commands_applied_.load(),
            commands_refused_.load());
      }
      t_next += period;
      // No catch-up burst after a stall: re-phase to the next period boundary.
      if (t_next < now) t_next = std::ceil(now / period) * period;
    }
    // Wake for the next report, the next scheduled change, or to pick up commands (50 ms).
    const double wake =
        std::min({t_next, relay_.NextScheduleChange(), now + 0.05 * clock_.time_scale()});
    if (!clock_.SleepUntil(std::max(wake, now), stop)) break;
  }
  // Final report so the monitor sees the counters at the end.
  delivery_->Stop();
  PublishStats(clock_.Now());
  PublishEvents();
  if (events_writer_ != nullptr) {
    log_->info("event log: {} events in {} batches", events_published_, event_batches_);
    events_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2.0));
  }
  stats_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0.5));
  if (medium_writer_ != nullptr) {
    medium_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0.5));
  }
}

}  // namespace auvsim
