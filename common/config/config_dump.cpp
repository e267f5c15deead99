// The scenario written out through its schema (config_schema.hpp): the dump that LoadScenario
// reads back to the same Scenario, the key-by-key comparison of two scenarios, and the key table
// of the docs.
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "common/config/config_detail.hpp"
#include "common/config/config_schema.hpp"

namespace auvsim {
using namespace config_detail;  // NOLINT(google-build-using-namespace): internal names

std::string DumpScenario(const Scenario& s) {
  YAML::Emitter out;
  out << YAML::Comment("Resolved scenario (every default filled in; vehicle inline).");
  out << YAML::Newline;
  if (!s.source_file.empty())
    out << YAML::Comment("source_file: " + s.source_file) << YAML::Newline;
  if (!s.vehicle_file.empty()) {
    out << YAML::Comment("vehicle_file: " + s.vehicle_file) << YAML::Newline;
  }
  out << YAML::BeginMap;
  WriteKeys(out, ScenarioBlock(), s);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

namespace {

std::vector<std::string> Lines(const Differences& diffs) {
  std::vector<std::string> lines;
  lines.reserve(diffs.size());
  for (const auto& d : diffs) lines.push_back(d.path + ": " + d.a + " != " + d.b);
  return lines;
}

/// A Markdown cell: a '|' would end it.
std::string Cell(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '|' && (out.empty() || out.back() != '\\')) out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

std::vector<std::string> ScenarioDifferences(const Scenario& a, const Scenario& b) {
  Differences diffs;
  DiffKeys(ScenarioBlock(), a, b, "", diffs);
  return Lines(diffs);
}

std::vector<std::string> ScenarioKeysOffDefault(const Scenario& s) {
  Differences diffs;
  OffDefaultKeys(ScenarioBlock(), s, "", diffs);
  std::vector<std::string> paths;
  paths.reserve(diffs.size());
  for (const auto& d : diffs) paths.push_back(d.path);
  return paths;
}

std::vector<std::string> ScenarioKeyPaths() {
  std::vector<DocRow> rows;
  DocKeys(ScenarioBlock(), "", rows);
  std::vector<std::string> paths;
  paths.reserve(rows.size());
  for (const auto& r : rows) paths.push_back(r.key);
  return paths;
}

std::string ScenarioKeyTable() {
  std::vector<DocRow> rows;
  DocKeys(ScenarioBlock(), "", rows);
  std::string table = "| key | type | default | meaning |\n| --- | --- | --- | --- |\n";
  for (const auto& r : rows) {
    table += "| `" + r.key + "` | " + Cell(r.type) + " | " + Cell(r.fallback) + " | " +
             Cell(r.doc) + " |\n";
  }
  return table;
}

}  // namespace auvsim
