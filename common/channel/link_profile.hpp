// A link profile: the channel of one directed link as plain data, and its strict YAML loader.
// Struct members are SI (s, m, m/s, bit/s); the file's keys carry their unit (`latency_ms`,
// `sound_speed_mps`, `packet_bytes`, ...) and the loader converts once. Every key is checked
// by the project's one strict reader (common/base/yaml_reader.hpp): unknown keys, wrong types,
// out-of-range values and unknown names are collected and thrown together as one ProfileError
// (file, key path, 1-based line for each).
//
// yaml-cpp stays out of this header: YAML::Node is only forward-declared, for callers that
// already hold a node (a link_command or a scenario carrying an inline profile).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/config_issue.hpp"
#include "common/channel/medium_spec.hpp"
#include "common/channel/physics.hpp"

namespace YAML {
class Node;
}

namespace auvsim::channel {

enum class JitterModel { kNone, kUniform, kNormal, kPareto };

/// Random delay added to every packet. Draws are correlated by a Gaussian copula: a latent
/// z_n = rho z_(n-1) + sqrt(1 - rho^2) w_n (w_n standard normal) is mapped through the chosen
/// distribution's quantile function, so the marginal distribution is exactly the configured one
/// for any rho and the latent has lag-1 autocorrelation rho.
struct JitterSpec {
  JitterModel model = JitterModel::kNone;
  double min_s = 0.0, max_s = 0.0;    // uniform [min, max)
  double mean_s = 0.0, sd_s = 0.0;    // normal(mean, sd), censored at 0 (max(0, x))
  double scale_s = 0.0, shape = 0.0;  // Pareto type I: support [scale, inf)
  double correlation = 0.0;           // AR(1) coefficient rho in [0, 1)

  bool operator==(const JitterSpec&) const = default;
};

enum class RandomLossModel { kNone, kBernoulli, kGilbertElliott };

/// Random (range-independent) loss, evaluated per packet on the air.
struct RandomLossSpec {
  RandomLossModel model = RandomLossModel::kNone;
  double probability = 0.0;  // Bernoulli loss probability
  // Gilbert-Elliott: per packet, loss with probability loss_good / loss_bad in the current
  // state, then a transition good->bad with p_good_to_bad or bad->good with r_bad_to_good.
  // Stationary P(bad) = p / (p + r); mean sojourn in bad = 1 / r packets.
  double p_good_to_bad = 0.0;
  double r_bad_to_good = 1.0;
  double loss_good = 0.0;
  double loss_bad = 1.0;

  bool operator==(const RandomLossSpec&) const = default;
};

/// One point of the range-loss table; the loss probability is linearly interpolated between
/// points and clamped at the ends.
struct RangeLossPoint {
  double range_m = 0.0;
  double loss_probability = 0.0;

  bool operator==(const RangeLossPoint&) const = default;
};

/// No packet whose transmission starts in [start_s, end_s) (sim time) is received.
struct BlackoutWindow {
  double start_s = 0.0;
  double end_s = 0.0;

  bool operator==(const BlackoutWindow&) const = default;
};

/// The sending modem. Absent (`present == false`): no airtime, no capacity limit.
struct ModemSpec {
  bool present = false;
  double bit_rate_bps = 0.0;  // airtime = packet_bits / bit_rate_bps
  int packet_bits = 256;      // file: packet_bytes (32 bytes = one position frame)
  bool half_duplex = true;    // one packet on the air at a time
  int queue_limit = 0;        // packets that may wait for the modem; 0: drop when busy
  int max_payload_bits = 0;   // file: max_payload_bytes; the largest frame (0: no limit)

  [[nodiscard]] double AirtimeS() const { return present ? packet_bits / bit_rate_bps : 0.0; }
  bool operator==(const ModemSpec&) const = default;
};

struct LinkProfile {
  std::string name = "ideal";
  std::string description;

  // Delay = latency + propagation (range / sound speed) + airtime + jitter.
  double latency_s = 0.0;   // file: latency_ms
  bool propagation = true;  // add range / sound speed
  double sound_speed_mps = 1500.0;
  JitterSpec jitter;
  bool reorder = false;  // false: FIFO per link (never delivered before the previous)

  ModemSpec modem;

  RandomLossSpec loss;
  std::vector<RangeLossPoint> range_loss;  // empty: no range-dependent loss
  std::vector<BlackoutWindow> blackouts;
  double duplicate_probability = 0.0;  // a delivered packet is delivered again ...
  double duplicate_delay_s = 0.0;      // ... this much later (file: duplicate.delay_ms)
  double corrupt_probability = 0.0;    // bad CRC: counted as a loss (reason corrupted)

  bool physics_enabled = false;  // the `physics:` block is present
  PhysicsSpec physics;

  // The shared broadcast medium (`medium:` and `mac:` blocks; medium.hpp). When present, every
  // vehicle has one half-duplex modem on one channel, instead of one pipe per directed link;
  // the loss / blackout / range-table keys above then apply on top, per directed link.
  MediumSpec medium;
  MacSpec mac;
  EncodingSpec encoding;  // `encoding:` (shared medium only): the payload and its quantisation

  bool operator==(const LinkProfile&) const = default;
};

/// The ideal channel: instantaneous, lossless, no propagation delay.
LinkProfile IdealProfile();

/// Loss probability of the range table at `range_m` (0 when the table is empty).
double RangeLossProbability(const LinkProfile& profile, double range_m);

/// Physics PER of one packet over `range_m` (0 when the physics model is off).
double PacketErrorRate(const LinkProfile& profile, double range_m);

/// Range (m) at which the physics PER equals `per` (see physics.hpp). Requires physics and
/// a modem; throws std::invalid_argument otherwise.
double RangeAtPer(const LinkProfile& profile, double per = 0.5);

/// Time on the air of one packet on the shared medium: preamble + (payload + header) bits /
/// bit rate + transmit delay (0 without a modem).
double MediumAirtimeS(const LinkProfile& profile);

/// A profile's problems are the config reader's (common/base/config_issue.hpp): file, line, column,
/// key path (e.g. "loss.probability", "blackouts[1].start_s"; empty: the document), message.
/// ProfileError lists every problem of one profile in file (line) order.
using ProfileIssue = ConfigIssue;
using ProfileError = ConfigError;

/// Reads and validates a profile file. Throws ProfileError (also when the file cannot be read).
LinkProfile LoadLinkProfile(const std::filesystem::path& path);

/// Parses profile text; `display_name` is used in messages and as the default name (its stem).
LinkProfile ParseLinkProfile(std::string_view text, const std::string& display_name);

/// Parses a profile from a node of a larger document (lines are those of that document);
/// `key_prefix` is prepended to key paths in messages (e.g. "communication.link_profile").
LinkProfile ParseLinkProfileNode(const YAML::Node& node, const std::string& display_name,
                                 const std::string& key_prefix = "");

/// A bare name (no directory separator, no .yaml/.yml extension), e.g. `harsh`, means
/// profiles_dir/harsh.yaml; anything else is a path, returned unchanged.
std::filesystem::path ResolveProfile(const std::string& name_or_path,
                                     const std::filesystem::path& profiles_dir);

/// The profile as YAML text that ParseLinkProfile reads back to an equal profile (for the
/// run directory's resolved scenario and for link_command payloads).
std::string LinkProfileToYaml(const LinkProfile& profile);

/// The checks of a medium profile that need the scenario's vehicles: every TDMA slot owner is
/// one of `vehicle_ids` (a vehicle may own no slot: it never sends). Empty: the profile fits.
std::vector<ProfileIssue> CheckMediumVehicles(const LinkProfile& profile,
                                              const std::vector<int>& vehicle_ids);

/// Enum names as written in profile files.
std::string_view JitterModelName(JitterModel model);
std::string_view RandomLossModelName(RandomLossModel model);
std::string_view ModulationName(Modulation modulation);

}  // namespace auvsim::channel
