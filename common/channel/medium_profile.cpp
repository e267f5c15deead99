// The `medium:` and `mac:` blocks of a link profile: strict parsing, the checks that tie them to
// the modem (airtime) and to the scenario's vehicles (slot owners), and their YAML text.

#include "common/channel/link_profile.hpp"
#include "common/channel/profile_reader.hpp"

namespace auvsim::channel {
namespace {

using namespace detail;  // NOLINT(google-build-using-namespace): the shared reader

constexpr std::array<std::pair<std::string_view, MediumMode>, 2> kModeNames = {{
    {"physics", MediumMode::kPhysics},
    {"protocol", MediumMode::kProtocol},
}};
constexpr std::array<std::pair<std::string_view, TransmitPolicy>, 2> kPolicyNames = {{
    {"abort", TransmitPolicy::kAbort},
    {"wait", TransmitPolicy::kWait},
}};
constexpr std::array<std::pair<std::string_view, MacType>, 4> kMacNames = {{
    {"tdma", MacType::kTdma},
    {"aloha", MacType::kAloha},
    {"slotted_aloha", MacType::kSlottedAloha},
    {"csma", MacType::kCsma},
}};

void ParseMedium(Reader& r, const YAML::Node& node, const std::string& path, MediumSpec& md) {
  const auto m = r.Map(node, path);
  if (!m) return;
  md.present = true;
  r.AllowOnly(*m, path,
              {"mode", "preamble_ms", "header_bytes", "transmit_delay_ms",
               "transmit_during_reception", "detection_threshold_db", "sinr_threshold_db",
               "noise_offset_db", "communication_range_m", "interference_range_m"});
  if (r.Require(*m, "mode", path, "")) r.Enum(*m, "mode", path, md.mode, kModeNames, "mode");
  double x = 0.0;
  if (r.Number(*m, "preamble_ms", path, x, Bound::kNonNegative)) md.preamble_s = x / 1000.0;
  int bytes = 0;
  if (r.Integer(*m, "header_bytes", path, bytes, 0)) md.header_bits = 8 * std::min(bytes, 1 << 20);
  if (r.Number(*m, "transmit_delay_ms", path, x, Bound::kNonNegative)) {
    md.transmit_delay_s = x / 1000.0;
  }
  r.Enum(*m, "transmit_during_reception", path, md.transmit_during_reception, kPolicyNames,
         "policy");
  const std::string physics_only = "mode 'protocol' (ranges decide, not levels)";
  const std::string protocol_only = "mode 'physics' (levels decide, not ranges)";
  if (md.mode == MediumMode::kPhysics) {
    r.NotApplicable(*m, path, {"communication_range_m", "interference_range_m"}, protocol_only);
    r.Number(*m, "detection_threshold_db", path, md.detection_threshold_db, Bound::kNonNegative);
    r.Number(*m, "sinr_threshold_db", path, md.sinr_threshold_db, Bound::kNonNegative);
    if (r.Number(*m, "noise_offset_db", path, md.noise_offset_db) &&
        std::abs(md.noise_offset_db) > kMaxNoiseOffsetDb) {
      r.Add(m->Find("noise_offset_db")->value, Join(path, "noise_offset_db"),
            "must be within [-" + FormatDouble(kMaxNoiseOffsetDb) + ", " +
                FormatDouble(kMaxNoiseOffsetDb) + "] dB");
    }
    return;
  }
  r.NotApplicable(*m, path, {"detection_threshold_db", "sinr_threshold_db", "noise_offset_db"},
                  physics_only);
  const std::string needed = " required by mode 'protocol'";
  if (r.Require(*m, "communication_range_m", path, needed)) {
    r.Number(*m, "communication_range_m", path, md.communication_range_m, Bound::kPositive);
  }
  md.interference_range_m = md.communication_range_m;
  if (r.Number(*m, "interference_range_m", path, md.interference_range_m, Bound::kPositive) &&
      md.interference_range_m < md.communication_range_m) {
    r.Add(m->Find("interference_range_m")->value, Join(path, "interference_range_m"),
          "must be >= communication_range_m (" + FormatDouble(md.communication_range_m) + ")");
  }
}

void ParseSlots(Reader& r, const YAML::Node& node, const std::string& path,
                std::vector<TdmaSlot>& slots) {
  if (!node.IsSequence() || node.size() == 0) {
    r.Add(node, path,
          "expected a list of {owner, length_s[, start_s]} slots, got " + Describe(node));
    return;
  }
  double end = 0.0;  // end of the previous slot in the cycle
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string p = Index(path, i);
    const auto m = r.Map(node[i], p);
    if (!m) continue;
    r.AllowOnly(*m, p, {"owner", "start_s", "length_s"});
    TdmaSlot slot;
    slot.line = LineOf(node[i]);
    const bool ok_o = r.Require(*m, "owner", p, "") && r.Integer(*m, "owner", p, slot.owner, 1);
    const bool ok_l = r.Require(*m, "length_s", p, "") &&
                      r.Number(*m, "length_s", p, slot.length_s, Bound::kPositive);
    double start = end;
    if (r.Number(*m, "start_s", p, start, Bound::kNonNegative)) {
      slot.start_s = start;
      if (start < end) {
        r.Add(m->Find("start_s")->value, Join(p, "start_s"),
              "slot overlaps the previous one (starts at " + FormatDouble(start) +
                  " s, the previous ends at " + FormatDouble(end) + " s)");
      }
    }
    if (!ok_o || !ok_l) continue;
    end = start + slot.length_s;
    slots.push_back(slot);
  }
}

void ParseMac(Reader& r, const YAML::Node& node, const std::string& path, MacSpec& mac) {
  const auto m = r.Map(node, path);
  if (!m) return;
  mac.file = r.file();
  r.AllowOnly(*m, path,
              {"type", "slots", "cycle_s", "slot_s", "guard_range_m", "probability", "mean_gap_s",
               "sense_threshold_db", "backoff_max_s"});
  if (!r.Require(*m, "type", path, "")) return;
  if (!r.Enum(*m, "type", path, mac.type, kMacNames, "MAC")) return;
  const std::string model = "MAC '" + std::string(NameOf(kMacNames, mac.type)) + "'";
  r.Number(*m, "slot_s", path, mac.slot_s, Bound::kPositive);
  r.Number(*m, "guard_range_m", path, mac.guard_range_m, Bound::kNonNegative);
  switch (mac.type) {
    case MacType::kTdma:
      r.NotApplicable(*m, path,
                      {"probability", "mean_gap_s", "sense_threshold_db", "backoff_max_s"}, model);
      if (const Field* f = m->Find("slots"))
        ParseSlots(r, f->value, Join(path, "slots"), mac.slots);
      r.Number(*m, "cycle_s", path, mac.cycle_s, Bound::kPositive);
      break;
    case MacType::kSlottedAloha:
      r.NotApplicable(*m, path,
                      {"slots", "cycle_s", "mean_gap_s", "sense_threshold_db", "backoff_max_s"},
                      model);
      if (r.Number(*m, "probability", path, mac.probability, Bound::kUnitClosed) &&
          mac.probability <= 0.0) {
        r.Add(m->Find("probability")->value, Join(path, "probability"), "must be > 0");
      }
      break;
    case MacType::kAloha:
      r.NotApplicable(*m, path,
                      {"slots", "cycle_s", "slot_s", "guard_range_m", "probability",
                       "sense_threshold_db", "backoff_max_s"},
                      model);
      r.Number(*m, "mean_gap_s", path, mac.mean_gap_s, Bound::kNonNegative);
      break;
    case MacType::kCsma:
      r.NotApplicable(*m, path, {"slots", "cycle_s", "slot_s", "guard_range_m", "probability"},
                      model);
      r.Number(*m, "mean_gap_s", path, mac.mean_gap_s, Bound::kNonNegative);
      r.Number(*m, "sense_threshold_db", path, mac.sense_threshold_db, Bound::kNonNegative);
      r.Number(*m, "backoff_max_s", path, mac.backoff_max_s, Bound::kPositive);
      break;
  }
}

/// Slots shorter than the airtime, and a cycle that ends before the last slot.
void CheckSlots(Reader& r, const MapView& root, const std::string& path, const LinkProfile& p) {
  const double airtime = MediumAirtimeS(p);
  const std::string mac_path = Join(path, "mac");
  const Field* mf = root.Find("mac");
  for (std::size_t i = 0; i < p.mac.slots.size(); ++i) {
    const TdmaSlot& s = p.mac.slots[i];
    if (s.length_s < airtime) {
      r.Add(s.line, Index(Join(mac_path, "slots"), i) + ".length_s",
            "slot of " + FormatDouble(s.length_s) + " s is shorter than the airtime (" +
                FormatDouble(airtime) + " s): its owner could never send");
    }
  }
  if (p.mac.type != MacType::kTdma && p.mac.type != MacType::kSlottedAloha) return;
  if (p.mac.slot_s > 0.0 && p.mac.slot_s < airtime && mf != nullptr) {
    r.Add(mf->value["slot_s"], Join(mac_path, "slot_s"),
          "slot_s " + FormatDouble(p.mac.slot_s) + " s is shorter than the airtime (" +
              FormatDouble(airtime) + " s)");
  }
  if (!p.mac.slots.empty() && p.mac.cycle_s > 0.0 && mf != nullptr) {
    const TdmaSlot& last = p.mac.slots.back();
    double end = 0.0;
    for (const TdmaSlot& s : p.mac.slots) end = s.start_s.value_or(end) + s.length_s;
    if (p.mac.cycle_s < end) {
      r.Add(last.line, Join(mac_path, "cycle_s"),
            "cycle_s " + FormatDouble(p.mac.cycle_s) + " s ends before the last slot (" +
                FormatDouble(end) + " s)");
    }
  }
}

}  // namespace

void detail::ParseMediumBlocks(Reader& r, const MapView& root, const std::string& path,
                               LinkProfile& p) {
  const Field* md = root.Find("medium");
  const Field* mac = root.Find("mac");
  if (md == nullptr && mac == nullptr) return;
  if (md == nullptr) {
    r.Add(mac->key_node, Join(path, "mac"), "a MAC needs a medium block (the shared channel)");
    return;
  }
  ParseMedium(r, md->value, Join(path, "medium"), p.medium);
  if (mac == nullptr) {
    r.Add(md->key_node, Join(path, "medium"), "the shared medium needs a mac block (type: ...)");
  } else {
    ParseMac(r, mac->value, Join(path, "mac"), p.mac);
  }
  if (!p.modem.present) {
    r.Add(md->key_node, Join(path, "medium"),
          "the shared medium needs a modem block (bit_rate_bps, packet_bytes)");
    return;
  }
  if (p.modem.queue_limit > 0) {
    r.Add(root.Find("modem")->value, Join(path, "modem.queue_limit"),
          "does not apply to the shared medium (a MAC sends the newest sample, never a queue)");
  }
  if (p.medium.mode == MediumMode::kPhysics && !p.physics_enabled) {
    r.Add(md->key_node, Join(path, "medium"),
          "mode 'physics' needs a physics block (source level, frequency, band, modulation)");
  }
  if (mac != nullptr) CheckSlots(r, root, path, p);
}

void detail::EmitMediumBlocks(ProfileWriter& w, const LinkProfile& p) {
  if (!p.medium.present) return;
  const MediumSpec& m = p.medium;
  w.Begin("medium");
  w.Name("mode", MediumModeName(m.mode));
  w.Ms("preamble_ms", m.preamble_s);
  w.Int("header_bytes", m.header_bits / 8);
  w.Ms("transmit_delay_ms", m.transmit_delay_s);
  w.Name("transmit_during_reception", TransmitPolicyName(m.transmit_during_reception));
  if (m.mode == MediumMode::kPhysics) {
    w.Num("detection_threshold_db", m.detection_threshold_db);
    w.Num("sinr_threshold_db", m.sinr_threshold_db);
    w.Num("noise_offset_db", m.noise_offset_db);
  } else {
    w.Num("communication_range_m", m.communication_range_m);
    w.Num("interference_range_m", m.interference_range_m);
  }
  w.End();
  const MacSpec& c = p.mac;
  w.Begin("mac");
  w.Name("type", MacTypeName(c.type));
  if (c.slot_s > 0.0) w.Num("slot_s", c.slot_s);
  if (c.guard_range_m > 0.0) w.Num("guard_range_m", c.guard_range_m);
  switch (c.type) {
    case MacType::kTdma:
      if (c.cycle_s > 0.0) w.Num("cycle_s", c.cycle_s);
      if (c.slots.empty()) break;
      w.out << YAML::Key << "slots" << YAML::Value << YAML::BeginSeq;
      for (const TdmaSlot& s : c.slots) {
        w.out << YAML::Flow << YAML::BeginMap;
        w.Int("owner", s.owner);
        w.Num("length_s", s.length_s);
        if (s.start_s) w.Num("start_s", *s.start_s);
        w.End();
      }
      w.out << YAML::EndSeq;
      break;
    case MacType::kSlottedAloha:
      w.Num("probability", c.probability);
      break;
    case MacType::kAloha:
      w.Num("mean_gap_s", c.mean_gap_s);
      break;
    case MacType::kCsma:
      w.Num("mean_gap_s", c.mean_gap_s);
      w.Num("sense_threshold_db", c.sense_threshold_db);
      w.Num("backoff_max_s", c.backoff_max_s);
      break;
  }
  w.End();
}

double MediumAirtimeS(const LinkProfile& p) {
  if (!p.modem.present) return 0.0;
  return p.medium.preamble_s +
         static_cast<double>(p.modem.packet_bits + p.medium.header_bits) / p.modem.bit_rate_bps +
         p.medium.transmit_delay_s;
}

std::vector<ProfileIssue> CheckMediumVehicles(const LinkProfile& p,
                                              const std::vector<int>& vehicle_ids) {
  std::vector<ProfileIssue> out;
  if (!p.medium.present || p.mac.type != MacType::kTdma) return out;
  for (std::size_t i = 0; i < p.mac.slots.size(); ++i) {
    const TdmaSlot& s = p.mac.slots[i];
    if (std::find(vehicle_ids.begin(), vehicle_ids.end(), s.owner) != vehicle_ids.end()) continue;
    out.push_back(ProfileIssue{
        p.mac.file, "mac.slots[" + std::to_string(i) + "].owner", s.line,
        "slot owner " + std::to_string(s.owner) + " is not a vehicle of the scenario"});
  }
  return out;
}

std::string_view MediumModeName(MediumMode mode) { return NameOf(kModeNames, mode); }
std::string_view TransmitPolicyName(TransmitPolicy policy) { return NameOf(kPolicyNames, policy); }
std::string_view MacTypeName(MacType type) { return NameOf(kMacNames, type); }

}  // namespace auvsim::channel
