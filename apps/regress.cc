#include "apps/regress.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "apps/tasks.h"
#include "core/atomic_file.h"
#include "core/check.h"

namespace kinsim::harness {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<BaselineEntry> LoadBaseline(const fs::path& file) {
  const std::string text = ReadFile(file);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(file.string() + ": not valid JSON (" + e.what() + ")");
  }
  KINSIM_THROW_UNLESS(j.is_array(), file.string(), ": a baseline is a JSON list of entries");
  std::vector<BaselineEntry> out;
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string where = file.string() + ": [" + std::to_string(i) + "]";
    const json& e = j[i];
    KINSIM_THROW_UNLESS(e.is_object(), where, ": expected an object");
    for (const auto& [key, value] : e.items())
      KINSIM_THROW_UNLESS(key == "scenario" || key == "algorithm" || key == "metric" || key == "value" ||
                              key == "direction" || key == "tolerance",
                          where, ": unknown key '", key, "'");
    const auto str = [&](const char* k) {
      KINSIM_THROW_UNLESS(e.contains(k) && e[k].is_string() && !e[k].get<std::string>().empty(), where, ".", k,
                          ": expected a non-empty string");
      return e[k].get<std::string>();
    };
    const auto num = [&](const char* k) {
      KINSIM_THROW_UNLESS(e.contains(k) && e[k].is_number() && std::isfinite(e[k].get<double>()), where, ".", k,
                          ": expected a finite number");
      return e[k].get<double>();
    };
    BaselineEntry b;
    b.scenario = str("scenario");
    b.algorithm = str("algorithm");
    b.metric = str("metric");
    b.value = num("value");
    b.tolerance = num("tolerance");
    KINSIM_THROW_UNLESS(b.tolerance >= 0, where, ".tolerance: ", b.tolerance, " must be >= 0");
    const std::string dir = str("direction");
    KINSIM_THROW_UNLESS(dir == "lower" || dir == "higher", where, ".direction: '", dir, "' must be lower or higher");
    b.direction = dir == "lower" ? metrics::Direction::kLower : metrics::Direction::kHigher;
    out.push_back(std::move(b));
  }
  return out;
}

std::string BaselineToJson(const std::vector<BaselineEntry>& entries) {
  json j = json::array();
  for (const auto& e : entries)
    j.push_back({{"scenario", e.scenario},
                 {"algorithm", e.algorithm},
                 {"metric", e.metric},
                 {"value", e.value},
                 {"direction", e.direction == metrics::Direction::kLower ? "lower" : "higher"},
                 {"tolerance", e.tolerance}});
  return j.dump(1) + "\n";
}

std::vector<BaselineEntry> BaselineFromReport(const reports::Report& report) {
  std::vector<BaselineEntry> out;
  for (const auto& a : reports::Aggregates(report))
    for (const auto& [k, s] : a.metrics) {
      const MetricSpec& m = MetricOf(a.task, k);
      if (!m.gated || s.n == 0) continue;
      const double tolerance = std::max(3.0 * s.std, 1e-3 * std::abs(s.mean) + 1e-6);
      out.push_back({a.scenario, a.algorithm, k, s.mean, m.direction, tolerance});
    }
  return out;
}

std::vector<Verdict> Compare(const std::vector<BaselineEntry>& baseline, const reports::Report& report) {
  const auto aggregates = reports::Aggregates(report);
  std::vector<Verdict> out;
  for (const auto& b : baseline) {
    Verdict v;
    v.entry = b;
    v.kind = Verdict::Kind::kMissing;
    for (const auto& a : aggregates) {
      if (a.scenario != b.scenario || a.algorithm != b.algorithm) continue;
      // The baseline's direction is the spec's (a hand-edited file cannot turn a metric round).
      const MetricSpec* spec = FindMetric(TaskSpecOf(a.task), b.metric);
      KINSIM_THROW_UNLESS(spec, "baseline ", b.scenario, " ", b.algorithm, ": '", b.metric, "' is not a metric of task ",
                          a.task, " (kinsim list metrics)");
      KINSIM_THROW_UNLESS(spec->gated, "baseline ", b.scenario, " ", b.algorithm, ": '", b.metric,
                          "' is not gated (kinsim list metrics); remove it or run --update");
      KINSIM_THROW_UNLESS(spec->direction == b.direction, "baseline ", b.scenario, " ", b.algorithm, " ", b.metric,
                          ": direction '", b.direction == metrics::Direction::kLower ? "lower" : "higher",
                          "' disagrees with the metric's spec (kinsim list metrics)");
      const auto it = a.metrics.find(b.metric);
      if (it == a.metrics.end() || it->second.n == 0) break;
      v.now = it->second.mean;
      v.delta = v.now - b.value;
      const double worse = b.direction == metrics::Direction::kLower ? v.delta : -v.delta;
      v.kind = worse > b.tolerance ? Verdict::Kind::kRegressed
                                   : (-worse > b.tolerance ? Verdict::Kind::kImproved : Verdict::Kind::kOk);
      break;
    }
    out.push_back(v);
  }
  return out;
}

namespace {
const char* KindName(Verdict::Kind k) {
  switch (k) {
    case Verdict::Kind::kOk: return "ok";
    case Verdict::Kind::kRegressed: return "REGRESSED";
    case Verdict::Kind::kImproved: return "improved";
    case Verdict::Kind::kMissing: return "MISSING";
  }
  return "?";
}
std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
}  // namespace

int Regress(const RegressOptions& options, const algorithms::Registry& registry) {
  std::vector<BaselineEntry> baseline;
  std::error_code ec;
  if (!options.update || fs::exists(options.baseline, ec)) {
    KINSIM_THROW_UNLESS(fs::exists(options.baseline, ec), "--baseline '", options.baseline.string(),
                        "': no such file (create it with --update)");
    baseline = LoadBaseline(options.baseline);
  }
  if (options.update) CheckWritableDir(fs::absolute(options.baseline).parent_path(), "--baseline");
  const reports::Report report = RunAndWrite(options.run, registry);

  if (options.update) {
    const auto entries = BaselineFromReport(report);
    WriteFileAtomic(options.baseline, BaselineToJson(entries));
    std::printf("baseline %s: %zu entries from %d seed(s)\n", options.baseline.c_str(), entries.size(), report.seeds);
    return 0;
  }

  const auto verdicts = Compare(baseline, report);
  std::ostringstream table, md;
  char line[512];
  std::snprintf(line, sizeof line, "%-14s %-26s %-20s %12s %12s %12s %12s  %s\n", "scenario", "algorithm", "metric",
                "baseline", "now", "delta", "tolerance", "verdict");
  table << line;
  md << "# Regression check: " << options.run.suite << "\n\n| scenario | algorithm | metric | baseline | now | delta | "
        "tolerance | verdict |\n|---|---|---|---:|---:|---:|---:|---|\n";
  int regressions = 0, improvements = 0;
  std::vector<reports::Check> checks;
  for (const auto& v : verdicts) {
    const bool missing = v.kind == Verdict::Kind::kMissing;
    std::snprintf(line, sizeof line, "%-14s %-26s %-20s %12s %12s %12s %12s  %s\n", v.entry.scenario.c_str(),
                  v.entry.algorithm.c_str(), v.entry.metric.c_str(), Num(v.entry.value).c_str(),
                  missing ? "-" : Num(v.now).c_str(), missing ? "-" : Num(v.delta).c_str(),
                  Num(v.entry.tolerance).c_str(), KindName(v.kind));
    table << line;
    const bool bad = v.kind == Verdict::Kind::kRegressed || missing;
    regressions += bad;
    improvements += v.kind == Verdict::Kind::kImproved;
    if (v.kind != Verdict::Kind::kOk)
      md << "| " << v.entry.scenario << " | " << v.entry.algorithm << " | " << v.entry.metric << " | "
         << Num(v.entry.value) << " | " << (missing ? "-" : Num(v.now)) << " | " << (missing ? "-" : Num(v.delta))
         << " | " << Num(v.entry.tolerance) << " | " << (bad ? "**" : "") << KindName(v.kind) << (bad ? "**" : "")
         << " |\n";
    checks.push_back({v.entry.scenario + "." + v.entry.algorithm, v.entry.metric, bad,
                      std::string(KindName(v.kind)) + ": baseline " + Num(v.entry.value) + ", now " +
                          (missing ? "missing" : Num(v.now)) + ", tolerance " + Num(v.entry.tolerance)});
  }
  md << "\n" << verdicts.size() << " gated metrics: " << regressions << " regressed, " << improvements
     << " improved beyond tolerance (tighten the baseline with --update), "
     << verdicts.size() - regressions - improvements << " within tolerance.\n";
  std::fputs(table.str().c_str(), stdout);
  std::printf("%zu gated metrics: %d regressed, %d improved beyond tolerance, %zu within tolerance\n", verdicts.size(),
              regressions, improvements, verdicts.size() - regressions - improvements);
  WriteFileAtomic(options.run.out / "regress.md", md.str());
  WriteFileAtomic(options.run.out / "junit.xml", reports::ToJunit(options.run.suite, checks, report.wall_ms / 1000));
  return regressions > 0 ? 1 : 0;
}

}  // namespace kinsim::harness
