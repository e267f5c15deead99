#include "common/channel/link_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace auvsim::channel {

std::string_view DropReasonName(DropReason reason) {
  switch (reason) {
    case DropReason::kLossRandom:
      return "loss_random";
    case DropReason::kLossBurst:
      return "loss_burst";
    case DropReason::kLossRange:
      return "loss_range";
    case DropReason::kBlackout:
      return "blackout";
    case DropReason::kPhysicsPer:
      return "physics_per";
    case DropReason::kCorrupted:
      return "corrupted";
    case DropReason::kQueueOverflow:
      return "queue_overflow";
    case DropReason::kBusy:
      return "busy";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// LinkCounters

bool LinkCounters::Consistent() const {
  const std::uint64_t by_reason =
      std::accumulate(dropped_by_reason.begin(), dropped_by_reason.end(), std::uint64_t{0});
  return sent == delivered + dropped + in_flight && dropped == by_reason &&
         duplicated == duplicates_delivered + duplicates_in_flight;
}

// ---------------------------------------------------------------------------------------------
// LinkModel

LinkModel::LinkModel(const LinkProfile& profile, std::uint64_t seed)
    : profile_(profile),
      rng_loss_(Mix64(seed ^ 0x6C6F7373ULL)),    // "loss"
      rng_jitter_(Mix64(seed ^ 0x6A697474ULL)),  // "jitt"
      modem_free_at_(-std::numeric_limits<double>::infinity()),
      last_rx_(-std::numeric_limits<double>::infinity()) {
  InitBurstState();
}

void LinkModel::InitBurstState() {
  // Start the Gilbert-Elliott chain in its stationary distribution, P(bad) = p / (p + r).
  const double u = Uniform01(rng_loss_);
  const RandomLossSpec& l = profile_.loss;
  ge_bad_ = l.model == RandomLossModel::kGilbertElliott &&
            u < l.p_good_to_bad / (l.p_good_to_bad + l.r_bad_to_good);
}

void LinkModel::SetProfile(const LinkProfile& profile) {
  const bool was_ge = profile_.loss.model == RandomLossModel::kGilbertElliott;
  profile_ = profile;
  if (!was_ge && profile_.loss.model == RandomLossModel::kGilbertElliott) InitBurstState();
}

std::size_t LinkModel::QueuedAt(double t) const {
  return static_cast<std::size_t>(
      std::count_if(queue_.begin(), queue_.end(), [t](double start) { return start > t; }));
}

bool LinkModel::InBlackout(double t) const {
  return std::any_of(profile_.blackouts.begin(), profile_.blackouts.end(),
                     [t](const BlackoutWindow& w) { return t >= w.start_s && t < w.end_s; });
}

SampleFate LinkModel::Drop(SampleFate fate, DropReason reason) {
  fate.drop = reason;
  ++counters_.dropped;
  ++counters_.dropped_by_reason[static_cast<std::size_t>(reason)];
  return fate;
}

double LinkModel::DrawJitter() {
  const JitterSpec& j = profile_.jitter;
  // One latent step per packet on the air, whatever the model, so streams stay aligned.
  const double w = StandardNormal(rng_jitter_);
  const double rho = j.correlation;
  jitter_z_ = jitter_started_ ? rho * jitter_z_ + std::sqrt(1.0 - rho * rho) * w : w;
  jitter_started_ = true;
  const double z = jitter_z_;
  switch (j.model) {
    case JitterModel::kNone:
      return 0.0;
    case JitterModel::kUniform:
      return j.min_s + (j.max_s - j.min_s) * StandardNormalCdf(z);
    case JitterModel::kNormal:
      return std::max(0.0, j.mean_s + j.sd_s * z);
    case JitterModel::kPareto:
      // Inverse CDF at u = Phi(z); 1 - u = Phi(-z) computed directly keeps the tail accurate.
      return j.scale_s / std::pow(StandardNormalCdf(-z), 1.0 / j.shape);
  }
  return 0.0;
}

void LinkModel::Schedule(double t_rx, double delay, bool duplicate) {
  pending_.push_back(Pending{t_rx, delay, duplicate});
  std::push_heap(pending_.begin(), pending_.end(),
                 [](const Pending& a, const Pending& b) { return a.t_rx > b.t_rx; });
  if (duplicate) {
    ++counters_.duplicated;
    ++counters_.duplicates_in_flight;
  } else {
    ++counters_.in_flight;
  }
}

SampleFate LinkModel::Submit(const PositionSample& sample, double t_now, double range_m) {
  ++counters_.sent;
  SampleFate fate;
  const ModemSpec& modem = profile_.modem;
  const double airtime = modem.AirtimeS();

  // Capacity: a half-duplex modem sends one packet at a time.
  double t_start = t_now;
  if (modem.present && modem.half_duplex) {
    while (!queue_.empty() && queue_.front() <= t_now) queue_.pop_front();
    if (modem_free_at_ > t_now) {
      if (modem.queue_limit == 0) return Drop(fate, DropReason::kBusy);
      if (queue_.size() >= static_cast<std::size_t>(modem.queue_limit)) {
        return Drop(fate, DropReason::kQueueOverflow);
      }
      t_start = modem_free_at_;
      queue_.push_back(t_start);
    }
    modem_free_at_ = t_start + airtime;
  }
  fate.t_air_start = t_start;

  // The packet is on the air: a fixed set of draws, then the first loss that applies.
  const double u_random = Uniform01(rng_loss_);
  const double u_transition = Uniform01(rng_loss_);
  const double u_range = Uniform01(rng_loss_);
  const double u_physics = Uniform01(rng_loss_);
  const double u_corrupt = Uniform01(rng_loss_);
  const double u_duplicate = Uniform01(rng_loss_);
  const double jitter = DrawJitter();

  const double range = std::max(range_m, 0.0);
  const RandomLossSpec& l = profile_.loss;
  std::optional<DropReason> random_loss;
  if (l.model == RandomLossModel::kBernoulli) {
    if (u_random < l.probability) random_loss = DropReason::kLossRandom;
  } else if (l.model == RandomLossModel::kGilbertElliott) {
    if (u_random < (ge_bad_ ? l.loss_bad : l.loss_good)) random_loss = DropReason::kLossBurst;
    ge_bad_ = ge_bad_ ? !(u_transition < l.r_bad_to_good) : u_transition < l.p_good_to_bad;
  }
  fate.packet_error_rate = PacketErrorRate(profile_, range);

  if (InBlackout(t_start)) return Drop(fate, DropReason::kBlackout);
  if (u_range < RangeLossProbability(profile_, range)) return Drop(fate, DropReason::kLossRange);
  if (random_loss) return Drop(fate, *random_loss);
  if (u_physics < fate.packet_error_rate) return Drop(fate, DropReason::kPhysicsPer);
  if (u_corrupt < profile_.corrupt_probability) return Drop(fate, DropReason::kCorrupted);

  const double propagation = profile_.propagation ? range / profile_.sound_speed_mps : 0.0;
  double t_rx = t_start + airtime + profile_.latency_s + propagation + jitter;
  if (!profile_.reorder) t_rx = std::max(t_rx, last_rx_);
  last_rx_ = std::max(last_rx_, t_rx);
  fate.t_rx = t_rx;
  Schedule(t_rx, t_rx - sample.t_tx, false);

  if (u_duplicate < profile_.duplicate_probability) {
    const double t_dup = t_rx + profile_.duplicate_delay_s;
    last_rx_ = std::max(last_rx_, t_dup);
    fate.t_rx_duplicate = t_dup;
    Schedule(t_dup, t_dup - sample.t_tx, true);
  }
  return fate;
}

std::size_t LinkModel::Due(double t) {
  const auto later = [](const Pending& a, const Pending& b) { return a.t_rx > b.t_rx; };
  std::size_t n = 0;
  while (!pending_.empty() && pending_.front().t_rx <= t) {
    std::pop_heap(pending_.begin(), pending_.end(), later);
    const Pending p = pending_.back();
    pending_.pop_back();
    if (p.duplicate) {
      --counters_.duplicates_in_flight;
      ++counters_.duplicates_delivered;
    } else {
      --counters_.in_flight;
      ++counters_.delivered;
      delay_.Add(p.delay);
    }
    ++n;
  }
  return n;
}

std::optional<double> LinkModel::NextDue() const {
  if (pending_.empty()) return std::nullopt;
  return pending_.front().t_rx;
}

}  // namespace auvsim::channel
