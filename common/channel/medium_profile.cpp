// The `medium:` and `mac:` blocks of a link profile: strict parsing, the checks that tie them to
// the modem (airtime) and to the scenario's vehicles (slot owners), and their YAML text.

#include <tuple>

#include "common/channel/encoding.hpp"
#include "common/channel/link_profile.hpp"
#include "common/channel/profile_reader.hpp"

namespace auvsim::channel {
namespace {

using namespace detail;  // NOLINT(google-build-using-namespace): the profile vocabulary
using MM = MediumMode;
using MT = MacType;

const NameTable<MediumMode> kModeNames = {{"physics", MM::kPhysics}, {"protocol", MM::kProtocol}};
const NameTable<TransmitPolicy> kPolicyNames = {{"abort", TransmitPolicy::kAbort},
                                                {"wait", TransmitPolicy::kWait}};
const NameTable<MacType> kMacNames = {{"tdma", MT::kTdma},
                                      {"aloha", MT::kAloha},
                                      {"slotted_aloha", MT::kSlottedAloha},
                                      {"csma", MT::kCsma}};

const NameTable<Transmitters> kTransmitterNames = {{"all", Transmitters::kAll},
                                                   {"listened", Transmitters::kListened}};
const NameTable<TdmaSchedule> kScheduleNames = {{"vehicle_order", TdmaSchedule::kVehicleOrder},
                                                {"formation", TdmaSchedule::kFormation}};

const Check<double> kNoiseOffset = [](const double& v) -> std::optional<std::string> {
  if (std::abs(v) <= kMaxNoiseOffsetDb) return std::nullopt;
  return "must be within [-" + Num(kMaxNoiseOffsetDb) + ", " + Num(kMaxNoiseOffsetDb) +
         "] dB, got " + Num(v);
};

// The fields of the two blocks (see link_profile.cpp): a new field is one row.

const Variant<MediumSpec, MediumMode> kMode{"mode", &MediumSpec::mode, kModeNames, "mode"};
const Rows<MediumSpec> kMediumRows = {
    Millis("preamble_ms", &MediumSpec::preamble_s, kNonNegative),
    Integer("header_bytes", &MediumSpec::header_bits, IntRange(0, 1 << 20), 8),
    Millis("transmit_delay_ms", &MediumSpec::transmit_delay_s, kNonNegative),
    Choice("transmit_during_reception", &MediumSpec::transmit_during_reception, kPolicyNames),
    Number("detection_threshold_db", &MediumSpec::detection_threshold_db, kNonNegative)
        .For(Of(MM::kPhysics)),
    Number("sinr_threshold_db", &MediumSpec::sinr_threshold_db, kNonNegative).For(Of(MM::kPhysics)),
    Number("noise_offset_db", &MediumSpec::noise_offset_db, kNoiseOffset).For(Of(MM::kPhysics)),
    Number("communication_range_m", &MediumSpec::communication_range_m, kPositive)
        .For(Of(MM::kProtocol))
        .Needed(),
    Number("interference_range_m", &MediumSpec::interference_range_m, kPositive)
        .For(Of(MM::kProtocol)),
};

const Variant<MacSpec, MacType> kMacType{"type", &MacSpec::type, kMacNames, "MAC"};
const unsigned kSlotted = Of(MT::kTdma, MT::kSlottedAloha);
const Rows<MacSpec> kMacRows = {
    Number("slot_s", &MacSpec::slot_s, kPositive).For(kSlotted).SkipZero(),
    Number("guard_range_m", &MacSpec::guard_range_m, kNonNegative).For(kSlotted).SkipZero(),
    Number("cycle_s", &MacSpec::cycle_s, kPositive).For(Of(MT::kTdma)).SkipZero(),
    Number("probability", &MacSpec::probability, yaml::kUnitPositive).For(Of(MT::kSlottedAloha)),
    Number("mean_gap_s", &MacSpec::mean_gap_s, kNonNegative).For(Of(MT::kAloha, MT::kCsma)),
    Number("sense_threshold_db", &MacSpec::sense_threshold_db, kNonNegative).For(Of(MT::kCsma)),
    Number("backoff_max_s", &MacSpec::backoff_max_s, kPositive).For(Of(MT::kCsma)),
    Choice("transmitters", &MacSpec::transmitters, kTransmitterNames),
    Choice("schedule", &MacSpec::schedule, kScheduleNames).For(Of(MT::kTdma)),
    Number("guard_margin_m", &MacSpec::guard_margin_m, kNonNegative).For(Of(MT::kTdma)),
    Number("max_guard_s", &MacSpec::max_guard_s, kPositive).For(Of(MT::kTdma)),
};

const Rows<EncodingSpec> kEncodingRows = {
    Integer("id_max", &EncodingSpec::id_max, IntRange(1, 65535)),
    Millis("time_resolution_ms", &EncodingSpec::time_resolution_s, kPositive),
    Number("time_max_s", &EncodingSpec::time_max_s, kPositive),
    Number("north_min_m", &EncodingSpec::north_min_m),
    Number("north_max_m", &EncodingSpec::north_max_m),
    Number("east_min_m", &EncodingSpec::east_min_m),
    Number("east_max_m", &EncodingSpec::east_max_m),
    Number("down_min_m", &EncodingSpec::down_min_m),
    Number("down_max_m", &EncodingSpec::down_max_m),
    Number("position_resolution_m", &EncodingSpec::position_resolution_m, kPositive),
};

const Rows<TdmaSlot> kSlotRows = {
    Integer("owner", &TdmaSlot::owner, IntRange(1)).Needed(),
    Number("length_s", &TdmaSlot::length_s, kPositive).Needed(),
};

void ReadMedium(MapView& root, MediumSpec& md) {
  auto m = Block(root, "medium", KeysOf(kMediumRows, {"mode"}));
  if (!m) return;
  md.present = true;
  const auto got = ReadVariant(*m, kMode, kMediumRows, md);
  if (got && md.mode == MM::kProtocol) {
    if (!(*got)("interference_range_m")) {
      md.interference_range_m = md.communication_range_m;
    } else if (md.interference_range_m < md.communication_range_m) {
      m->ctx().AddAt(m->Path("interference_range_m"), "must be >= communication_range_m (" +
                                                          Num(md.communication_range_m) +
                                                          "), got " + Num(md.interference_range_m));
    }
  }
  m->Finish();
}

void ReadSlots(MapView& mac, std::vector<TdmaSlot>& slots) {
  const auto node =
      yaml::ListField(mac, "slots", "{owner, length_s[, start_s]} slots", false, true);
  if (!node) return;
  Ctx& ctx = mac.ctx();
  const std::string path = mac.Path("slots");
  double end = 0.0;  // end of the previous slot in the cycle
  for (std::size_t i = 0; i < node->size(); ++i) {
    const std::string p = yaml::Index(path, i);
    MapView m(ctx, (*node)[i], p, KeysOf(kSlotRows, {"start_s"}));
    if (!m.valid()) continue;
    TdmaSlot slot;
    slot.line = yaml::LineOf((*node)[i].Mark());
    const Got got = ReadRows(m, kSlotRows, slot);
    double start = end;
    if (yaml::Field<double>(m, "start_s", &start, false, kNonNegative)) {
      slot.start_s = start;
      if (start < end) {
        ctx.AddAt(m.Path("start_s"), "slot overlaps the previous one (starts at " + Num(start) +
                                         " s, the previous ends at " + Num(end) + " s)");
      }
    }
    m.Finish();
    if (!got("owner") || !got("length_s")) continue;
    end = start + slot.length_s;
    slots.push_back(slot);
  }
}

void ReadMac(MapView& root, MacSpec& mac) {
  auto m = Block(root, "mac", KeysOf(kMacRows, {"type", "slots"}));
  if (!m) return;
  mac.file = m->ctx().file;
  mac.line = yaml::LineOf(m->mark());
  if (ReadVariant(*m, kMacType, kMacRows, mac)) {
    if (mac.type == MT::kTdma) {
      ReadSlots(*m, mac.slots);
    } else {
      m->NotApplicable({"slots"}, kMacType.What(mac));
    }
  } else {
    m->Ignore({"slots"});
  }
  m->Finish();
}

/// Slots shorter than the airtime, and a cycle that ends before the last slot.
void CheckSlots(const Ctx& ctx, const std::string& mac_path, const MacSpec& mac, double airtime) {
  for (std::size_t i = 0; i < mac.slots.size(); ++i) {
    const TdmaSlot& s = mac.slots[i];
    if (s.length_s < airtime) {
      ctx.AddAt(yaml::Index(mac_path + ".slots", i) + ".length_s",
                "slot of " + Num(s.length_s) + " s is shorter than the airtime (" + Num(airtime) +
                    " s): its owner could never send");
    }
  }
  if (mac.type != MT::kTdma && mac.type != MT::kSlottedAloha) return;
  if (mac.slot_s > 0.0 && mac.slot_s < airtime) {
    ctx.AddAt(mac_path + ".slot_s", "slot_s " + Num(mac.slot_s) +
                                        " s is shorter than the airtime (" + Num(airtime) + " s)");
  }
  if (!mac.slots.empty() && mac.cycle_s > 0.0) {
    double end = 0.0;
    for (const TdmaSlot& s : mac.slots) end = s.start_s.value_or(end) + s.length_s;
    if (mac.cycle_s < end) {
      ctx.AddAt(mac_path + ".cycle_s", "cycle_s " + Num(mac.cycle_s) +
                                           " s ends before the last slot (" + Num(end) + " s)");
    }
  }
}

/// The `encoding:` block: bounds that are a box, and a payload that the modem can carry (the
/// payload then replaces packet_bytes; a packet_bytes written beside it must agree).
void ReadEncoding(MapView& root, LinkProfile& p) {
  auto m = Block(root, "encoding", KeysOf(kEncodingRows));
  if (!m) return;
  EncodingSpec& e = p.encoding;
  e.present = true;
  e.line = yaml::LineOf(m->mark());
  const Got got = ReadRows(*m, kEncodingRows, e);
  m->Finish();
  Ctx& ctx = root.ctx();
  bool box = true;
  for (const auto& [axis, lo, hi] : {std::tuple{"north", e.north_min_m, e.north_max_m},
                                     std::tuple{"east", e.east_min_m, e.east_max_m},
                                     std::tuple{"down", e.down_min_m, e.down_max_m}}) {
    if (lo < hi) continue;
    box = false;
    ctx.AddAt(
        m->Path(std::string(axis) + "_max_m"),
        std::string(axis) + "_max_m " + Num(hi) + " must exceed " + axis + "_min_m " + Num(lo));
  }
  if (!box || !(e.position_resolution_m > 0.0) || !(e.time_resolution_s > 0.0)) return;
  const int bytes = EncodedBits(e).bytes();
  if (p.modem.max_payload_bits > 0 && bytes * 8 > p.modem.max_payload_bits) {
    ctx.AddAt(m->path(), "the encoded position takes " + std::to_string(bytes) +
                             " bytes, over the modem's max_payload_bytes (" +
                             std::to_string(p.modem.max_payload_bits / 8) + ")");
  }
  if (ctx.marks.count(root.Path("modem.packet_bytes")) != 0 && p.modem.packet_bits != bytes * 8) {
    ctx.AddAt(root.Path("modem.packet_bytes"),
              "packet_bytes " + std::to_string(p.modem.packet_bits / 8) +
                  " disagrees with the encoding's payload (" + std::to_string(bytes) +
                  " bytes); leave it out: the encoding gives the payload");
  }
  p.modem.packet_bits = bytes * 8;
  (void)got;
}

}  // namespace

void detail::ReadMediumBlocks(MapView& root, LinkProfile& p) {
  const bool has_medium = root.Has("medium");
  const bool has_mac = root.Has("mac");
  Ctx& ctx = root.ctx();
  if (!has_medium && root.Has("encoding")) {
    root.Get("encoding");
    ctx.AddAt(root.Path("encoding"), "an encoding needs a medium block (the shared channel)");
  }
  if (!has_medium && !has_mac) return;
  if (!has_medium) {
    root.Get("mac");
    ctx.AddAt(root.Path("mac"), "a MAC needs a medium block (the shared channel)");
    return;
  }
  ReadMedium(root, p.medium);
  if (has_mac) {
    ReadMac(root, p.mac);
  } else {
    ctx.AddAt(root.Path("medium"), "the shared medium needs a mac block (type: ...)");
  }
  if (!p.modem.present) {
    ctx.AddAt(root.Path("medium"),
              "the shared medium needs a modem block (bit_rate_bps, packet_bytes)");
    return;
  }
  ReadEncoding(root, p);
  if (p.modem.queue_limit > 0) {
    ctx.AddAt(root.Path("modem.queue_limit"),
              "does not apply to the shared medium (a MAC sends the newest sample, never a queue)");
  }
  if (p.medium.mode == MM::kPhysics && !p.physics_enabled) {
    ctx.AddAt(root.Path("medium"),
              "mode 'physics' needs a physics block (source level, frequency, band, modulation)");
  }
  if (has_mac) CheckSlots(ctx, root.Path("mac"), p.mac, MediumAirtimeS(p));
}

void detail::WriteMediumBlocks(YAML::Emitter& out, const LinkProfile& p) {
  if (!p.medium.present) return;
  WriteVariantBlock(out, "medium", kMode, kMediumRows, p.medium);
  const MacSpec& c = p.mac;
  out << YAML::Key << "mac" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "type" << YAML::Value << NameOf(kMacNames, c.type);
  WriteRows(out, kMacRows, c, static_cast<unsigned>(c.type));
  if (c.type == MT::kTdma && !c.slots.empty()) {
    out << YAML::Key << "slots" << YAML::Value << YAML::BeginSeq;
    for (const TdmaSlot& s : c.slots) {
      out << YAML::Flow << YAML::BeginMap;
      WriteRows(out, kSlotRows, s);
      if (s.start_s) yaml::EmitKeyNum(out, "start_s", *s.start_s);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
  if (p.encoding.present) WriteBlock(out, "encoding", kEncodingRows, p.encoding);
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
        p.mac.file, "mac.slots[" + std::to_string(i) + "].owner", s.line, 0,
        "slot owner " + std::to_string(s.owner) + " is not a vehicle of the scenario"});
  }
  return out;
}

std::string_view MediumModeName(MediumMode mode) { return NameOf(kModeNames, mode); }
std::string_view TransmitPolicyName(TransmitPolicy policy) { return NameOf(kPolicyNames, policy); }
std::string_view MacTypeName(MacType type) { return NameOf(kMacNames, type); }
std::string_view TransmittersName(Transmitters t) { return NameOf(kTransmitterNames, t); }
std::string_view TdmaScheduleName(TdmaSchedule s) { return NameOf(kScheduleNames, s); }

}  // namespace auvsim::channel
