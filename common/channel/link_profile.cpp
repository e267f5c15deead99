#include "common/channel/link_profile.hpp"

#include "common/channel/profile_reader.hpp"

namespace auvsim::channel {
namespace {

using namespace detail;  // NOLINT(google-build-using-namespace): the profile vocabulary
using JM = JitterModel;
using LM = RandomLossModel;

const NameTable<JitterModel> kJitterNames = {{"none", JM::kNone},
                                             {"uniform", JM::kUniform},
                                             {"normal", JM::kNormal},
                                             {"pareto", JM::kPareto}};
const NameTable<RandomLossModel> kLossNames = {
    {"none", LM::kNone}, {"bernoulli", LM::kBernoulli}, {"gilbert_elliott", LM::kGilbertElliott}};
const NameTable<Modulation> kModulationNames = {
    {"bpsk", Modulation::kBpsk}, {"qpsk", Modulation::kQpsk}, {"bfsk", Modulation::kBfsk}};

// The fields of a profile, block by block: key, member, bound, unit and the variants that read
// (and require) them. A new field is one row here (and its struct member).

const Check<std::string> kNotEmpty = [](const std::string& v) -> std::optional<std::string> {
  if (!v.empty()) return std::nullopt;
  return "must not be empty";
};

const Rows<LinkProfile> kRootRows = {
    Text("name", &LinkProfile::name, kNotEmpty),
    Text("description", &LinkProfile::description).SkipZero(),
    Millis("latency_ms", &LinkProfile::latency_s, kNonNegative),
    Flag("propagation", &LinkProfile::propagation),
    Number("sound_speed_mps", &LinkProfile::sound_speed_mps, kPositive),
    Flag("reorder", &LinkProfile::reorder),
    Number("corrupt_probability", &LinkProfile::corrupt_probability, kUnitClosed),
};
/// The root's blocks (read by their own functions below).
const std::vector<std::string> kRootBlocks = {"jitter",    "modem",     "loss",    "range_loss",
                                              "blackouts", "duplicate", "physics", "medium",
                                              "mac",       "encoding"};

const Variant<JitterSpec, JitterModel> kJitterModel{"model", &JitterSpec::model, kJitterNames,
                                                    "jitter model"};
const Rows<JitterSpec> kJitterRows = {
    Millis("min_ms", &JitterSpec::min_s, kNonNegative).For(Of(JM::kUniform)).Needed(),
    Millis("max_ms", &JitterSpec::max_s, kNonNegative).For(Of(JM::kUniform)).Needed(),
    Millis("mean_ms", &JitterSpec::mean_s, kNonNegative).For(Of(JM::kNormal)).Needed(),
    Millis("sd_ms", &JitterSpec::sd_s, kNonNegative).For(Of(JM::kNormal)).Needed(),
    Millis("scale_ms", &JitterSpec::scale_s, kPositive).For(Of(JM::kPareto)).Needed(),
    Number("shape", &JitterSpec::shape, kPositive).For(Of(JM::kPareto)).Needed(),
    Number("correlation", &JitterSpec::correlation, kUnitOpen)
        .For(Of(JM::kUniform, JM::kNormal, JM::kPareto)),
};

const Variant<RandomLossSpec, RandomLossModel> kLossModel{"model", &RandomLossSpec::model,
                                                          kLossNames, "loss model"};
const unsigned kGe = Of(LM::kGilbertElliott);
const Rows<RandomLossSpec> kLossRows = {
    Number("probability", &RandomLossSpec::probability, kUnitClosed)
        .For(Of(LM::kBernoulli))
        .Needed(),
    Number("p_good_to_bad", &RandomLossSpec::p_good_to_bad, kUnitClosed).For(kGe).Needed(),
    Number("r_bad_to_good", &RandomLossSpec::r_bad_to_good, kUnitClosed).For(kGe).Needed(),
    Number("loss_good", &RandomLossSpec::loss_good, kUnitClosed).For(kGe),
    Number("loss_bad", &RandomLossSpec::loss_bad, kUnitClosed).For(kGe),
};

const Rows<ModemSpec> kModemRows = {
    Number("bit_rate_bps", &ModemSpec::bit_rate_bps, kPositive).Needed(),
    Integer("packet_bytes", &ModemSpec::packet_bits, IntRange(1, 1 << 24), 8),
    Flag("half_duplex", &ModemSpec::half_duplex),
    Integer("queue_limit", &ModemSpec::queue_limit, IntRange(0)),
    Integer("max_payload_bytes", &ModemSpec::max_payload_bits, IntRange(1, 1 << 24), 8).SkipZero(),
};

const Rows<PhysicsSpec> kPhysicsRows = {
    Number("source_level_db", &PhysicsSpec::source_level_db).Needed(),
    Number("frequency_khz", &PhysicsSpec::frequency_khz, kPositive).Needed(),
    Number("bandwidth_khz", &PhysicsSpec::bandwidth_khz, kPositive).Needed(),
    Number("spreading_k", &PhysicsSpec::spreading_k, kPositive),
    Number("shipping", &PhysicsSpec::shipping, kUnitClosed),
    Number("wind_mps", &PhysicsSpec::wind_mps, kNonNegative),
    Choice("modulation", &PhysicsSpec::modulation, kModulationNames).Needed(),
};

const Rows<LinkProfile> kDuplicateRows = {
    Number("probability", &LinkProfile::duplicate_probability, kUnitClosed).Needed(),
    Millis("delay_ms", &LinkProfile::duplicate_delay_s, kNonNegative),
};

const Rows<BlackoutWindow> kBlackoutRows = {
    Number("start_s", &BlackoutWindow::start_s).Needed(),
    Number("end_s", &BlackoutWindow::end_s).Needed(),
};

void ReadJitter(MapView& root, JitterSpec& j) {
  auto m = Block(root, "jitter", KeysOf(kJitterRows, {"model"}));
  if (!m) return;
  const auto got = ReadVariant(*m, kJitterModel, kJitterRows, j);
  if (got && (*got)("min_ms") && (*got)("max_ms") && j.min_s > j.max_s) {
    m->ctx().AddAt(m->Path("min_ms"), "min_ms (" + Num(j.min_s * 1000.0) +
                                          ") must not exceed max_ms (" + Num(j.max_s * 1000.0) +
                                          ")");
  }
  m->Finish();
}

void ReadLoss(MapView& root, RandomLossSpec& l) {
  auto m = Block(root, "loss", KeysOf(kLossRows, {"model"}));
  if (!m) return;
  const auto got = ReadVariant(*m, kLossModel, kLossRows, l);
  if (got && (*got)("p_good_to_bad") && (*got)("r_bad_to_good") &&
      l.p_good_to_bad + l.r_bad_to_good <= 0.0) {
    m->ctx().AddAt(m->Path("p_good_to_bad"),
                   "p_good_to_bad + r_bad_to_good must be > 0 (the chain needs a stationary "
                   "state)");
  }
  m->Finish();
}

void ReadModem(MapView& root, ModemSpec& modem) {
  auto m = Block(root, "modem", KeysOf(kModemRows));
  if (!m) return;
  modem.present = true;
  const Got got = ReadRows(*m, kModemRows, modem);
  if (got("queue_limit") && modem.queue_limit > 0 && !modem.half_duplex) {
    m->ctx().AddAt(m->Path("queue_limit"), "queue_limit applies only with half_duplex: true");
  }
  m->Finish();
}

void ReadPhysics(MapView& root, LinkProfile& p) {
  if (!root.Has("physics")) return;
  p.physics_enabled = true;
  auto m = Block(root, "physics", KeysOf(kPhysicsRows));
  if (!root.Has("modem")) {
    root.ctx().AddAt(root.Path("physics"),
                     "the physics model needs a modem block (bit_rate_bps, packet_bytes)");
  }
  if (!m) return;
  ReadRows(*m, kPhysicsRows, p.physics);
  m->Finish();
}

void ReadDuplicate(MapView& root, LinkProfile& p) {
  auto m = Block(root, "duplicate", KeysOf(kDuplicateRows));
  if (!m) return;
  ReadRows(*m, kDuplicateRows, p);
  m->Finish();
}

void ReadRangeLoss(MapView& root, std::vector<RangeLossPoint>& table) {
  const auto node = yaml::ListField(root, "range_loss", "[range_m, loss_probability] pairs");
  if (!node) return;
  Ctx& ctx = root.ctx();
  const std::string path = root.Path("range_loss");
  for (std::size_t i = 0; i < node->size(); ++i) {
    const YAML::Node e = (*node)[i];
    const std::string p = yaml::Index(path, i);
    if (!e.IsSequence() || e.size() != 2) {
      ctx.Add(e.Mark(), p, "expected a pair [range_m, loss_probability], got " + yaml::KindOf(e));
      continue;
    }
    RangeLossPoint pt;
    const bool ok_r = yaml::ReadChecked(ctx, e[0], p + "[0]", &pt.range_m, kNonNegative);
    const bool ok_p = yaml::ReadChecked(ctx, e[1], p + "[1]", &pt.loss_probability, kUnitClosed);
    if (!ok_r || !ok_p) continue;
    if (!table.empty() && pt.range_m <= table.back().range_m) {
      ctx.Add(e.Mark(), p,
              "ranges must increase strictly down the table (" + Num(pt.range_m) + " m after " +
                  Num(table.back().range_m) + " m)");
      continue;
    }
    table.push_back(pt);
  }
}

void ReadBlackouts(MapView& root, std::vector<BlackoutWindow>& windows) {
  const auto node = yaml::ListField(root, "blackouts", "{start_s, end_s} windows");
  if (!node) return;
  Ctx& ctx = root.ctx();
  const std::string path = root.Path("blackouts");
  for (std::size_t i = 0; i < node->size(); ++i) {
    const std::string p = yaml::Index(path, i);
    MapView m(ctx, (*node)[i], p, KeysOf(kBlackoutRows));
    if (!m.valid()) continue;
    BlackoutWindow w;
    const Got got = ReadRows(m, kBlackoutRows, w);
    m.Finish();
    if (!got("start_s") || !got("end_s")) continue;
    if (w.start_s >= w.end_s) {
      ctx.Add((*node)[i].Mark(), p,
              "start_s (" + Num(w.start_s) + ") must be before end_s (" + Num(w.end_s) + ")");
      continue;
    }
    windows.push_back(w);
  }
}

LinkProfile ReadRoot(Ctx& ctx, const YAML::Node& root, const std::string& path) {
  LinkProfile p;
  p.name = std::filesystem::path(ctx.file).stem().string();
  std::vector<std::string> keys = KeysOf(kRootRows);
  keys.insert(keys.end(), kRootBlocks.begin(), kRootBlocks.end());
  MapView m(ctx, root, path, keys);
  if (!m.valid()) return p;
  ReadRows(m, kRootRows, p);
  ReadJitter(m, p.jitter);
  ReadModem(m, p.modem);
  ReadLoss(m, p.loss);
  ReadRangeLoss(m, p.range_loss);
  ReadBlackouts(m, p.blackouts);
  ReadDuplicate(m, p);
  ReadPhysics(m, p);
  ReadMediumBlocks(m, p);
  m.Finish();
  return p;
}

/// Every issue of one profile, in file order (issues on one line keep the order they were
/// found in).
void ThrowIfAny(std::vector<ProfileIssue> issues) {
  if (issues.empty()) return;
  std::stable_sort(issues.begin(), issues.end(),
                   [](const ProfileIssue& a, const ProfileIssue& b) { return a.line < b.line; });
  throw ProfileError(std::move(issues));
}

}  // namespace

LinkProfile IdealProfile() {
  LinkProfile p;
  p.name = "ideal";
  p.description = "instantaneous, lossless, no propagation delay";
  p.propagation = false;
  return p;
}

double RangeLossProbability(const LinkProfile& profile, double range_m) {
  const auto& t = profile.range_loss;
  if (t.empty()) return 0.0;
  if (range_m <= t.front().range_m) return t.front().loss_probability;
  if (range_m >= t.back().range_m) return t.back().loss_probability;
  const auto hi =
      std::upper_bound(t.begin(), t.end(), range_m,
                       [](double r, const RangeLossPoint& pt) { return r < pt.range_m; });
  const auto lo = hi - 1;
  const double w = (range_m - lo->range_m) / (hi->range_m - lo->range_m);
  return lo->loss_probability + w * (hi->loss_probability - lo->loss_probability);
}

double PacketErrorRate(const LinkProfile& profile, double range_m) {
  if (!profile.physics_enabled || !profile.modem.present) return 0.0;
  return PacketErrorRate(profile.physics, profile.modem.bit_rate_bps, profile.modem.packet_bits,
                         range_m);
}

double RangeAtPer(const LinkProfile& profile, double per) {
  if (!profile.physics_enabled || !profile.modem.present) {
    throw std::invalid_argument("profile '" + profile.name +
                                "' has no physics model and modem: no PER range");
  }
  return RangeAtPer(profile.physics, profile.modem.bit_rate_bps, profile.modem.packet_bits, per);
}

LinkProfile ParseLinkProfileNode(const YAML::Node& node, const std::string& display_name,
                                 const std::string& key_prefix) {
  std::vector<ProfileIssue> issues;
  Ctx ctx{display_name, &issues, {}};
  LinkProfile p = ReadRoot(ctx, node, key_prefix);
  ThrowIfAny(std::move(issues));
  return p;
}

LinkProfile ParseLinkProfile(std::string_view text, const std::string& display_name) {
  std::vector<ProfileIssue> issues;
  Ctx ctx{display_name, &issues, {}};
  LinkProfile p;
  if (const auto root = yaml::LoadDocument(ctx, std::string(text))) p = ReadRoot(ctx, *root, "");
  ThrowIfAny(std::move(issues));
  return p;
}

LinkProfile LoadLinkProfile(const std::filesystem::path& path) {
  std::vector<ProfileIssue> issues;
  Ctx ctx{path.string(), &issues, {}};
  LinkProfile p;
  if (const auto root = yaml::LoadFile(ctx, path.string())) p = ReadRoot(ctx, *root, "");
  ThrowIfAny(std::move(issues));
  return p;
}

std::filesystem::path ResolveProfile(const std::string& name_or_path,
                                     const std::filesystem::path& profiles_dir) {
  const std::filesystem::path p(name_or_path);
  const bool has_dir =
      name_or_path.find('/') != std::string::npos || name_or_path.find('\\') != std::string::npos;
  const bool has_ext = p.extension() == ".yaml" || p.extension() == ".yml";
  if (has_dir || has_ext || name_or_path.empty()) return p;
  return profiles_dir / (name_or_path + ".yaml");
}

namespace {

/// range_loss as [range_m, loss_probability] pairs, blackouts as {start_s, end_s}.
void WriteLists(YAML::Emitter& out, const LinkProfile& p) {
  if (!p.range_loss.empty()) {
    out << YAML::Key << "range_loss" << YAML::Value << YAML::BeginSeq;
    for (const auto& pt : p.range_loss) {
      out << YAML::Flow << YAML::BeginSeq << Num(pt.range_m) << Num(pt.loss_probability)
          << YAML::EndSeq;
    }
    out << YAML::EndSeq;
  }
  if (!p.blackouts.empty()) {
    out << YAML::Key << "blackouts" << YAML::Value << YAML::BeginSeq;
    for (const auto& b : p.blackouts) {
      out << YAML::Flow << YAML::BeginMap;
      WriteRows(out, kBlackoutRows, b);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
}

}  // namespace

std::string LinkProfileToYaml(const LinkProfile& p) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  WriteRows(out, kRootRows, p);
  WriteVariantBlock(out, "jitter", kJitterModel, kJitterRows, p.jitter);
  WriteVariantBlock(out, "loss", kLossModel, kLossRows, p.loss);
  WriteLists(out, p);
  if (p.duplicate_probability > 0.0 || p.duplicate_delay_s > 0.0) {
    WriteBlock(out, "duplicate", kDuplicateRows, p);
  }
  if (p.modem.present && p.encoding.present) {  // the encoding gives the payload: no packet_bytes
    Rows<ModemSpec> rows;
    for (const auto& r : kModemRows) {
      if (r.key != "packet_bytes") rows.push_back(r);
    }
    WriteBlock(out, "modem", rows, p.modem);
  } else if (p.modem.present) {
    WriteBlock(out, "modem", kModemRows, p.modem);
  }
  if (p.physics_enabled) WriteBlock(out, "physics", kPhysicsRows, p.physics);
  WriteMediumBlocks(out, p);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string_view JitterModelName(JitterModel model) { return NameOf(kJitterNames, model); }
std::string_view RandomLossModelName(RandomLossModel model) { return NameOf(kLossNames, model); }
std::string_view ModulationName(Modulation modulation) {
  return NameOf(kModulationNames, modulation);
}

}  // namespace auvsim::channel
