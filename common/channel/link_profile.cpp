#include "common/channel/link_profile.hpp"

#include <fstream>
#include <sstream>

#include "common/channel/profile_reader.hpp"

namespace auvsim::channel {
namespace {

using namespace detail;  // NOLINT(google-build-using-namespace): the shared reader

constexpr std::array<std::pair<std::string_view, JitterModel>, 4> kJitterNames = {{
    {"none", JitterModel::kNone},
    {"uniform", JitterModel::kUniform},
    {"normal", JitterModel::kNormal},
    {"pareto", JitterModel::kPareto},
}};
constexpr std::array<std::pair<std::string_view, RandomLossModel>, 3> kLossNames = {{
    {"none", RandomLossModel::kNone},
    {"bernoulli", RandomLossModel::kBernoulli},
    {"gilbert_elliott", RandomLossModel::kGilbertElliott},
}};
constexpr std::array<std::pair<std::string_view, Modulation>, 3> kModulationNames = {{
    {"bpsk", Modulation::kBpsk},
    {"qpsk", Modulation::kQpsk},
    {"bfsk", Modulation::kBfsk},
}};

void ParseJitter(Reader& r, const YAML::Node& node, const std::string& path, JitterSpec& j) {
  const auto m = r.Map(node, path);
  if (!m) return;
  r.AllowOnly(
      *m, path,
      {"model", "min_ms", "max_ms", "mean_ms", "sd_ms", "scale_ms", "shape", "correlation"});
  if (!r.Require(*m, "model", path, "")) return;
  if (!r.Enum(*m, "model", path, j.model, kJitterNames, "jitter model")) return;
  const std::string model = "jitter model '" + std::string(NameOf(kJitterNames, j.model)) + "'";
  const std::string needed = " required by " + model;
  double x = 0.0;
  switch (j.model) {
    case JitterModel::kNone:
      r.NotApplicable(*m, path,
                      {"min_ms", "max_ms", "mean_ms", "sd_ms", "scale_ms", "shape", "correlation"},
                      model);
      break;
    case JitterModel::kUniform: {
      r.NotApplicable(*m, path, {"mean_ms", "sd_ms", "scale_ms", "shape"}, model);
      const bool has_min = r.Require(*m, "min_ms", path, needed) &&
                           r.Number(*m, "min_ms", path, x, Bound::kNonNegative);
      if (has_min) j.min_s = x / 1000.0;
      const bool has_max = r.Require(*m, "max_ms", path, needed) &&
                           r.Number(*m, "max_ms", path, x, Bound::kNonNegative);
      if (has_max) j.max_s = x / 1000.0;
      if (has_min && has_max && j.min_s > j.max_s) {
        r.Add(m->Find("min_ms")->value, Join(path, "min_ms"),
              "min_ms (" + FormatDouble(j.min_s * 1000.0) + ") must not exceed max_ms (" +
                  FormatDouble(j.max_s * 1000.0) + ")");
      }
      break;
    }
    case JitterModel::kNormal:
      r.NotApplicable(*m, path, {"min_ms", "max_ms", "scale_ms", "shape"}, model);
      if (r.Require(*m, "mean_ms", path, needed) &&
          r.Number(*m, "mean_ms", path, x, Bound::kNonNegative)) {
        j.mean_s = x / 1000.0;
      }
      if (r.Require(*m, "sd_ms", path, needed) &&
          r.Number(*m, "sd_ms", path, x, Bound::kNonNegative)) {
        j.sd_s = x / 1000.0;
      }
      break;
    case JitterModel::kPareto:
      r.NotApplicable(*m, path, {"min_ms", "max_ms", "mean_ms", "sd_ms"}, model);
      if (r.Require(*m, "scale_ms", path, needed) &&
          r.Number(*m, "scale_ms", path, x, Bound::kPositive)) {
        j.scale_s = x / 1000.0;
      }
      if (r.Require(*m, "shape", path, needed)) {
        r.Number(*m, "shape", path, j.shape, Bound::kPositive);
      }
      break;
  }
  if (j.model != JitterModel::kNone)
    r.Number(*m, "correlation", path, j.correlation, Bound::kUnitOpen);
}

void ParseLoss(Reader& r, const YAML::Node& node, const std::string& path, RandomLossSpec& l) {
  const auto m = r.Map(node, path);
  if (!m) return;
  r.AllowOnly(*m, path,
              {"model", "probability", "p_good_to_bad", "r_bad_to_good", "loss_good", "loss_bad"});
  if (!r.Require(*m, "model", path, "")) return;
  if (!r.Enum(*m, "model", path, l.model, kLossNames, "loss model")) return;
  const std::string model = "loss model '" + std::string(NameOf(kLossNames, l.model)) + "'";
  const std::string needed = " required by " + model;
  switch (l.model) {
    case RandomLossModel::kNone:
      r.NotApplicable(*m, path,
                      {"probability", "p_good_to_bad", "r_bad_to_good", "loss_good", "loss_bad"},
                      model);
      break;
    case RandomLossModel::kBernoulli:
      r.NotApplicable(*m, path, {"p_good_to_bad", "r_bad_to_good", "loss_good", "loss_bad"}, model);
      if (r.Require(*m, "probability", path, needed)) {
        r.Number(*m, "probability", path, l.probability, Bound::kUnitClosed);
      }
      break;
    case RandomLossModel::kGilbertElliott: {
      r.NotApplicable(*m, path, {"probability"}, model);
      const bool has_p = r.Require(*m, "p_good_to_bad", path, needed) &&
                         r.Number(*m, "p_good_to_bad", path, l.p_good_to_bad, Bound::kUnitClosed);
      const bool has_r = r.Require(*m, "r_bad_to_good", path, needed) &&
                         r.Number(*m, "r_bad_to_good", path, l.r_bad_to_good, Bound::kUnitClosed);
      r.Number(*m, "loss_good", path, l.loss_good, Bound::kUnitClosed);
      r.Number(*m, "loss_bad", path, l.loss_bad, Bound::kUnitClosed);
      if (has_p && has_r && l.p_good_to_bad + l.r_bad_to_good <= 0.0) {
        r.Add(m->Find("p_good_to_bad")->value, Join(path, "p_good_to_bad"),
              "p_good_to_bad + r_bad_to_good must be > 0 (the chain needs a stationary state)");
      }
      break;
    }
  }
}

void ParseModem(Reader& r, const YAML::Node& node, const std::string& path, ModemSpec& modem) {
  const auto m = r.Map(node, path);
  if (!m) return;
  modem.present = true;
  r.AllowOnly(*m, path, {"bit_rate_bps", "packet_bytes", "half_duplex", "queue_limit"});
  if (r.Require(*m, "bit_rate_bps", path, "")) {
    r.Number(*m, "bit_rate_bps", path, modem.bit_rate_bps, Bound::kPositive);
  }
  int bytes = modem.packet_bits / 8;
  if (r.Integer(*m, "packet_bytes", path, bytes, 1)) {
    if (bytes > (1 << 24)) {
      r.Add(m->Find("packet_bytes")->value, Join(path, "packet_bytes"),
            "must be <= 16777216, got " + std::to_string(bytes));
    } else {
      modem.packet_bits = 8 * bytes;
    }
  }
  r.Bool(*m, "half_duplex", path, modem.half_duplex);
  if (r.Integer(*m, "queue_limit", path, modem.queue_limit, 0) && modem.queue_limit > 0 &&
      !modem.half_duplex) {
    r.Add(m->Find("queue_limit")->value, Join(path, "queue_limit"),
          "queue_limit applies only with half_duplex: true");
  }
}

void ParsePhysics(Reader& r, const YAML::Node& node, const std::string& path, PhysicsSpec& phy) {
  const auto m = r.Map(node, path);
  if (!m) return;
  r.AllowOnly(*m, path,
              {"source_level_db", "frequency_khz", "bandwidth_khz", "spreading_k", "shipping",
               "wind_mps", "modulation"});
  if (r.Require(*m, "source_level_db", path, "")) {
    r.Number(*m, "source_level_db", path, phy.source_level_db);
  }
  if (r.Require(*m, "frequency_khz", path, "")) {
    r.Number(*m, "frequency_khz", path, phy.frequency_khz, Bound::kPositive);
  }
  if (r.Require(*m, "bandwidth_khz", path, "")) {
    r.Number(*m, "bandwidth_khz", path, phy.bandwidth_khz, Bound::kPositive);
  }
  r.Number(*m, "spreading_k", path, phy.spreading_k, Bound::kPositive);
  r.Number(*m, "shipping", path, phy.shipping, Bound::kUnitClosed);
  r.Number(*m, "wind_mps", path, phy.wind_mps, Bound::kNonNegative);
  if (r.Require(*m, "modulation", path, "")) {
    r.Enum(*m, "modulation", path, phy.modulation, kModulationNames, "modulation");
  }
}

void ParseRangeLoss(Reader& r, const YAML::Node& node, const std::string& path,
                    std::vector<RangeLossPoint>& table) {
  if (!node.IsSequence()) {
    r.Add(node, path,
          "expected a list of [range_m, loss_probability] pairs, got " + Describe(node));
    return;
  }
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node e = node[i];
    const std::string p = Index(path, i);
    if (!e.IsSequence() || e.size() != 2) {
      r.Add(e, p, "expected a pair [range_m, loss_probability], got " + Describe(e));
      continue;
    }
    RangeLossPoint pt;
    const bool ok_r = r.NumberAt(e[0], p + "[0]", pt.range_m, Bound::kNonNegative);
    const bool ok_p = r.NumberAt(e[1], p + "[1]", pt.loss_probability, Bound::kUnitClosed);
    if (!ok_r || !ok_p) continue;
    if (!table.empty() && pt.range_m <= table.back().range_m) {
      r.Add(e, p,
            "ranges must increase strictly down the table (" + FormatDouble(pt.range_m) +
                " m after " + FormatDouble(table.back().range_m) + " m)");
      continue;
    }
    table.push_back(pt);
  }
}

void ParseBlackouts(Reader& r, const YAML::Node& node, const std::string& path,
                    std::vector<BlackoutWindow>& windows) {
  if (!node.IsSequence()) {
    r.Add(node, path, "expected a list of {start_s, end_s} windows, got " + Describe(node));
    return;
  }
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string p = Index(path, i);
    const auto m = r.Map(node[i], p);
    if (!m) continue;
    r.AllowOnly(*m, p, {"start_s", "end_s"});
    BlackoutWindow w;
    const bool ok_s = r.Require(*m, "start_s", p, "") && r.Number(*m, "start_s", p, w.start_s);
    const bool ok_e = r.Require(*m, "end_s", p, "") && r.Number(*m, "end_s", p, w.end_s);
    if (!ok_s || !ok_e) continue;
    if (w.start_s >= w.end_s) {
      r.Add(node[i], p,
            "start_s (" + FormatDouble(w.start_s) + ") must be before end_s (" +
                FormatDouble(w.end_s) + ")");
      continue;
    }
    windows.push_back(w);
  }
}

LinkProfile ParseRoot(Reader& r, const YAML::Node& root, const std::string& path,
                      const std::string& display_name) {
  LinkProfile p;
  p.name = std::filesystem::path(display_name).stem().string();
  const auto m = r.Map(root, path);
  if (!m) return p;
  r.AllowOnly(*m, path,
              {"name", "description", "latency_ms", "propagation", "sound_speed_mps", "jitter",
               "reorder", "modem", "loss", "range_loss", "blackouts", "duplicate",
               "corrupt_probability", "physics", "medium", "mac"});
  if (r.String(*m, "name", path, p.name) && p.name.empty()) {
    r.Add(m->Find("name")->value, Join(path, "name"), "must not be empty");
  }
  r.String(*m, "description", path, p.description);
  double x = 0.0;
  if (r.Number(*m, "latency_ms", path, x, Bound::kNonNegative)) p.latency_s = x / 1000.0;
  r.Bool(*m, "propagation", path, p.propagation);
  r.Number(*m, "sound_speed_mps", path, p.sound_speed_mps, Bound::kPositive);
  r.Bool(*m, "reorder", path, p.reorder);
  if (const Field* f = m->Find("jitter")) ParseJitter(r, f->value, Join(path, "jitter"), p.jitter);
  if (const Field* f = m->Find("modem")) ParseModem(r, f->value, Join(path, "modem"), p.modem);
  if (const Field* f = m->Find("loss")) ParseLoss(r, f->value, Join(path, "loss"), p.loss);
  if (const Field* f = m->Find("range_loss")) {
    ParseRangeLoss(r, f->value, Join(path, "range_loss"), p.range_loss);
  }
  if (const Field* f = m->Find("blackouts")) {
    ParseBlackouts(r, f->value, Join(path, "blackouts"), p.blackouts);
  }
  if (const Field* f = m->Find("duplicate")) {
    const std::string dp = Join(path, "duplicate");
    if (const auto d = r.Map(f->value, dp)) {
      r.AllowOnly(*d, dp, {"probability", "delay_ms"});
      if (r.Require(*d, "probability", dp, "")) {
        r.Number(*d, "probability", dp, p.duplicate_probability, Bound::kUnitClosed);
      }
      if (r.Number(*d, "delay_ms", dp, x, Bound::kNonNegative)) p.duplicate_delay_s = x / 1000.0;
    }
  }
  r.Number(*m, "corrupt_probability", path, p.corrupt_probability, Bound::kUnitClosed);
  if (const Field* f = m->Find("physics")) {
    p.physics_enabled = true;
    ParsePhysics(r, f->value, Join(path, "physics"), p.physics);
    if (m->Find("modem") == nullptr) {
      r.Add(f->key_node, Join(path, "physics"),
            "the physics model needs a modem block (bit_rate_bps, packet_bytes)");
    }
  }
  ParseMediumBlocks(r, *m, path, p);
  return p;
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

std::string ProfileIssue::ToString() const {
  std::string out = file;
  if (line > 0) out += ":" + std::to_string(line);
  if (!out.empty()) out += ": ";
  if (!key_path.empty()) out += key_path + ": ";
  return out + message;
}

namespace {
std::string JoinIssues(const std::vector<ProfileIssue>& issues) {
  std::string out;
  for (const auto& i : issues) {
    if (!out.empty()) out += "\n";
    out += i.ToString();
  }
  return out;
}
}  // namespace

ProfileError::ProfileError(std::vector<ProfileIssue> issues)
    : std::runtime_error(JoinIssues(issues)), issues_(std::move(issues)) {}

LinkProfile ParseLinkProfileNode(const YAML::Node& node, const std::string& display_name,
                                 const std::string& key_prefix) {
  Reader r(display_name);
  LinkProfile p = ParseRoot(r, node, key_prefix, display_name);
  if (!r.issues().empty()) {
    // Report in file order; issues found on the same line keep the order they were found in.
    std::vector<ProfileIssue> issues = r.issues();
    std::stable_sort(issues.begin(), issues.end(),
                     [](const ProfileIssue& a, const ProfileIssue& b) { return a.line < b.line; });
    throw ProfileError(std::move(issues));
  }
  return p;
}

LinkProfile ParseLinkProfile(std::string_view text, const std::string& display_name) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    const int line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    throw ProfileError({ProfileIssue{display_name, "", line, "YAML syntax error: " + e.msg}});
  }
  return ParseLinkProfileNode(root, display_name);
}

LinkProfile LoadLinkProfile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ProfileError({ProfileIssue{path.string(), "", 0, "cannot open the profile file"}});
  }
  std::ostringstream text;
  text << in.rdbuf();
  return ParseLinkProfile(text.str(), path.string());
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

void EmitJitter(ProfileWriter& w, const JitterSpec& j) {
  w.Begin("jitter");
  w.Name("model", JitterModelName(j.model));
  switch (j.model) {
    case JitterModel::kNone:
      break;
    case JitterModel::kUniform:
      w.Ms("min_ms", j.min_s);
      w.Ms("max_ms", j.max_s);
      break;
    case JitterModel::kNormal:
      w.Ms("mean_ms", j.mean_s);
      w.Ms("sd_ms", j.sd_s);
      break;
    case JitterModel::kPareto:
      w.Ms("scale_ms", j.scale_s);
      w.Num("shape", j.shape);
      break;
  }
  if (j.model != JitterModel::kNone) w.Num("correlation", j.correlation);
  w.End();
}

void EmitLoss(ProfileWriter& w, const RandomLossSpec& l) {
  w.Begin("loss");
  w.Name("model", RandomLossModelName(l.model));
  if (l.model == RandomLossModel::kBernoulli) {
    w.Num("probability", l.probability);
  } else if (l.model == RandomLossModel::kGilbertElliott) {
    w.Num("p_good_to_bad", l.p_good_to_bad);
    w.Num("r_bad_to_good", l.r_bad_to_good);
    w.Num("loss_good", l.loss_good);
    w.Num("loss_bad", l.loss_bad);
  }
  w.End();
}

/// range_loss as [range_m, loss_probability] pairs, blackouts as {start_s, end_s}.
void EmitLists(ProfileWriter& w, const LinkProfile& p) {
  if (!p.range_loss.empty()) {
    w.out << YAML::Key << "range_loss" << YAML::Value << YAML::BeginSeq;
    for (const auto& pt : p.range_loss) {
      w.out << YAML::Flow << YAML::BeginSeq << FormatDouble(pt.range_m)
            << FormatDouble(pt.loss_probability) << YAML::EndSeq;
    }
    w.out << YAML::EndSeq;
  }
  if (!p.blackouts.empty()) {
    w.out << YAML::Key << "blackouts" << YAML::Value << YAML::BeginSeq;
    for (const auto& b : p.blackouts) {
      w.out << YAML::Flow << YAML::BeginMap;
      w.Num("start_s", b.start_s);
      w.Num("end_s", b.end_s);
      w.End();
    }
    w.out << YAML::EndSeq;
  }
}

void EmitModemAndPhysics(ProfileWriter& w, const LinkProfile& p) {
  if (p.modem.present) {
    w.Begin("modem");
    w.Num("bit_rate_bps", p.modem.bit_rate_bps);
    w.Int("packet_bytes", p.modem.packet_bits / 8);
    w.Flag("half_duplex", p.modem.half_duplex);
    w.Int("queue_limit", p.modem.queue_limit);
    w.End();
  }
  if (!p.physics_enabled) return;
  const PhysicsSpec& f = p.physics;
  w.Begin("physics");
  w.Num("source_level_db", f.source_level_db);
  w.Num("frequency_khz", f.frequency_khz);
  w.Num("bandwidth_khz", f.bandwidth_khz);
  w.Num("spreading_k", f.spreading_k);
  w.Num("shipping", f.shipping);
  w.Num("wind_mps", f.wind_mps);
  w.Name("modulation", ModulationName(f.modulation));
  w.End();
}

}  // namespace

std::string LinkProfileToYaml(const LinkProfile& p) {
  YAML::Emitter out;
  ProfileWriter w{out};
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << YAML::DoubleQuoted << p.name;
  if (!p.description.empty()) {
    out << YAML::Key << "description" << YAML::Value << YAML::DoubleQuoted << p.description;
  }
  w.Ms("latency_ms", p.latency_s);
  w.Flag("propagation", p.propagation);
  w.Num("sound_speed_mps", p.sound_speed_mps);
  w.Flag("reorder", p.reorder);
  EmitJitter(w, p.jitter);
  EmitLoss(w, p.loss);
  EmitLists(w, p);
  if (p.duplicate_probability > 0.0 || p.duplicate_delay_s > 0.0) {
    w.Begin("duplicate");
    w.Num("probability", p.duplicate_probability);
    w.Ms("delay_ms", p.duplicate_delay_s);
    w.End();
  }
  w.Num("corrupt_probability", p.corrupt_probability);
  EmitModemAndPhysics(w, p);
  EmitMediumBlocks(w, p);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string_view JitterModelName(JitterModel model) { return NameOf(kJitterNames, model); }
std::string_view RandomLossModelName(RandomLossModel model) { return NameOf(kLossNames, model); }
std::string_view ModulationName(Modulation modulation) {
  return NameOf(kModulationNames, modulation);
}

}  // namespace auvsim::channel
