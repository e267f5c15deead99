#include "recording/recording.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <utility>

namespace auvsim {
namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE truth(
  t REAL NOT NULL, id INTEGER NOT NULL,
  x REAL, y REAL, z REAL, phi REAL, theta REAL, psi REAL,
  u REAL, v REAL, w REAL, p REAL, q REAL, r REAL,
  tauX REAL, tauM REAL, tauN REAL,
  xd REAL, yd REAL, zd REAL,
  xe REAL, ye REAL, ze REAL, tauX_dlv REAL, tauM_dlv REAL, tauN_dlv REAL,
  ticks INTEGER, overruns INTEGER, worst_tick REAL,
  accepted INTEGER, stale INTEGER, rejected INTEGER, info_age REAL, leader_id INTEGER);
CREATE INDEX truth_by_id_t ON truth(id, t);
CREATE TABLE link_stats(
  t REAL NOT NULL, src INTEGER NOT NULL, dst INTEGER NOT NULL,
  sent INTEGER, delivered INTEGER, dropped INTEGER, in_flight INTEGER, unintended_gaps INTEGER,
  delay_mean REAL, delay_p50 REAL, delay_p99 REAL, delay_max REAL,
  dropped_by_reason TEXT, profile TEXT);
CREATE TABLE link_events(
  src INTEGER NOT NULL, dst INTEGER NOT NULL, seq INTEGER NOT NULL, t_tx REAL, t_in REAL,
  fate TEXT NOT NULL, reason TEXT, t_rx REAL, t_out REAL);
CREATE TABLE events(t REAL, kind TEXT NOT NULL, text TEXT, link TEXT, from_profile TEXT,
  to_profile TEXT, t_end REAL, issuer TEXT);
CREATE TABLE medium(id INTEGER PRIMARY KEY, t REAL, record TEXT);
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);
)sql";

std::string Message(sqlite3* db, const std::string& what) {
  return what + ": " + (db != nullptr ? sqlite3_errmsg(db) : "out of memory");
}

sqlite3_stmt* Prepare(sqlite3* db, const char* sql) {
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr) != SQLITE_OK) {
    throw RecordingError(Message(db, std::string("cannot prepare '") + sql + "'"));
  }
  return stmt;
}

sqlite3_int64 I64(std::uint64_t v) { return static_cast<sqlite3_int64>(v); }
std::uint64_t U64(sqlite3_stmt* s, int col) {
  return static_cast<std::uint64_t>(sqlite3_column_int64(s, col));
}
std::string Text(sqlite3_stmt* s, int col) {
  const unsigned char* p = sqlite3_column_text(s, col);
  return p != nullptr ? std::string(reinterpret_cast<const char*>(p)) : std::string();
}

nlohmann::json MediumJson(const MediumRecord& r) {
  nlohmann::json nodes = nlohmann::json::array(), pairs = nlohmann::json::array();
  for (const MediumNodeRecord& n : r.nodes) {
    nodes.push_back({{"id", n.id},
                     {"sender", n.sender},
                     {"airtime_s", n.airtime_s},
                     {"received", n.received},
                     {"overheard", n.overheard}});
  }
  for (const MediumPairRecord& p : r.pairs) {
    pairs.push_back(
        {{"src", p.src}, {"dst", p.dst}, {"listened", p.listened}, {"outcomes", p.outcomes}});
  }
  return {{"profile", r.profile}, {"mac", r.mac},   {"mode", r.mode}, {"airtime_s", r.airtime_s},
          {"cycle_s", r.cycle_s}, {"nodes", nodes}, {"pairs", pairs}};
}

/// The record written by MediumJson; throws nlohmann::json::exception if it is not one.
MediumRecord MediumFromJson(const nlohmann::json& j) {
  MediumRecord r;
  r.present = true;
  r.profile = j.at("profile").get<std::string>();
  r.mac = j.at("mac").get<std::string>();
  r.mode = j.at("mode").get<std::string>();
  r.airtime_s = j.at("airtime_s").get<double>();
  r.cycle_s = j.at("cycle_s").get<double>();
  using Counts = std::map<std::string, std::uint64_t>;
  for (const auto& n : j.at("nodes")) {
    r.nodes.push_back(MediumNodeRecord{
        n.at("id").get<int>(), n.at("sender").get<Counts>(), n.at("airtime_s").get<double>(),
        n.at("received").get<Counts>(), n.at("overheard").get<std::uint64_t>()});
  }
  for (const auto& p : j.at("pairs")) {
    r.pairs.push_back(MediumPairRecord{p.at("src").get<int>(), p.at("dst").get<int>(),
                                       p.at("listened").get<bool>(),
                                       p.at("outcomes").get<Counts>()});
  }
  return r;
}

}  // namespace

bool Recording::complete() const {
  const auto it = meta.find("complete");
  return it != meta.end() && it->second == "1";
}

RecordingWriter::RecordingWriter(const std::string& path) : path_(path) {
  std::remove(path.c_str());
  std::remove((path + "-wal").c_str());
  std::remove((path + "-shm").c_str());
  if (sqlite3_open(path.c_str(), &db_) != SQLITE_OK) {
    const std::string msg = Message(db_, "cannot create " + path);
    sqlite3_close(db_);
    db_ = nullptr;
    throw RecordingError(msg);
  }
  try {
    Exec("PRAGMA journal_mode=WAL");
    // NORMAL in WAL mode: every commit survives a crash of this process (SIGKILL); only a
    // power loss may cost the last transactions.
    Exec("PRAGMA synchronous=NORMAL");
    Exec(kSchema);
    truth_ = Prepare(db_,
                     "INSERT INTO truth VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,"
                     "?,?,?,?,?,?,?,?,?)");
    link_ = Prepare(db_, "INSERT INTO link_stats VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
    event_ = Prepare(db_, "INSERT INTO events VALUES(?,?,?,?,?,?,?,?)");
    link_event_ = Prepare(db_, "INSERT INTO link_events VALUES(?,?,?,?,?,?,?,?,?)");
    meta_ = Prepare(db_, "INSERT OR REPLACE INTO meta VALUES(?,?)");
    medium_ = Prepare(db_, "INSERT OR REPLACE INTO medium VALUES(1,?,?)");
    Exec("BEGIN");
  } catch (...) {
    Close();
    throw;
  }
}

RecordingWriter::~RecordingWriter() { Close(); }

void RecordingWriter::Exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = std::string("sqlite: ") + (err != nullptr ? err : "error") + " in " + path_;
    sqlite3_free(err);
    throw RecordingError(msg);
  }
}

bool RecordingWriter::Step(sqlite3_stmt* stmt) {
  const int rc = sqlite3_step(stmt);
  sqlite3_reset(stmt);
  sqlite3_clear_bindings(stmt);
  if (rc != SQLITE_DONE) {
    ++failures_;
    return false;
  }
  ++rows_;
  return true;
}

void RecordingWriter::SetMeta(const std::string& key, const std::string& value) {
  if (db_ == nullptr) return;
  sqlite3_bind_text(meta_, 1, key.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(meta_, 2, value.c_str(), -1, SQLITE_TRANSIENT);
  Step(meta_);
}

void RecordingWriter::Insert(const VehicleTruth& v) {
  if (db_ == nullptr) return;
  int c = 1;
  sqlite3_bind_double(truth_, c++, v.t);
  sqlite3_bind_int(truth_, c++, v.id);
  for (int i = 0; i < 6; ++i) sqlite3_bind_double(truth_, c++, v.eta(i));
  for (int i = 0; i < 6; ++i) sqlite3_bind_double(truth_, c++, v.nu(i));
  for (int i = 0; i < 3; ++i) sqlite3_bind_double(truth_, c++, v.tau(i));
  for (int i = 0; i < 3; ++i) sqlite3_bind_double(truth_, c++, v.p_desired(i));
  for (int i = 0; i < 3; ++i) sqlite3_bind_double(truth_, c++, v.p_estimate(i));
  for (int i = 0; i < 3; ++i) sqlite3_bind_double(truth_, c++, v.tau_delivered(i));
  sqlite3_bind_int64(truth_, c++, I64(v.ticks));
  sqlite3_bind_int64(truth_, c++, I64(v.overruns));
  sqlite3_bind_double(truth_, c++, v.worst_tick_s);
  sqlite3_bind_int64(truth_, c++, I64(v.accepted));
  sqlite3_bind_int64(truth_, c++, I64(v.stale));
  sqlite3_bind_int64(truth_, c++, I64(v.rejected));
  sqlite3_bind_double(truth_, c++, v.info_age_s);
  sqlite3_bind_int(truth_, c++, v.leader_id);
  Step(truth_);
}

void RecordingWriter::Insert(const LinkStatsSample& s) {
  if (db_ == nullptr) return;
  nlohmann::json reasons = nlohmann::json::object();
  for (const auto& [reason, count] : s.dropped_by_reason) reasons[reason] = count;
  const std::string reasons_text = reasons.dump();
  int c = 1;
  sqlite3_bind_double(link_, c++, s.t);
  sqlite3_bind_int(link_, c++, s.src);
  sqlite3_bind_int(link_, c++, s.dst);
  for (std::uint64_t v : {s.sent, s.delivered, s.dropped, s.in_flight, s.unintended_gaps}) {
    sqlite3_bind_int64(link_, c++, I64(v));
  }
  for (double v : {s.delay_mean, s.delay_p50, s.delay_p99, s.delay_max}) {
    sqlite3_bind_double(link_, c++, v);
  }
  sqlite3_bind_text(link_, c++, reasons_text.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(link_, c++, s.profile.c_str(), -1, SQLITE_TRANSIENT);
  Step(link_);
}

void RecordingWriter::Insert(const LinkEvent& e) {
  if (db_ == nullptr) return;
  const auto real_or_null = [this](int col, double v) {
    if (std::isfinite(v)) {
      sqlite3_bind_double(link_event_, col, v);
    } else {
      sqlite3_bind_null(link_event_, col);
    }
  };
  const bool dropped = e.fate == LinkEvent::Fate::kDropped;
  sqlite3_bind_int(link_event_, 1, e.src);
  sqlite3_bind_int(link_event_, 2, e.dst);
  sqlite3_bind_int64(link_event_, 3, e.seq);
  real_or_null(4, e.t_tx);
  real_or_null(5, e.t_in);
  sqlite3_bind_text(link_event_, 6, FateName(e.fate), -1, SQLITE_STATIC);
  if (dropped) {
    sqlite3_bind_text(link_event_, 7, e.reason.c_str(), -1, SQLITE_TRANSIENT);
  } else {
    sqlite3_bind_null(link_event_, 7);
  }
  real_or_null(8, dropped ? std::nan("") : e.t_rx);
  real_or_null(9, dropped ? std::nan("") : e.t_out);
  Step(link_event_);
}

void RecordingWriter::SetMedium(const MediumStatsSample& s) {
  if (db_ == nullptr) return;
  const std::string text = MediumJson(s.medium).dump();
  sqlite3_bind_double(medium_, 1, s.t);
  sqlite3_bind_text(medium_, 2, text.c_str(), -1, SQLITE_TRANSIENT);
  Step(medium_);
}

void RecordingWriter::Event(double t, const std::string& kind, const std::string& text) {
  Event(RunEvent(t, kind, text));
}

void RecordingWriter::Event(const RunEvent& e) {
  if (db_ == nullptr) return;
  const auto text_or_null = [this](int col, const std::string& v) {
    if (v.empty()) {
      sqlite3_bind_null(event_, col);
    } else {
      sqlite3_bind_text(event_, col, v.c_str(), -1, SQLITE_TRANSIENT);
    }
  };
  sqlite3_bind_double(event_, 1, e.t);
  sqlite3_bind_text(event_, 2, e.kind.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(event_, 3, e.text.c_str(), -1, SQLITE_TRANSIENT);
  text_or_null(4, e.link);
  text_or_null(5, e.from);
  text_or_null(6, e.to);
  if (e.t_end) {
    sqlite3_bind_double(event_, 7, *e.t_end);
  } else {
    sqlite3_bind_null(event_, 7);
  }
  text_or_null(8, e.issuer);
  Step(event_);
}

void RecordingWriter::Commit() {
  if (db_ == nullptr) return;
  if (sqlite3_exec(db_, "COMMIT; BEGIN", nullptr, nullptr, nullptr) != SQLITE_OK) {
    ++failures_;
    sqlite3_exec(db_, "BEGIN", nullptr, nullptr, nullptr);  // stay in a transaction
  }
}

void RecordingWriter::Close() {
  if (db_ == nullptr) return;
  if (sqlite3_get_autocommit(db_) == 0) sqlite3_exec(db_, "COMMIT", nullptr, nullptr, nullptr);
  for (sqlite3_stmt* s : {truth_, link_, event_, link_event_, meta_, medium_}) sqlite3_finalize(s);
  truth_ = link_ = event_ = link_event_ = meta_ = medium_ = nullptr;
  sqlite3_close(db_);
  db_ = nullptr;
}

namespace {

/// A recording opened for reading (read-write, so that SQLite can recover the WAL of a
/// killed writer); `Each` runs a query row by row.
class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path) {
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
      const std::string msg = Message(db_, "cannot open recording " + path);
      sqlite3_close(db_);
      throw RecordingError(msg);
    }
  }
  ~Reader() { sqlite3_close(db_); }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  template <class Row>
  void Each(const char* sql, Row&& row) {
    sqlite3_stmt* stmt = Prepare(db_, sql);
    int rc = 0;
    while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) row(stmt);
    sqlite3_finalize(stmt);
    if (rc != SQLITE_DONE) throw RecordingError(Message(db_, "cannot read " + path_));
  }

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
};

double RealOrNan(sqlite3_stmt* s, int col) {
  return sqlite3_column_type(s, col) == SQLITE_NULL ? std::nan("") : sqlite3_column_double(s, col);
}

}  // namespace

std::vector<LinkEvent> ReadLinkEvents(const std::string& path) {
  Reader reader(path);
  std::vector<LinkEvent> out;
  bool present = false;  // recordings made before the event log have no such table
  reader.Each("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'link_events'",
              [&](sqlite3_stmt* /*row*/) { present = true; });
  if (!present) return out;
  reader.Each("SELECT * FROM link_events ORDER BY src, dst, t_in, rowid", [&](sqlite3_stmt* s) {
    LinkEvent e;
    e.src = sqlite3_column_int(s, 0);
    e.dst = sqlite3_column_int(s, 1);
    e.seq = static_cast<std::uint32_t>(sqlite3_column_int64(s, 2));
    e.t_tx = RealOrNan(s, 3);
    e.t_in = RealOrNan(s, 4);
    const std::string fate = Text(s, 5);
    e.fate = fate == "delivered"   ? LinkEvent::Fate::kDelivered
             : fate == "duplicate" ? LinkEvent::Fate::kDuplicate
                                   : LinkEvent::Fate::kDropped;
    e.reason = Text(s, 6);
    e.t_rx = RealOrNan(s, 7);
    e.t_out = RealOrNan(s, 8);
    out.push_back(std::move(e));
  });
  return out;
}

Recording ReadRecording(const std::string& path) {
  Reader reader(path);
  Recording rec;
  const auto each = [&](const char* sql, auto&& row) { reader.Each(sql, row); };
  each("SELECT key, value FROM meta", [&](sqlite3_stmt* s) { rec.meta[Text(s, 0)] = Text(s, 1); });
  each("SELECT * FROM truth ORDER BY t, id", [&](sqlite3_stmt* s) {
    VehicleTruth v;
    int c = 0;
    v.t = sqlite3_column_double(s, c++);
    v.id = sqlite3_column_int(s, c++);
    for (int i = 0; i < 6; ++i) v.eta(i) = sqlite3_column_double(s, c++);
    for (int i = 0; i < 6; ++i) v.nu(i) = sqlite3_column_double(s, c++);
    for (int i = 0; i < 3; ++i) v.tau(i) = sqlite3_column_double(s, c++);
    for (int i = 0; i < 3; ++i) v.p_desired(i) = sqlite3_column_double(s, c++);
    for (int i = 0; i < 3; ++i) v.p_estimate(i) = sqlite3_column_double(s, c++);
    for (int i = 0; i < 3; ++i) v.tau_delivered(i) = sqlite3_column_double(s, c++);
    v.ticks = U64(s, c++);
    v.overruns = U64(s, c++);
    v.worst_tick_s = sqlite3_column_double(s, c++);
    v.accepted = U64(s, c++);
    v.stale = U64(s, c++);
    v.rejected = U64(s, c++);
    v.info_age_s = sqlite3_column_double(s, c++);
    v.leader_id = sqlite3_column_int(s, c++);
    rec.truth.push_back(v);
  });
  each("SELECT * FROM link_stats ORDER BY t, src, dst", [&](sqlite3_stmt* s) {
    LinkStatsSample l;
    int c = 0;
    l.t = sqlite3_column_double(s, c++);
    l.src = sqlite3_column_int(s, c++);
    l.dst = sqlite3_column_int(s, c++);
    l.sent = U64(s, c++);
    l.delivered = U64(s, c++);
    l.dropped = U64(s, c++);
    l.in_flight = U64(s, c++);
    l.unintended_gaps = U64(s, c++);
    l.delay_mean = sqlite3_column_double(s, c++);
    l.delay_p50 = sqlite3_column_double(s, c++);
    l.delay_p99 = sqlite3_column_double(s, c++);
    l.delay_max = sqlite3_column_double(s, c++);
    const nlohmann::json reasons = nlohmann::json::parse(Text(s, c++), nullptr, false);
    if (reasons.is_object()) {
      for (const auto& [k, v] : reasons.items()) l.dropped_by_reason[k] = v.get<std::uint64_t>();
    }
    l.profile = Text(s, c++);
    rec.link_stats.push_back(std::move(l));
  });
  bool has_medium = false;  // recordings made before medium_stats have no such table
  each("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'medium'",
       [&](sqlite3_stmt* /*row*/) { has_medium = true; });
  if (has_medium) {
    each("SELECT t, record FROM medium", [&](sqlite3_stmt* s) {
      try {
        rec.medium.medium = MediumFromJson(nlohmann::json::parse(Text(s, 1)));
        rec.medium.t = sqlite3_column_double(s, 0);
      } catch (const nlohmann::json::exception& e) {
        throw RecordingError(path + ": table medium: " + e.what());
      }
    });
  }
  each(
      "SELECT t, kind, text, link, from_profile, to_profile, t_end, issuer FROM events "
      "ORDER BY t",
      [&](sqlite3_stmt* s) {
        RunEvent e;
        e.t = sqlite3_column_double(s, 0);
        e.kind = Text(s, 1);
        e.text = Text(s, 2);
        e.link = Text(s, 3);
        e.from = Text(s, 4);
        e.to = Text(s, 5);
        if (sqlite3_column_type(s, 6) != SQLITE_NULL) e.t_end = sqlite3_column_double(s, 6);
        e.issuer = Text(s, 7);
        rec.events.push_back(std::move(e));
      });
  return rec;
}

namespace {

/// The sample of `samples` (time order) nearest to t, if it is within half a period.
const VehicleTruth* NearestSample(const std::vector<const VehicleTruth*>& samples, double t,
                                  double period) {
  const auto after = std::lower_bound(samples.begin(), samples.end(), t,
                                      [](const VehicleTruth* v, double tt) { return v->t < tt; });
  const VehicleTruth* best = nullptr;
  if (after != samples.end()) best = *after;
  if (after != samples.begin()) {
    const VehicleTruth* before = *(after - 1);
    if (best == nullptr || t - before->t < best->t - t) best = before;
  }
  if (best == nullptr || std::abs(best->t - t) > 0.5 * period + 1e-9) return nullptr;
  return best;
}

TruthRow ToTruthRow(const VehicleTruth& v) {
  TruthRow r;
  r.p_N = v.eta.head<3>();
  r.euler = v.eta.tail<3>();
  r.nu = v.nu;
  r.u = v.tau;
  r.p_desired = v.p_desired;
  r.p_estimate = v.p_estimate;
  r.u_delivered = v.tau_delivered;
  r.info_age_s = std::max(0.0, v.info_age_s);
  r.valid = true;
  return r;
}

LinkRecord ToLinkRecord(const LinkStatsSample& l) {
  LinkRecord lr;
  lr.src = l.src;
  lr.dst = l.dst;
  lr.counters.sent = l.sent;
  lr.counters.delivered = l.delivered;
  lr.counters.dropped = l.dropped;
  lr.counters.in_flight = l.in_flight;
  lr.counters.dropped_by_reason = l.dropped_by_reason;
  lr.unintended_gaps = l.unintended_gaps;
  lr.delay_mean_s = l.delay_mean;
  lr.delay_p50_s = l.delay_p50;
  lr.delay_p99_s = l.delay_p99;
  lr.delay_max_s = l.delay_max;
  return lr;
}

}  // namespace

RunRecord ToRunRecord(const Recording& rec, const Scenario& scenario, double record_hz) {
  RunRecord out;
  out.mode = "distributed";
  for (const auto& v : scenario.vehicles) out.ids.push_back(v.id);
  const auto end_reason = rec.meta.find("end_reason");
  out.complete = end_reason != rec.meta.end() && end_reason->second == "duration";
  if (!rec.complete()) out.failure = "the recording was not closed (monitor killed?)";

  // Per vehicle, its samples in time order.
  // Only samples within the run's duration (plus a second) size the table: one stray time
  // stamp (a recording made before the monitor validated truth) must not make it unbounded.
  double duration = scenario.duration_s;
  if (const auto d = rec.meta.find("duration_s"); d != rec.meta.end()) {
    const double v = std::strtod(d->second.c_str(), nullptr);
    if (std::isfinite(v) && v > 0.0) duration = v;
  }
  const double t_cap = duration + 1.0;
  std::map<int, std::vector<const VehicleTruth*>> by_id;
  double t_end = 0.0;
  for (const auto& v : rec.truth) {
    if (!(v.t >= 0.0 && v.t <= t_cap)) continue;
    by_id[v.id].push_back(&v);
    t_end = std::max(t_end, v.t);
  }
  const double period = 1.0 / record_hz;
  const auto n = static_cast<std::size_t>(std::floor(t_end * record_hz + 1e-9)) + 1;
  out.t.reserve(n);
  out.rows.reserve(n);
  for (std::size_t k = 0; k < n && !rec.truth.empty(); ++k) {
    const double t = static_cast<double>(k) * period;
    std::vector<TruthRow> row(out.ids.size());
    for (std::size_t i = 0; i < out.ids.size(); ++i) {
      const auto it = by_id.find(out.ids[i]);
      if (it == by_id.end()) continue;
      if (const VehicleTruth* best = NearestSample(it->second, t, period)) {
        row[i] = ToTruthRow(*best);
      }
    }
    out.t.push_back(t);
    out.rows.push_back(std::move(row));
  }

  std::map<std::pair<int, int>, const LinkStatsSample*> last;
  for (const auto& l : rec.link_stats) last[{l.src, l.dst}] = &l;
  for (const auto& [key, l] : last) out.links.push_back(ToLinkRecord(*l));
  out.medium = rec.medium.medium;
  out.events = rec.events;
  std::uint64_t overruns = 0;
  for (const auto& [id, samples] : by_id) overruns += samples.back()->overruns;
  out.numbers["overruns"] = static_cast<double>(overruns);
  out.numbers["truth_samples"] = static_cast<double>(rec.truth.size());
  return out;
}

}  // namespace auvsim
