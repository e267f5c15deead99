// Soak schedule and threshold files, on the strict reader (see soak.hpp).
#include <string>
#include <vector>

#include "common/base/yaml_reader.hpp"
#include "common/experiments/soak.hpp"

namespace auvsim {
namespace {

using yaml::Ctx;
using yaml::Field;
using yaml::MapView;

void ReadStep(Ctx& ctx, const YAML::Node& node, const std::string& path, SoakSchedule* s) {
  MapView m(ctx, node, path, {"profile", "duration_s"});
  if (!m.valid()) return;
  SoakSchedule::Step step;
  const bool ok = Field<std::string>(m, "profile", &step.profile, true) &
                  Field<double>(m, "duration_s", &step.duration_s, true, yaml::kPositive);
  if (ok && step.profile.empty()) {
    ctx.AddAt(m.Path("profile"), "must name a profile");
  } else if (ok) {
    s->cycle.push_back(step);
  }
  m.Finish();
}

/// {default: m, <profile>: m}, every value >= 0, `default` required.
void ReadBudget(MapView& parent, const char* key, std::map<std::string, double>* out) {
  const auto node = parent.Get(key);
  if (!node) return;
  Ctx& ctx = parent.ctx();
  const std::string path = parent.Path(key);
  if (!node->IsMap()) {
    ctx.Add(node->Mark(), path, "expected {default: m, <profile>: m}, got " + yaml::KindOf(*node));
    return;
  }
  std::vector<std::string> names;
  for (auto it = node->begin(); it != node->end(); ++it) {
    if (it->first.IsScalar()) names.push_back(it->first.Scalar());
  }
  MapView m(ctx, *node, path, names);  // any profile name; duplicates still reported
  std::map<std::string, double> budget;
  for (const auto& name : names) {
    double v = 0.0;
    if (Field<double>(m, name, &v, false, yaml::kNonNegative)) budget[name] = v;
  }
  if (budget.count("default") == 0 && !m.Has("default")) {
    ctx.AddAt(path, "needs a 'default' budget (used for profiles not listed)");
  }
  m.Finish();
  if (!budget.empty()) *out = budget;
}

void ThrowIfAny(std::vector<ConfigIssue> issues) {
  if (!issues.empty()) throw ConfigError(std::move(issues));
}

}  // namespace

SoakSchedule LoadSoakSchedule(const std::string& path) {
  std::vector<ConfigIssue> issues;
  Ctx ctx{path, &issues, {}};
  SoakSchedule s;
  if (const auto root = yaml::LoadFile(ctx, path)) {
    MapView m(ctx, *root, "", {"start_s", "cycle"});
    if (m.valid()) {
      Field<double>(m, "start_s", &s.start_s, false, yaml::kNonNegative);
      if (const auto cycle = yaml::ListField(m, "cycle", "{profile, duration_s}", true, true)) {
        for (std::size_t i = 0; i < cycle->size(); ++i) {
          ReadStep(ctx, (*cycle)[i], yaml::Index("cycle", i), &s);
        }
      }
      m.Finish();
    }
  }
  ThrowIfAny(std::move(issues));
  return s;
}

SoakThresholds LoadSoakThresholds(const std::string& path) {
  std::vector<ConfigIssue> issues;
  Ctx ctx{path, &issues, {}};
  SoakThresholds t;
  if (const auto root = yaml::LoadFile(ctx, path)) {
    MapView m(ctx, *root, "",
              {"phase_rms_m", "phase_max_m", "recovery_time_s", "unintended_losses",
               "deadline_miss_rate", "processes_died", "memory_growth_kb_per_hour"});
    if (m.valid()) {
      ReadBudget(m, "phase_rms_m", &t.phase_rms_m);
      ReadBudget(m, "phase_max_m", &t.phase_max_m);
      Field<double>(m, "recovery_time_s", &t.recovery_time_s, false, yaml::kNonNegative);
      Field<std::uint64_t>(m, "unintended_losses", &t.unintended_losses, false);
      Field<double>(m, "deadline_miss_rate", &t.deadline_miss_rate, false, yaml::kUnitClosed);
      Field<int>(m, "processes_died", &t.processes_died, false, yaml::IntRange(0));
      Field<double>(m, "memory_growth_kb_per_hour", &t.memory_growth_kb_per_hour, false,
                    yaml::kNonNegative);
      m.Finish();
    }
  }
  ThrowIfAny(std::move(issues));
  return t;
}

}  // namespace auvsim
