// The run recording: one SQLite file (recording.sqlite) written durably by the formation
// monitor and read back by reports. No DDS here.
//
// Schema (all times sim s; SI units, radians):
//   truth(t, id, x, y, z, phi, theta, psi, u, v, w, p, q, r, tauX, tauM, tauN, xd, yd, zd,
//         ticks, overruns, worst_tick, accepted, stale, rejected, info_age, leader_id)
//   link_stats(t, src, dst, sent, delivered, dropped, in_flight, unintended_gaps,
//              delay_mean, delay_p50, delay_p99, delay_max, dropped_by_reason,  -- JSON object
//              profile)                                  -- the profile active on the link
//   link_events(src, dst, seq, t_tx, t_in, fate, reason, t_rx, t_out)
//                          -- one row per sample and link with the emulator's --event-log:
//                          -- fate delivered | duplicate | dropped; reason (dropped) as in
//                          -- link_stats; t_rx, t_out NULL when dropped; t_in NULL if unknown
//   events(t, kind, text, link, from_profile, to_profile, t_end, issuer)
//                          -- RunEvent (common/base/run_record.hpp): link_profile (a link's
//                          -- reported profile changed, at the report that first shows it),
//                          -- link_command (each seen), and kinds described by text alone
//   medium(id PRIMARY KEY, t, record)  -- a shared medium's counters (medium_stats): one row,
//                          -- the newest; record = JSON of MediumRecord (nodes, pairs)
//   meta(key PRIMARY KEY, value)  -- scenario, epoch, time_scale, domain, started_unix,
//                                 -- complete (0/1: closed cleanly), end_reason, t_end, ...
// Durability: WAL journal, synchronous=NORMAL, one transaction committed at least every
// second by the writer, so a SIGKILL loses at most the last second.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/base/messages.hpp"
#include "common/base/run_record.hpp"
#include "common/model/scenario.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace auvsim {

class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Everything in a recording, as read back.
struct Recording {
  std::map<std::string, std::string> meta;
  std::vector<VehicleTruth> truth;          // ordered by (t, id)
  std::vector<LinkStatsSample> link_stats;  // ordered by (t, src, dst)
  std::vector<RunEvent> events;             // ordered by t
  MediumStatsSample medium;                 // present: the run had a shared medium
  [[nodiscard]] bool complete() const;      // meta complete == "1"
};

/// Writes a recording. Not thread-safe: one thread owns it. Insert*/Commit count failures
/// instead of throwing once the file is open.
class RecordingWriter {
 public:
  /// Creates (or truncates) the file and its schema. Throws RecordingError.
  explicit RecordingWriter(const std::string& path);
  ~RecordingWriter();  // commits and closes
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  void SetMeta(const std::string& key, const std::string& value);
  void Insert(const VehicleTruth& v);
  void Insert(const LinkStatsSample& s);
  void Insert(const LinkEvent& e);
  /// Replaces the medium's counters with these (the newest report).
  void SetMedium(const MediumStatsSample& s);
  void Event(const RunEvent& e);
  /// An event described by its text alone (monitor_start, truth_gap, ...).
  void Event(double t, const std::string& kind, const std::string& text);
  /// Commits the open transaction and opens the next one.
  void Commit();
  void Close();

  [[nodiscard]] std::uint64_t failures() const { return failures_; }
  [[nodiscard]] std::uint64_t rows() const { return rows_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  void Exec(const char* sql);
  bool Step(sqlite3_stmt* stmt);

  std::string path_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* truth_ = nullptr;
  sqlite3_stmt* link_ = nullptr;
  sqlite3_stmt* event_ = nullptr;
  sqlite3_stmt* link_event_ = nullptr;
  sqlite3_stmt* meta_ = nullptr;
  sqlite3_stmt* medium_ = nullptr;
  std::uint64_t failures_ = 0;
  std::uint64_t rows_ = 0;
};

/// Reads a whole recording (also one left by a killed monitor). Throws RecordingError.
Recording ReadRecording(const std::string& path);

/// The per-sample link events of a recording (empty without --event-log), ordered by
/// (src, dst, t_in). Kept out of ReadRecording: an hour at 100 Hz is millions of rows.
std::vector<LinkEvent> ReadLinkEvents(const std::string& path);

/// The recording resampled to `record_hz` on t = k / record_hz, k = 0 .. t_end * record_hz
/// (each vehicle's sample nearest in time within half a period, else invalid), with the last
/// link counters and the events: what WriteRunDirectory (common/experiments/run_output.hpp) needs.
/// complete = the run reached its duration (meta end_reason == "duration").
RunRecord ToRunRecord(const Recording& rec, const Scenario& scenario, double record_hz);

}  // namespace auvsim
