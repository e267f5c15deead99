#include "common/channel/mac.hpp"

#include <algorithm>
#include <cmath>

#include "common/base/rng.hpp"

namespace auvsim::channel {
namespace {
// Slot times are sums of a few doubles; an event scheduled at a slot start is inside it.
constexpr double kTimeEps = 1e-9;
constexpr std::uint64_t kTagCoin = 0x636F696EULL;     // "coin"
constexpr std::uint64_t kTagBackoff = 0x626B6F66ULL;  // "bkof"
constexpr std::uint64_t kTagGap = 0x67617073ULL;      // "gaps"
}  // namespace

double KeyedUniform(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
  const std::uint64_t x = Mix64(Mix64(Mix64(seed) ^ a) ^ Mix64(b + 0x9E3779B97F4A7C15ULL));
  return static_cast<double>(x >> 11U) * 0x1.0p-53;
}

MacSchedule::MacSchedule(const LinkProfile& profile, const std::vector<int>& node_ids,
                         std::uint64_t seed)
    : spec_(profile.mac), node_slots_(node_ids.size()), seed_(Mix64(seed ^ 0x6D6163ULL)) {
  if (auto issues = CheckMediumVehicles(profile, node_ids); !issues.empty()) {
    throw ProfileError(std::move(issues));
  }
  const double guard = spec_.guard_range_m / profile.sound_speed_mps;
  const double default_slot = spec_.slot_s > 0.0 ? spec_.slot_s : MediumAirtimeS(profile) + guard;
  if (spec_.type == MacType::kSlottedAloha) slot_s_ = default_slot;
  if (spec_.type != MacType::kTdma) return;
  double end = 0.0;
  if (spec_.slots.empty()) {
    for (std::size_t i = 0; i < node_ids.size(); ++i) {
      const auto& q = spec_.silent;  // silent vehicles have no slot
      if (std::find(q.begin(), q.end(), node_ids[i]) != q.end()) continue;
      slots_.push_back(Slot{i, end, default_slot});
      end += default_slot;
    }
  } else {
    for (const TdmaSlot& s : spec_.slots) {
      const auto owner = static_cast<std::size_t>(
          std::find(node_ids.begin(), node_ids.end(), s.owner) - node_ids.begin());
      const double start = s.start_s.value_or(end);
      slots_.push_back(Slot{owner, start, s.length_s});
      end = start + s.length_s;
    }
  }
  cycle_s_ = spec_.cycle_s > 0.0 ? std::max(spec_.cycle_s, end) : end;
  for (std::size_t k = 0; k < slots_.size(); ++k) node_slots_[slots_[k].node].push_back(k);
}

std::optional<TimeWindow> MacSchedule::NextSlot(std::size_t node, double t) const {
  if (spec_.type == MacType::kSlottedAloha) {
    const double k = std::ceil(t / slot_s_ - kTimeEps);
    const double start = std::max(0.0, k) * slot_s_;
    return TimeWindow{start, start + slot_s_};
  }
  if (spec_.type != MacType::kTdma || node >= node_slots_.size() || node_slots_[node].empty()) {
    return std::nullopt;
  }
  const double cycle = std::floor(std::max(t, 0.0) / cycle_s_);
  std::optional<TimeWindow> best;
  for (double c = cycle; c <= cycle + 1.0; c += 1.0) {
    for (const std::size_t k : node_slots_[node]) {
      const double start = c * cycle_s_ + slots_[k].start;
      if (start < t - kTimeEps) continue;
      if (!best || start < best->start) best = TimeWindow{start, start + slots_[k].length};
    }
    if (best) return best;
  }
  return best;
}

std::optional<TimeWindow> MacSchedule::SlotAt(std::size_t node, double t) const {
  if (spec_.type != MacType::kTdma || node >= node_slots_.size() || node_slots_[node].empty() ||
      t < -kTimeEps) {
    return std::nullopt;
  }
  const double cycle = std::floor(std::max(t, 0.0) / cycle_s_);
  // No cycle before the epoch t = 0; a time within rounding of a slot's end is past it.
  for (double c = std::max(0.0, cycle - 1.0); c <= cycle + 1.0; c += 1.0) {
    for (const std::size_t k : node_slots_[node]) {
      const double start = c * cycle_s_ + slots_[k].start;
      if (start - kTimeEps <= t && t < start + slots_[k].length - kTimeEps) {
        return TimeWindow{start, start + slots_[k].length};
      }
    }
  }
  return std::nullopt;
}

bool MacSchedule::SlotCoin(std::size_t node, double slot_start) const {
  const auto slot = static_cast<std::uint64_t>(std::llround(slot_start / slot_s_));
  return KeyedUniform(seed_ ^ kTagCoin, node, slot) < spec_.probability;
}

double MacSchedule::Backoff(std::size_t node, std::uint64_t k) const {
  return spec_.backoff_max_s * (1.0 - KeyedUniform(seed_ ^ kTagBackoff, node, k));
}

double MacSchedule::Gap(std::size_t node, std::uint64_t k) const {
  if (spec_.mean_gap_s <= 0.0) return 0.0;
  return -spec_.mean_gap_s * std::log1p(-KeyedUniform(seed_ ^ kTagGap, node, k));
}

}  // namespace auvsim::channel
