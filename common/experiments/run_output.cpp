#include "common/experiments/run_output.hpp"

#include <fmt/compile.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "common/channel/formation_medium.hpp"
#include "common/config/config.hpp"
#include "common/experiments/soak.hpp"

namespace auvsim {
namespace {

using nlohmann::json;

std::ofstream OpenOrThrow(const std::string& path) {
  std::ofstream f(path, std::ios::out | std::ios::trunc);
  if (!f) throw std::runtime_error(path + ": cannot open for writing");
  return f;
}

void CloseOrThrow(std::ofstream& f, const std::string& path) {
  f.flush();
  if (!f) throw std::runtime_error(path + ": write failed (disk full?)");
}

json Vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json Num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

/// The shared medium's counters (absent: null). Per node: as sender (MAC, modem) and receiver;
/// per directed pair: every outcome; `update_interval_s`: simulated time per delivery on each
/// listened pair (the per-follower update interval).
json Medium(const MediumRecord& m, const RunRecord& rec) {
  if (!m.present) return nullptr;
  json nodes = json::array();
  for (const MediumNodeRecord& n : m.nodes) {
    json sender(n.sender);
    sender["airtime_s"] = n.airtime_s;
    nodes.push_back({{"id", n.id},
                     {"sender", sender},
                     {"received", n.received},
                     {"overheard", n.overheard},
                     {"transmits", n.transmits}});
  }
  const double simulated = rec.t.empty() ? 0.0 : rec.t.back();
  json pairs = json::array();
  for (const MediumPairRecord& p : m.pairs) {
    json jp{{"src", p.src}, {"dst", p.dst}, {"listened", p.listened}, {"outcomes", p.outcomes}};
    if (p.listened) {
      const auto it = p.outcomes.find("delivered");
      const double n = it == p.outcomes.end() ? 0.0 : static_cast<double>(it->second);
      jp["update_interval_s"] = n > 0.0 ? json(simulated / n) : json(nullptr);
    }
    pairs.push_back(jp);
  }
  json out{{"profile", m.profile}, {"mac", m.mac},   {"mode", m.mode}, {"airtime_s", m.airtime_s},
           {"cycle_s", m.cycle_s}, {"nodes", nodes}, {"pairs", pairs}};
  // Communication design (formation_medium.hpp): who transmits, the cycle, the payload.
  out["transmitters"] = m.transmitters;
  out["silent"] = m.silent;
  out["schedule"] = m.schedule;
  out["payload_bits"] = m.payload_bits;
  out["encoded"] = m.encoded;
  return out;
}

json Stats(const ErrorStats& s) {
  return json{{"rms_m", Num(s.rms)},
              {"p95_m", Num(s.p95)},
              {"max_m", Num(s.max)},
              {"mean_m", Num(s.mean)},
              {"final_m", Num(s.final)},
              {"settle_time_s", s.settle_time_s ? json(*s.settle_time_s) : json(nullptr)},
              {"within_tolerance", Num(s.within_tolerance)},
              {"mean_vector_m", Vec(s.mean_vector)},
              {"samples", s.samples}};
}

json OrNull(const std::string& s) { return s.empty() ? json(nullptr) : json(s); }

json EventJson(const RunEvent& e) {
  return json{{"t", Num(e.t)},
              {"kind", e.kind},
              {"link", OrNull(e.link)},
              {"from", OrNull(e.from)},
              {"to", OrNull(e.to)},
              {"t_end", e.t_end ? Num(*e.t_end) : json(nullptr)},
              {"issuer", OrNull(e.issuer)},
              {"text", e.text}};
}

/// The run's phases (common/experiments/soak.hpp) with their formation statistics and recovery
/// times.
json PhasesJson(const Scenario& sc, const RunRecord& rec) {
  json out = json::array();
  if (rec.t.empty()) return out;
  for (const PhaseResult& r : EvaluatePhases(sc, rec, PhasesFromEvents(rec.events, rec.t.back()))) {
    out.push_back({{"t", r.phase.start_s},
                   {"t_end", r.phase.end_s},
                   {"profile", r.phase.profile},
                   {"links", OrNull(r.phase.links)},
                   {"degraded", r.phase.degraded},
                   {"worst_pair_rms_m", Num(r.worst_pair_rms_m)},
                   {"worst_pair_max_m", Num(r.worst_pair_max_m)},
                   {"samples", r.samples},
                   {"recovery_s", r.recovery_s ? Num(*r.recovery_s) : json(nullptr)},
                   {"recovered", r.recovered}});
  }
  return out;
}

/// trajectory.csv's text, written straight into a buffer of about 64 KiB that goes to the file
/// whenever the next row might not fit (Reserve), so the buffer stays small and hot instead of
/// holding the whole file. The buffer keeps kShortestScratch bytes past the last cell for
/// WriteShortest's fixed-size copies.
class CsvWriter {
 public:
  explicit CsvWriter(std::ofstream& f) : f_(f), buf_(kChunk, '\0') {}
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  /// Room for `cells` more cells of any double (kCell characters each, with the comma).
  void Reserve(std::size_t cells) {
    const std::size_t need = kCell * cells + kShortestScratch;
    if (used_ + need <= buf_.size()) return;
    Flush();
    if (need > buf_.size()) buf_.resize(need);
  }
  void Flush() {
    f_.write(buf_.data(), static_cast<std::streamsize>(used_));
    used_ = 0;
  }
  void Num(double x) {
    used_ = static_cast<std::size_t>(WriteShortest(buf_.data() + used_, x) - buf_.data());
  }
  void Char(char c) { buf_[used_++] = c; }
  void Cell(double x) {
    Char(',');
    Num(x);
  }
  /// Where the next cell starts, for Repeat.
  [[nodiscard]] std::size_t Mark() const { return used_; }
  /// The cells written from `from` to `to` (two Marks) once more.
  void Repeat(std::size_t from, std::size_t to) {
    std::memcpy(buf_.data() + used_, buf_.data() + from, to - from);
    used_ += to - from;
  }
  void Cells(const Vec3& v) {
    for (int j = 0; j < 3; ++j) Cell(v(j));
  }
  /// A cell left empty where the value is not finite (not reported).
  void OptionalCells(const Vec3& v) {
    for (int j = 0; j < 3; ++j) {
      Char(',');
      if (std::isfinite(v(j))) Num(v(j));
    }
  }
  /// OptionalCells(v); where v is `same` to the bit (the estimate is the truth, the actuators
  /// delivered what was asked: most runs), the cells of `same` written from `from` to `to`.
  void OptionalCellsOr(const Vec3& v, const Vec3& same, std::size_t from, std::size_t to) {
    if (std::memcmp(v.data(), same.data(), sizeof(Vec3)) == 0 && v.allFinite()) {
      Repeat(from, to);
    } else {
      OptionalCells(v);
    }
  }

 private:
  static constexpr std::size_t kChunk = 64 * 1024;
  static constexpr std::size_t kCell = 32;  // a comma and a number ("-2.2250738585072014e-308")
  std::ofstream& f_;
  std::string buf_;
  std::size_t used_ = 0;
};

/// The 8 digits of x < 10^8, leading zeros included.
void WriteEightDigits(char* out, std::uint32_t x) {
  const std::uint32_t high = x / 10000, low = x % 10000;
  std::memcpy(out, fmt::detail::digits2(high / 100), 2);
  std::memcpy(out + 2, fmt::detail::digits2(high % 100), 2);
  std::memcpy(out + 4, fmt::detail::digits2(low / 100), 2);
  std::memcpy(out + 6, fmt::detail::digits2(low % 100), 2);
}

}  // namespace

char* WriteShortest(char* out, double x) {
  if (!std::isfinite(x)) return fmt::format_to(out, FMT_COMPILE("{}"), x);
  *out = '-';
  out += std::signbit(x) ? 1 : 0;
  // fmt's own digits (Dragonbox), laid out as fmt's "{}" lays them out by default. fmt's
  // general writer (widths, locales, precision) and a loop per pair of digits branch on the
  // digit count, which changes from number to number: here all 17 digits are written, leading
  // zeros included, and copied in blocks of fixed size. Over a paper run's values: 25.7 ns a
  // number against fmt's 36.7 (of which 17 ns are the digits); the same layout with a loop
  // per digit pair had fewer instructions than fmt but took as long.
  const auto decimal = fmt::detail::dragonbox::to_decimal(std::fabs(x));
  std::uint64_t v = decimal.significand;  // < 10^17
  char all[kShortestScratch] = {};
  WriteEightDigits(all + 9, static_cast<std::uint32_t>(v % 100000000));
  v /= 100000000;
  WriteEightDigits(all + 1, static_cast<std::uint32_t>(v % 100000000));
  all[0] = static_cast<char>('0' + v / 100000000);
  const int n = fmt::detail::count_digits(decimal.significand);
  const char* digits = all + 17 - n;
  const int exponent = decimal.exponent + n - 1;  // of the first digit
  if (exponent < -4 || exponent >= 16) {          // 1e-05, 1.2345e+20
    *out++ = digits[0];
    if (n > 1) {
      *out++ = '.';
      std::memcpy(out, digits + 1, 16);
      out += n - 1;
    }
    *out++ = 'e';
    return fmt::detail::write_exponent<char>(exponent, out);
  }
  std::memcpy(out, digits, 16);
  if (decimal.exponent >= 0) {  // an integer of at most 16 digits: 1234e2 -> 123400
    return std::fill_n(out + n, decimal.exponent, '0');
  }
  const int integral = n + decimal.exponent;
  if (integral > 0) {  // 1234e-2 -> 12.34 (at most 16 digits before the point, 16 after it)
    out[integral] = '.';
    std::memcpy(out + integral + 1, digits + integral, 16);
    return out + n + 1;
  }
  // 1234e-6 -> 0.001234, at most 3 zeros after the point
  std::memcpy(out, "0.000", 5);
  std::memcpy(out + 2 - integral, digits, 17);
  return out + 2 - integral + n;
}

/// trajectory.csv: its file and buffer, and which vehicle each follower follows and its offset,
/// for the followers' desired position.
struct TrajectoryCsvWriter::Impl {
  Impl(std::string file, const Scenario& sc, const std::vector<int>& vehicle_ids)
      : path(std::move(file)),
        ids(vehicle_ids),
        leader_idx(ids.size(), -1),
        offset(ids.size(), Vec3::Zero()),
        f(OpenOrThrow(path)),
        out(f) {
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if (const VehicleSpec* s = sc.Find(ids[i]); s != nullptr && s->leader) {
        leader_idx[i] = IndexOfId(ids, *s->leader);
        offset[i] = s->offset_m;
      }
    }
    f << 't';
    for (int id : ids) {
      for (const char* c : kCols) f << ',' << id << '.' << c;
    }
    f << '\n';
  }

  /// The row of sample time t: row[i] is vehicle ids[i].
  void Row(double t, TruthRows::Row row) {
    out.Reserve(1 + ids.size() * std::size(kCols));
    out.Num(t);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const TruthRow& r = row[i];
      if (!r.valid) {
        for (std::size_t c = 0; c < std::size(kCols); ++c) out.Char(',');
        continue;
      }
      Vec3 pd = r.p_desired;
      if (leader_idx[i] >= 0) {
        const TruthRow& l = row[static_cast<std::size_t>(leader_idx[i])];
        pd = l.valid ? Vec3(l.p_N + offset[i]) : Vec3::Constant(std::nan(""));
      }
      const std::size_t p_from = out.Mark();
      out.Cells(r.p_N);
      const std::size_t p_to = out.Mark();
      out.Cells(r.euler);
      for (int j = 0; j < 6; ++j) out.Cell(r.nu(j));
      const std::size_t u_from = out.Mark();
      out.Cells(r.u);
      const std::size_t u_to = out.Mark();
      out.Cells(pd);
      // Empty cells where the source did not report the estimate / delivered tau.
      out.OptionalCellsOr(r.p_estimate, r.p_N, p_from, p_to);
      out.OptionalCellsOr(r.u_delivered, r.u, u_from, u_to);
    }
    out.Char('\n');
  }

  static constexpr const char* kCols[] = {
      "x",  "y",  "z",  "phi", "theta", "psi",      "u",        "v",
      "w",  "p",  "q",  "r",   "tauX",  "tauM",     "tauN",     "xd",
      "yd", "zd", "xe", "ye",  "ze",    "tauX_dlv", "tauM_dlv", "tauN_dlv"};
  std::string path;
  std::vector<int> ids;
  std::vector<int> leader_idx;  // index of each vehicle's leader in ids, -1 for none
  std::vector<Vec3> offset;
  std::ofstream f;
  CsvWriter out;
};

TrajectoryCsvWriter::TrajectoryCsvWriter(const std::string& path, const Scenario& sc,
                                         const std::vector<int>& ids)
    : impl_(std::make_unique<Impl>(path, sc, ids)) {}

TrajectoryCsvWriter::~TrajectoryCsvWriter() = default;

void TrajectoryCsvWriter::Row(double t, TruthRows::Row row) { impl_->Row(t, row); }

void TrajectoryCsvWriter::Close() {
  impl_->out.Flush();
  CloseOrThrow(impl_->f, impl_->path);
}

void WriteTrajectoryCsv(const std::string& path, const Scenario& sc, const RunRecord& rec) {
  TrajectoryCsvWriter out(path, sc, rec.ids);
  for (std::size_t k = 0; k < rec.t.size(); ++k) out.Row(rec.t[k], rec.rows[k]);
  out.Close();
}

void WriteScenarioYaml(const std::string& path, const Scenario& sc) {
  std::ofstream f = OpenOrThrow(path);
  f << DumpScenario(sc);
  CloseOrThrow(f, path);
}

namespace {

/// summary.json "vehicles": each vehicle's role and errors (a follower's to its leader and the
/// shape, the global leader's to its trajectory).
json VehiclesJson(const RunMetrics& m) {
  json vehicles = json::array();
  for (const VehicleMetrics& v : m.vehicles) {
    json jv{{"id", v.id},
            {"leader", v.leader ? json(*v.leader) : json(nullptr)},
            {"role", v.leader ? "follower" : "global_leader"},
            {"offset_m", Vec(v.offset_m)},
            {"offset_to_global_leader_m", Vec(v.offset_to_global_leader_m)},
            {"mean_u_mps", Num(v.mean_u_mps)},
            {"travel", v.travel}};
    if (v.leader) {
      jv["pair_error"] = Stats(v.tracking);
      jv["shape_error"] = Stats(v.shape);
      jv["info_age_s"] = {{"mean", Num(v.mean_info_age_s)}, {"max", Num(v.max_info_age_s)}};
    } else {
      jv["tracking_error"] = Stats(v.tracking);
    }
    vehicles.push_back(jv);
  }
  return vehicles;
}

/// summary.json "links": each link's counters, delivery ratio and delays.
json LinksJson(const RunRecord& rec) {
  json links = json::array();
  for (const LinkRecord& l : rec.links) {
    json reasons = json::object();
    for (const auto& [reason, n] : l.counters.dropped_by_reason) reasons[reason] = n;
    const double ratio = l.counters.sent > 0 ? static_cast<double>(l.counters.delivered) /
                                                   static_cast<double>(l.counters.sent)
                                             : 1.0;
    links.push_back({{"src", l.src},
                     {"dst", l.dst},
                     {"sent", l.counters.sent},
                     {"delivered", l.counters.delivered},
                     {"dropped", l.counters.dropped},
                     {"in_flight", l.counters.in_flight},
                     {"duplicated", l.counters.duplicated},
                     {"unintended_gaps", l.unintended_gaps},
                     {"delivery_ratio", ratio},
                     {"delay_s",
                      {{"mean", Num(l.delay_mean_s)},
                       {"p50", Num(l.delay_p50_s)},
                       {"p99", Num(l.delay_p99_s)},
                       {"max", Num(l.delay_max_s)}}},
                     {"dropped_by_reason", reasons}});
  }
  return links;
}

}  // namespace

std::string WriteSummaryJson(const std::string& path, const Scenario& sc, const RunRecord& rec,
                             const RunMetrics& m) {
  json j;
  j["scenario"] = sc.name;
  j["mode"] = rec.mode;
  j["complete"] = rec.complete;
  j["diverged"] = rec.diverged;
  j["failure"] = rec.failure.empty() ? json(nullptr) : json(rec.failure);
  j["seed"] = sc.seed;
  j["duration_s"] = sc.duration_s;
  j["simulated_s"] = rec.t.empty() ? 0.0 : rec.t.back();
  j["step_s"] = sc.step_s;
  j["communication"] = {
      {"mode",
       sc.communication.mode == CommunicationSpec::Mode::kContinuous ? "continuous" : "sampled"},
      {"rate_hz", sc.communication.rate_hz},
      {"link_profile", sc.communication.link_profile}};
  j["metrics_window"] = {{"transient_s", sc.metrics.transient_s},
                         {"settle_threshold_m", sc.metrics.settle_threshold_m},
                         {"tolerance_m", sc.metrics.tolerance_m},
                         {"hold_limit_m", sc.metrics.hold_limit_m}};
  j["vehicles"] = VehiclesJson(m);
  j["formation"] = {{"leader_rms_m", Num(m.leader_rms)},
                    {"worst_pair_rms_m", Num(m.worst_pair_rms)},
                    {"worst_pair_id", m.worst_pair_id},
                    {"worst_pair_max_m", Num(m.worst_pair_max)},
                    {"shape_rms_m", Num(m.shape_rms)},
                    {"shape_max_m", Num(m.shape_max)},
                    {"converged", m.converged},
                    {"settled", m.settled},
                    {"criterion", HoldCriterionText(sc.metrics)}};
  j["links"] = LinksJson(rec);
  // A distributed run's record comes from the emulator's statistics, which do not carry the
  // communication design: it is derived from the scenario's profile (formation_medium.hpp).
  MediumRecord medium = rec.medium;
  CompleteMediumRecord(sc, medium);
  j["medium"] = Medium(medium, rec);
  json events = json::array();
  for (const RunEvent& e : rec.events) events.push_back(EventJson(e));
  j["events"] = events;
  j["phases"] = PhasesJson(sc, rec);
  json numbers = json::object();
  for (const auto& [k, v] : rec.numbers) numbers[k] = Num(v);
  j["numbers"] = numbers;
  const std::string text = j.dump(2);
  std::ofstream f = OpenOrThrow(path);
  f << text << '\n';
  CloseOrThrow(f, path);
  return text;
}

RunMetrics WriteRunDirectory(const std::string& dir, const Scenario& sc, const RunRecord& rec) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create run directory: " + ec.message());
  const RunMetrics m = ComputeMetrics(sc, rec);
  WriteTrajectoryCsv(dir + "/trajectory.csv", sc, rec);
  WriteSummaryJson(dir + "/summary.json", sc, rec, m);
  WriteScenarioYaml(dir + "/scenario.yaml", sc);
  return m;
}

std::string DefaultRunDirectory(const Scenario& sc) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  std::ostringstream os;
  os << "runs/" << std::put_time(&tm, "%Y%m%dT%H%M%SZ") << '-' << sc.name;
  return os.str();
}

}  // namespace auvsim
