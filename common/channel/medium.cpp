#include "common/channel/medium.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "common/base/rng.hpp"
#include "common/channel/encoding.hpp"
#include "common/channel/physics.hpp"

namespace auvsim::channel {
namespace {

enum Kind : int { kArrivalEnd = 0, kTxEnd = 1, kArrivalStart = 2, kMacTick = 3, kMacAttempt = 4 };
constexpr double kEps = 1e-9;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kTagPer = 0x706572ULL;     // "per"
constexpr std::uint64_t kTagLoss = 0x6C6F7373ULL;  // "loss"

double Db(double x) { return 10.0 * std::log10(x); }
double Lin(double db) { return std::pow(10.0, db / 10.0); }

/// Stationary loss probability of the profile's random-loss model.
double RandomLoss(const RandomLossSpec& l) {
  switch (l.model) {
    case RandomLossModel::kNone:
      return 0.0;
    case RandomLossModel::kBernoulli:
      return l.probability;
    case RandomLossModel::kGilbertElliott: {
      const double bad = l.p_good_to_bad / (l.p_good_to_bad + l.r_bad_to_good);
      return bad * l.loss_bad + (1.0 - bad) * l.loss_good;
    }
  }
  return 0.0;
}

}  // namespace

std::string_view OutcomeName(Outcome outcome) {
  switch (outcome) {
    case Outcome::kDelivered:
      return "delivered";
    case Outcome::kNoise:
      return "noise";
    case Outcome::kCollision:
      return "collision";
    case Outcome::kHalfDuplex:
      return "half_duplex";
    case Outcome::kOutOfRange:
      return "out_of_range";
    case Outcome::kNotDetected:
      return "not_detected";
    case Outcome::kLinkLoss:
      return "link_loss";
  }
  return "?";
}

std::uint64_t PairCounters::Total() const {
  return std::accumulate(outcomes.begin(), outcomes.end(), std::uint64_t{0});
}

Medium::Medium(const LinkProfile& profile, std::vector<int> node_ids,
               const std::vector<std::pair<int, int>>& listens, std::uint64_t scenario_seed)
    : ids_(std::move(node_ids)), seed_(scenario_seed) {
  const std::size_t n = ids_.size();
  if (!profile.medium.present) {
    throw ProfileError({ProfileIssue{profile.mac.file, "medium", 0, 0,
                                     "profile '" + profile.name + "' has no medium block"}});
  }
  mac_ = std::make_unique<MacSchedule>(profile, ids_, seed_);
  Apply(profile);
  listens_.assign(n * n, 0);
  for (const auto& [src, dst] : listens) {
    const std::size_t s = IndexOf(src);
    const std::size_t d = IndexOf(dst);
    if (s >= n || d >= n || s == d) continue;
    listens_[s * n + d] = 1;
    delay_[{s, d}] = DelayHistogram();
  }
  nodes_.resize(n);
  pairs_.resize(n * n);
  positions_.assign(n, Vec3::Zero());
  StartMac(0.0);
}

std::size_t Medium::IndexOf(int id) const {
  return static_cast<std::size_t>(std::find(ids_.begin(), ids_.end(), id) - ids_.begin());
}

void Medium::Apply(const LinkProfile& profile) {
  profile_ = profile;
  silent_.assign(ids_.size(), 0);
  for (const int id : profile_.mac.silent) {
    if (const std::size_t i = IndexOf(id); i < ids_.size()) silent_[i] = 1;
  }
  airtime_ = MediumAirtimeS(profile_);
  const PhysicsSpec& phy = profile_.physics;
  noise_ = Lin(AmbientNoiseDb(phy.frequency_khz, phy.shipping, phy.wind_mps) +
               Db(phy.bandwidth_khz * 1000.0) + profile_.medium.noise_offset_db);
}

void Medium::StartMac(double t) {
  ++generation_;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    NodeState& st = nodes_[i];
    st.attempt_scheduled = false;
    st.waiting = false;
    st.used_slot = -1e300;
    if (const auto w = mac_->NextSlot(i, t)) Push(w->start, kMacTick, i, generation_);
    if (st.pending && (mac_->type() == MacType::kCsma || mac_->type() == MacType::kAloha)) {
      st.attempt_scheduled = true;
      Push(std::max(t, st.next_allowed), kMacAttempt, i, generation_);
    }
  }
}

std::vector<ProfileIssue> Medium::SetProfile(const LinkProfile& profile) {
  if (!profile.medium.present) {
    return {ProfileIssue{"", "medium", 0, 0,
                         "profile '" + profile.name +
                             "' has no medium block: the shared medium keeps '" + profile_.name +
                             "'"}};
  }
  LinkProfile noise_only = profile;  // only the noise level changes: the MAC carries on
  noise_only.name = profile_.name;
  noise_only.medium.noise_offset_db = profile_.medium.noise_offset_db;
  if (noise_only == profile_) {
    Apply(profile);
    return {};
  }
  std::unique_ptr<MacSchedule> mac;
  try {
    mac = std::make_unique<MacSchedule>(profile, ids_, seed_);
  } catch (const ProfileError& e) {
    return e.issues();
  }
  mac_ = std::move(mac);
  Apply(profile);
  StartMac(t_);
  return {};
}

void Medium::SetLinkOverlay(int src, int dst, const LinkProfile& overlay) {
  const std::size_t s = IndexOf(src);
  const std::size_t d = IndexOf(dst);
  if (s >= ids_.size() || d >= ids_.size()) return;
  overlays_[{s, d}] = Overlay{overlay};
}

void Medium::Push(double t, int kind, std::size_t node, std::uint64_t emission) {
  events_.push(Event{t, kind, event_seq_++, node, emission});
}

bool Medium::Offer(int node_id, const PositionSample& sample, double t_in) {
  const std::size_t i = IndexOf(node_id);
  if (i >= ids_.size() || !std::isfinite(t_in) || silent_[i] != 0) return false;
  const double t = std::max(t_in, t_);
  NodeState& st = nodes_[i];
  ++st.counters.offered;
  if (st.pending) ++st.counters.replaced;
  st.pending = sample;
  const bool on_air = st.tx_until > t + kEps;
  switch (mac_->type()) {
    case MacType::kAloha:
      if (on_air || t < st.next_allowed - kEps) {
        ++st.counters.mac_busy;
        st.pending.reset();
        return true;
      }
      break;
    case MacType::kCsma:
      if (on_air) return true;  // TxEnd tries again
      break;
    case MacType::kTdma: {
      const auto w = mac_->SlotAt(i, t);
      if (!w || st.used_slot == w->start || on_air) return true;  // the next slot tick tries
      break;
    }
    case MacType::kSlottedAloha:
      return true;  // slot ticks try
  }
  if (!st.attempt_scheduled) {
    st.attempt_scheduled = true;
    Push(std::max(t, st.next_allowed), kMacAttempt, i, generation_);
  }
  return true;
}

std::vector<MediumDelivery> Medium::Advance(double t, const std::vector<Vec3>& positions) {
  if (positions.size() != ids_.size()) {
    throw std::invalid_argument("Medium::Advance: " + std::to_string(positions.size()) +
                                " positions for " + std::to_string(ids_.size()) + " nodes");
  }
  positions_ = positions;
  while (!events_.empty() && events_.top().t <= t) {
    const Event e = events_.top();
    events_.pop();
    t_ = std::max(t_, e.t);
    Process(e);
  }
  t_ = std::max(t_, t);
  std::vector<MediumDelivery> out;
  const std::size_t n = ids_.size();
  while (auto d = deliveries_.PopDue(t)) {
    const std::size_t s = IndexOf(d->sample.src);
    const std::size_t r = IndexOf(d->dst);
    ++pairs_[s * n + r].due;
    delay_[{s, r}].Add(d->t_rx - d->sample.t_tx);
    out.push_back(MediumDelivery{d->dst, d->sample, d->t_rx});
  }
  return out;
}

double Medium::SettledBefore(double t_stamp) { return std::nextafter(t_stamp - kEps, -kInf); }

double Medium::NextEventTime() const {
  const double e = events_.empty() ? kInf : events_.top().t;
  return std::min(e, deliveries_.NextTime().value_or(kInf));
}

void Medium::Process(const Event& e) {
  switch (e.kind) {
    case kArrivalEnd:
      ArrivalEnd(e.node, e.emission, e.t);
      break;
    case kTxEnd:
      TxEnd(e.node, e.t);
      break;
    case kArrivalStart:
      ArrivalStart(e.node, e.emission, e.t);
      break;
    case kMacTick:
    case kMacAttempt:
      if (e.emission == generation_) MacEvent(e.node, e.t, e.kind == kMacTick);
      break;
    default:
      break;
  }
}

void Medium::MacEvent(std::size_t node, double t, bool slot_tick) {
  if (slot_tick) {
    if (const auto w = mac_->NextSlot(node, t + 1e-6)) {
      Push(w->start, kMacTick, node, generation_);
    }
  } else {
    nodes_[node].attempt_scheduled = false;
  }
  Attempt(node, t);
}

void Medium::Attempt(std::size_t i, double t) {
  NodeState& st = nodes_[i];
  if (!st.pending || st.tx_until > t + kEps) return;
  switch (mac_->type()) {
    case MacType::kTdma: {
      const auto w = mac_->SlotAt(i, t);
      if (!w || st.used_slot == w->start) return;
      if (t + airtime_ > w->end + kEps) {
        ++st.counters.no_fit;
        st.used_slot = w->start;
        return;
      }
      break;
    }
    case MacType::kSlottedAloha: {
      const auto w = mac_->NextSlot(i, t);
      if (!w || std::abs(w->start - t) > kEps || !mac_->SlotCoin(i, w->start)) return;
      break;
    }
    case MacType::kAloha:
      break;
    case MacType::kCsma:
      if (ChannelBusy(i)) {
        ++st.counters.deferred;
        st.attempt_scheduled = true;
        Push(t + mac_->Backoff(i, st.backoffs++), kMacAttempt, i, generation_);
        return;
      }
      break;
  }
  if (st.lock && profile_.medium.transmit_during_reception == TransmitPolicy::kWait) {
    if (!st.waiting) ++st.counters.waited;
    st.waiting = true;
    return;
  }
  Transmit(i, t);
}

void Medium::Transmit(std::size_t i, double t) {
  NodeState& st = nodes_[i];
  if (st.lock) {  // policy abort: the reception in progress is lost
    Emission& locked = emissions_.at(st.lock->emission);
    locked.arrivals[i].outcome = Outcome::kHalfDuplex;
    locked.arrivals[i].sinr_db = st.lock->min_sinr_db;
    ++st.counters.aborted_receptions;
    st.lock.reset();
  }
  const std::uint64_t key = next_emission_key_++;
  Emission& em = emissions_[key];
  em.src = i;
  em.number = ++st.emissions;
  em.sample = profile_.encoding.present ? Quantise(profile_.encoding, *st.pending) : *st.pending;
  st.pending.reset();
  em.t0 = t;
  em.airtime = airtime_;
  em.latency = profile_.latency_s;
  em.bits = profile_.modem.packet_bits + profile_.medium.header_bits;
  st.tx_until = t + airtime_;
  ++st.counters.emissions;
  st.counters.airtime_s += airtime_;
  if (mac_->type() == MacType::kTdma) {
    if (const auto w = mac_->SlotAt(i, t)) st.used_slot = w->start;
  }
  st.next_allowed = t + airtime_ + mac_->Gap(i, em.number);
  const MediumSpec& md = profile_.medium;
  const PhysicsSpec& phy = profile_.physics;
  const std::size_t n = ids_.size();
  em.arrivals.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    if (j == i) continue;
    Arrival& a = em.arrivals[j];
    a.range = (positions_[i] - positions_[j]).norm();
    ++em.open;
    if (!std::isfinite(a.range)) {  // an unknown (non-finite) position: heard by no one
      a.range = kInf;
      a.start = t;
      a.end = t + airtime_;
      a.outcome = Outcome::kOutOfRange;
      Push(a.end, kArrivalEnd, j, key);
      continue;
    }
    a.start = t + a.range / profile_.sound_speed_mps;
    a.end = a.start + airtime_;
    if (md.mode == MediumMode::kPhysics) {
      a.power = Lin(phy.source_level_db -
                    TransmissionLossDb(a.range, phy.frequency_khz, phy.spreading_k));
    } else {
      a.receivable = a.range <= md.communication_range_m;
      a.power = a.range <= md.interference_range_m ? 1.0 : 0.0;
      if (a.power == 0.0) a.outcome = Outcome::kOutOfRange;  // no effect at all: end only
    }
    if (!a.outcome) Push(a.start, kArrivalStart, j, key);
    Push(a.end, kArrivalEnd, j, key);
  }
  Push(t + airtime_, kTxEnd, i, 0);
  if (em.open == 0) emissions_.erase(key);
}

void Medium::TxEnd(std::size_t i, double t) {
  NodeState& st = nodes_[i];
  if (mac_->type() == MacType::kCsma && st.pending && !st.attempt_scheduled) {
    st.attempt_scheduled = true;
    Push(std::max(t, st.next_allowed), kMacAttempt, i, generation_);
  }
}

double Medium::Interference(std::size_t j) const {
  const NodeState& st = nodes_[j];
  double sum = 0.0;
  for (const auto& [key, power] : st.active) {
    if (!st.lock || st.lock->emission != key) sum += power;
  }
  return sum;
}

bool Medium::ChannelBusy(std::size_t j) const {
  const NodeState& st = nodes_[j];
  if (st.lock) return true;
  if (profile_.medium.mode == MediumMode::kProtocol) return !st.active.empty();
  double sum = 0.0;
  for (const auto& [key, power] : st.active) sum += power;
  return sum > 0.0 && Db(sum / noise_) >= mac_->spec().sense_threshold_db;
}

void Medium::ArrivalStart(std::size_t j, std::uint64_t key, double t) {
  Emission& em = emissions_.at(key);
  Arrival& a = em.arrivals[j];
  NodeState& st = nodes_[j];
  if (st.lock) CloseChunk(j, t);
  const double interference = Interference(j);
  const bool on_air = st.tx_until > t + kEps;
  bool lock = false;
  if (profile_.medium.mode == MediumMode::kPhysics) {
    const double threshold = profile_.medium.detection_threshold_db;
    a.sinr_db = Db(a.power / (noise_ + interference));
    if (on_air) {
      a.outcome = Outcome::kHalfDuplex;
    } else if (Db(a.power / noise_) < threshold) {
      a.outcome = Outcome::kOutOfRange;
    } else if (st.lock) {
      a.outcome = Outcome::kCollision;
    } else if (a.sinr_db < threshold) {
      a.outcome = Outcome::kNotDetected;
    } else {
      lock = true;
    }
  } else if (on_air) {
    a.outcome = Outcome::kHalfDuplex;
  } else if (!a.receivable) {
    a.outcome = Outcome::kOutOfRange;
  } else if (st.lock) {
    a.outcome = Outcome::kCollision;
  } else {
    lock = true;
  }
  st.active.emplace_back(key, a.power);
  if (lock) {
    Lock l;
    l.emission = key;
    l.chunk_start = t;
    st.lock = l;
  }
}

void Medium::CloseChunk(std::size_t j, double t) {
  Lock& l = *nodes_[j].lock;
  const double dur = t - l.chunk_start;
  l.chunk_start = t;
  if (dur <= kEps) return;  // overlaps shorter than a nanosecond are rounding, not interference
  const double interference = Interference(j);
  if (interference > 0.0) l.interfered = true;
  if (profile_.medium.mode != MediumMode::kPhysics) return;
  const Emission& em = emissions_.at(l.emission);
  const double p = em.arrivals[j].power;
  const double bits = static_cast<double>(em.bits) * dur / em.airtime;
  const double b_per_r = profile_.physics.bandwidth_khz * 1000.0 / profile_.modem.bit_rate_bps;
  const Modulation mod = profile_.physics.modulation;
  const double sinr = p / (noise_ + interference);
  l.log_ok += bits * std::log1p(-std::min(BitErrorRate(mod, sinr * b_per_r), 1.0 - 1e-16));
  l.log_ok_noise +=
      bits * std::log1p(-std::min(BitErrorRate(mod, p / noise_ * b_per_r), 1.0 - 1e-16));
  l.min_sinr_db = std::min(l.min_sinr_db, Db(sinr));
}

Outcome Medium::DecideLocked(std::size_t j, const Arrival& a, const Emission& em) {
  const Lock& l = *nodes_[j].lock;
  if (profile_.medium.mode != MediumMode::kPhysics) {
    return l.interfered ? Outcome::kCollision : Outcome::kDelivered;
  }
  const double threshold = profile_.medium.sinr_threshold_db;
  if (l.min_sinr_db < threshold) {
    return Db(a.power / noise_) >= threshold ? Outcome::kCollision : Outcome::kNoise;
  }
  const std::uint64_t pair_seed = LinkSeed(seed_, ids_[em.src], ids_[j]);
  const double u = KeyedUniform(pair_seed ^ kTagPer, em.number, 0);
  if (u < -std::expm1(l.log_ok_noise)) return Outcome::kNoise;
  if (u < -std::expm1(l.log_ok)) return Outcome::kCollision;
  return Outcome::kDelivered;
}

bool Medium::LinkLoss(std::size_t src, std::size_t dst, const Emission& em) const {
  const auto it = overlays_.find({src, dst});
  const LinkProfile& p = it != overlays_.end() ? it->second.profile : profile_;
  const bool blackout = std::any_of(p.blackouts.begin(), p.blackouts.end(), [&](const auto& w) {
    return em.t0 >= w.start_s && em.t0 < w.end_s;
  });
  if (blackout) return true;
  const std::uint64_t pair_seed = LinkSeed(seed_, ids_[src], ids_[dst]) ^ kTagLoss;
  const double range = em.arrivals[dst].range;
  return KeyedUniform(pair_seed, em.number, 1) < RangeLossProbability(p, range) ||
         KeyedUniform(pair_seed, em.number, 2) < RandomLoss(p.loss) ||
         KeyedUniform(pair_seed, em.number, 3) < p.corrupt_probability;
}

void Medium::ArrivalEnd(std::size_t j, std::uint64_t key, double t) {
  Emission& em = emissions_.at(key);
  Arrival& a = em.arrivals[j];
  NodeState& st = nodes_[j];
  if (st.lock) CloseChunk(j, t);
  if (st.lock && st.lock->emission == key) {
    a.outcome = DecideLocked(j, a, em);
    a.sinr_db = st.lock->min_sinr_db;
    st.lock.reset();
  }
  const auto it = std::find_if(st.active.begin(), st.active.end(),
                               [key](const auto& x) { return x.first == key; });
  if (it != st.active.end()) st.active.erase(it);
  Finish(j, em, a, t);
  if (st.waiting && !st.lock) {
    st.waiting = false;
    st.attempt_scheduled = true;
    Push(t, kMacAttempt, j, generation_);
  }
  if (--em.open == 0) emissions_.erase(key);
}

void Medium::Finish(std::size_t j, const Emission& em, Arrival& a, double t) {
  const std::size_t n = ids_.size();
  Outcome o = a.outcome.value_or(Outcome::kCollision);
  if (o == Outcome::kDelivered && LinkLoss(em.src, j, em)) o = Outcome::kLinkLoss;
  a.outcome = o;
  ++pairs_[em.src * n + j].outcomes[static_cast<std::size_t>(o)];
  NodeCounters& c = nodes_[j].counters;
  ++c.received[static_cast<std::size_t>(o)];
  const bool wanted = listens_[em.src * n + j] != 0;
  if (o == Outcome::kDelivered) {
    if (wanted) {
      deliveries_.Push(t + em.latency, ids_[j], em.sample);
    } else {
      ++c.overheard;
    }
  }
  if (!records_on_) return;
  ArrivalRecord r;
  r.emission = em.number;
  r.src = ids_[em.src];
  r.dst = ids_[j];
  r.sample = em.sample;
  r.t_emit = em.t0;
  r.t_start = a.start;
  r.t_end = a.end;
  r.range_m = a.range;
  r.sinr_db = a.sinr_db;
  r.outcome = o;
  r.wanted = wanted;
  records_.push_back(r);
}

std::vector<ArrivalRecord> Medium::TakeRecords() {
  std::vector<ArrivalRecord> out;
  out.swap(records_);
  return out;
}

const PairCounters& Medium::pair(int src, int dst) const {
  const std::size_t s = IndexOf(src);
  const std::size_t d = IndexOf(dst);
  if (s >= ids_.size() || d >= ids_.size()) throw std::out_of_range("Medium::pair: unknown node");
  return pairs_[s * ids_.size() + d];
}

const NodeCounters& Medium::node(int id) const {
  const std::size_t i = IndexOf(id);
  if (i >= ids_.size()) throw std::out_of_range("Medium::node: unknown node");
  return nodes_[i].counters;
}

const DelayHistogram& Medium::delay(int src, int dst) const {
  const auto it = delay_.find({IndexOf(src), IndexOf(dst)});
  if (it == delay_.end()) throw std::out_of_range("Medium::delay: not a listened pair");
  return it->second;
}

bool Medium::listens(int src, int dst) const {
  const std::size_t s = IndexOf(src);
  const std::size_t d = IndexOf(dst);
  return s < ids_.size() && d < ids_.size() && listens_[s * ids_.size() + d] != 0;
}

bool Medium::transmits(int id) const {
  const std::size_t i = IndexOf(id);
  return i < ids_.size() && silent_[i] == 0;
}

}  // namespace auvsim::channel
