#include "apps/regress.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <tuple>
#include <sstream>

#include <nlohmann/json.hpp>

#include "apps/tasks.h"
#include "core/atomic_file.h"
#include "core/check.h"

namespace kinsim::harness {

namespace fs = std::filesystem;
using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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
                              key == "direction" || key == "tolerance" || key == "seeds" || key == "note",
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
    KINSIM_THROW_UNLESS(e.contains("seeds") && e["seeds"].is_array() && !e["seeds"].empty(), where,
                        ".seeds: expected a list of each seed's value (null where undefined); a baseline from before "
                        "per-seed gating is rewritten by kinsim regress --update");
    for (size_t k = 0; k < e["seeds"].size(); ++k) {
      const json& v = e["seeds"][k];
      KINSIM_THROW_UNLESS(v.is_null() || (v.is_number() && std::isfinite(v.get<double>())), where, ".seeds[", k,
                          "]: expected a finite number or null");
      b.seeds.push_back(v.is_null() ? kNaN : v.get<double>());
    }
    if (e.contains("note")) b.note = str("note");
    out.push_back(std::move(b));
  }
  return out;
}

std::string BaselineToJson(const std::vector<BaselineEntry>& entries) {
  json j = json::array();
  for (const auto& e : entries) {
    json seeds = json::array();
    for (double v : e.seeds) seeds.push_back(std::isfinite(v) ? json(v) : json());
    j.push_back({{"scenario", e.scenario},
                 {"algorithm", e.algorithm},
                 {"metric", e.metric},
                 {"value", e.value},
                 {"direction", e.direction == metrics::Direction::kLower ? "lower" : "higher"},
                 {"tolerance", e.tolerance},
                 {"seeds", seeds}});
    if (!e.note.empty()) j.back()["note"] = e.note;
  }
  return j.dump(1) + "\n";
}

namespace {

/// Each seed's value of every metric of each (scenario, algorithm), NaN where undefined.
using SeedValues = std::map<std::tuple<std::string, std::string, std::string>, std::vector<double>>;
SeedValues ValuesBySeed(const reports::Report& report) {
  SeedValues out;
  for (const auto& r : report.results)
    for (const auto& [k, v] : r.metrics) {
      auto& list = out[{r.scenario, r.algorithm, k}];
      if (list.size() < static_cast<size_t>(report.seeds)) list.resize(report.seeds, kNaN);
      if (r.seed_index >= 0 && r.seed_index < report.seeds) list[r.seed_index] = v;
    }
  return out;
}

double MeanDefined(const std::vector<double>& v, int* n) {
  double sum = 0;
  *n = 0;
  for (double x : v)
    if (std::isfinite(x)) sum += x, ++*n;
  return *n ? sum / *n : kNaN;
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

double DriftTolerance(const std::vector<double>& seeds) {
  double largest = 0;
  for (double v : seeds)
    if (std::isfinite(v)) largest = std::max(largest, std::abs(v));
  return kRelativeDrift * largest + kAbsoluteDrift;
}

bool AtItsFloor(const BaselineEntry& e) {
  if (e.direction != metrics::Direction::kHigher) return false;
  const TaskSpec* task = FindTaskSpec(e.algorithm.substr(0, e.algorithm.find('.')));  // a variant's name starts with its task
  const MetricSpec* spec = task ? FindMetric(*task, e.metric) : nullptr;
  return spec && e.value <= spec->floor + e.tolerance;
}

std::vector<BaselineEntry> BaselineFromReport(const reports::Report& report) {
  std::vector<BaselineEntry> out;
  const SeedValues values = ValuesBySeed(report);
  std::map<std::pair<std::string, std::string>, std::string> task_of;
  for (const auto& r : report.results) task_of[{r.scenario, r.algorithm}] = r.task;
  for (const auto& [key, seeds] : values) {
    const auto& [scenario, algorithm, metric] = key;
    const MetricSpec& m = MetricOf(task_of.at({scenario, algorithm}), metric);
    int n = 0;
    const double mean = MeanDefined(seeds, &n);
    if (!m.gated || n == 0) continue;
    BaselineEntry e{scenario, algorithm, metric, mean, m.direction, DriftTolerance(seeds), seeds, ""};
    if (!AtItsFloor(e)) out.push_back(std::move(e));  // a value that cannot get worse gates nothing
  }
  return out;
}

int WidenBySpread(std::vector<BaselineEntry>* entries, const reports::Report& other, const std::string& label) {
  const SeedValues values = ValuesBySeed(other);
  int widened = 0;
  for (BaselineEntry& e : *entries) {
    KINSIM_THROW_UNLESS(other.seeds == static_cast<int>(e.seeds.size()), label, ": ", other.seeds,
                        " seeds, the baseline ", e.seeds.size());
    const auto it = values.find({e.scenario, e.algorithm, e.metric});
    KINSIM_THROW_UNLESS(it != values.end(), label, ": no ", e.algorithm, " ", e.metric, " on ", e.scenario);
    double spread = 0;
    for (size_t k = 0; k < e.seeds.size(); ++k) {
      const double there = it->second[k];
      KINSIM_THROW_UNLESS(std::isfinite(there) == std::isfinite(e.seeds[k]), label, ": ", e.scenario, " ", e.algorithm,
                          " ", e.metric, " seed ", k + 1, " has ", std::isfinite(there) ? "a value" : "no value",
                          " and here ", std::isfinite(e.seeds[k]) ? "one" : "none",
                          " (coverage that depends on the build cannot be gated across builds)");
      if (std::isfinite(there)) spread = std::max(spread, std::abs(there - e.seeds[k]));
    }
    if (spread <= e.tolerance) continue;
    e.tolerance = DriftTolerance(e.seeds) + 2 * spread;
    e.note = "tolerance: the drift plus twice the spread " + Num(spread) + " measured against " + label;
    ++widened;
  }
  return widened;
}

std::vector<Verdict> Compare(const std::vector<BaselineEntry>& baseline, const reports::Report& report) {
  const SeedValues values = ValuesBySeed(report);
  std::map<std::pair<std::string, std::string>, std::string> task_of;
  for (const auto& r : report.results) task_of[{r.scenario, r.algorithm}] = r.task;
  std::vector<Verdict> out;
  for (const auto& b : baseline) {
    Verdict v;
    v.entry = b;
    v.kind = Verdict::Kind::kMissing;
    const auto task = task_of.find({b.scenario, b.algorithm});
    if (task == task_of.end()) {
      v.why = "the run has no " + b.algorithm + " on " + b.scenario;
      out.push_back(v);
      continue;
    }
    // The baseline's direction is the spec's (a hand-edited file cannot turn a metric round).
    const MetricSpec* spec = FindMetric(TaskSpecOf(task->second), b.metric);
    KINSIM_THROW_UNLESS(spec, "baseline ", b.scenario, " ", b.algorithm, ": '", b.metric, "' is not a metric of task ",
                        task->second, " (kinsim list metrics)");
    KINSIM_THROW_UNLESS(spec->gated, "baseline ", b.scenario, " ", b.algorithm, ": '", b.metric,
                        "' is not gated (kinsim list metrics); remove it or run --update");
    KINSIM_THROW_UNLESS(spec->direction == b.direction, "baseline ", b.scenario, " ", b.algorithm, " ", b.metric,
                        ": direction '", b.direction == metrics::Direction::kLower ? "lower" : "higher",
                        "' disagrees with the metric's spec (kinsim list metrics)");
    const auto it = values.find({b.scenario, b.algorithm, b.metric});
    const std::vector<double> none;
    const std::vector<double>& now = it == values.end() ? none : it->second;
    int n = 0;
    v.now = MeanDefined(now, &n);
    v.delta = v.now - b.value;
    v.worst = -std::numeric_limits<double>::infinity();
    bool lost = false, improved = false;
    for (size_t k = 0; k < b.seeds.size(); ++k) {
      if (!std::isfinite(b.seeds[k])) continue;
      if (k >= now.size() || !std::isfinite(now[k])) {  // coverage dropped
        lost = true;
        v.why = "seed " + std::to_string(k + 1) + " of " + std::to_string(b.seeds.size()) + " no longer has a value";
        continue;
      }
      const double change = now[k] - b.seeds[k];
      const double worse = b.direction == metrics::Direction::kLower ? change : -change;
      improved |= -worse > b.tolerance;
      if (worse > v.worst) {
        v.worst = worse;
        if (!lost && worse > b.tolerance)
          v.why = "seed " + std::to_string(k + 1) + ": " + Num(b.seeds[k]) + " -> " + Num(now[k]);
      }
    }
    v.kind = lost ? Verdict::Kind::kMissing
                  : v.worst > b.tolerance ? Verdict::Kind::kRegressed
                                          : improved ? Verdict::Kind::kImproved : Verdict::Kind::kOk;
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
}  // namespace

int Regress(const RegressOptions& options, const algorithms::Registry& registry) {
  KINSIM_THROW_UNLESS(options.spread_from.empty() || options.update, "--spread-from is for --update");
  std::vector<BaselineEntry> baseline;
  std::error_code ec;
  if (!options.update) {  // --update rewrites it, whatever it held
    KINSIM_THROW_UNLESS(fs::exists(options.baseline, ec), "--baseline '", options.baseline.string(),
                        "': no such file (create it with --update)");
    baseline = LoadBaseline(options.baseline);
    for (const auto& b : baseline)
      KINSIM_THROW_UNLESS(static_cast<int>(b.seeds.size()) == options.run.seeds, options.baseline.string(), ": ",
                          b.scenario, " ", b.algorithm, " ", b.metric, " has ", b.seeds.size(),
                          " seeds and the run ", options.run.seeds, " (--seeds ", b.seeds.size(), ")");
  }
  std::vector<std::pair<reports::Report, std::string>> others;  // read before the run: bad input costs nothing
  for (const fs::path& file : options.spread_from) {
    KINSIM_THROW_UNLESS(fs::is_regular_file(file, ec), "--spread-from '", file.string(), "': no such file");
    reports::Report other = reports::FromJson(ReadFile(file), file.string());
    const std::string label = other.machine.empty() ? file.string() : other.machine;
    others.emplace_back(std::move(other), label);
    KINSIM_THROW_UNLESS(others.back().first.seeds == options.run.seeds, file.string(), ": ",
                        others.back().first.seeds, " seeds, the run ", options.run.seeds);
  }
  if (options.update) CheckWritableDir(fs::absolute(options.baseline).parent_path(), "--baseline");
  const reports::Report report = RunAndWrite(options.run, registry);

  if (options.update) {
    auto entries = BaselineFromReport(report);
    int widened = 0;
    for (const auto& [other, label] : others) widened += WidenBySpread(&entries, other, label);
    WriteFileAtomic(options.baseline, BaselineToJson(entries));
    size_t floor = 0;
    std::vector<double> relative;  // tolerance / value, where the value is not ~0
    for (const auto& e : entries) {
      floor += AtItsFloor(e);
      if (std::abs(e.value) > 1e-6) relative.push_back(e.tolerance / std::abs(e.value));
    }
    std::sort(relative.begin(), relative.end());
    const double median = relative.empty() ? kNaN : relative[relative.size() / 2];
    const double largest = relative.empty() ? kNaN : relative.back();
    std::printf("baseline %s: %zu entries from %d seed(s), of which %zu can regress (the others are at their floor: "
                "0, higher is better); metrics at their floor on every seed are left out, since they cannot "
                "regress; %d tolerances widened by the spread across builds; tolerance / value (|value| > 1e-6): "
                "median %s, largest %s\n",
                options.baseline.c_str(), entries.size(), report.seeds, entries.size() - floor, widened,
                Num(median).c_str(), Num(largest).c_str());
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
  int regressions = 0, improvements = 0, floor = 0;
  std::vector<reports::Check> checks;
  for (const auto& v : verdicts) {
    const bool missing = v.kind == Verdict::Kind::kMissing;
    std::snprintf(line, sizeof line, "%-14s %-26s %-20s %12s %12s %12s %12s  %s\n", v.entry.scenario.c_str(),
                  v.entry.algorithm.c_str(), v.entry.metric.c_str(), Num(v.entry.value).c_str(),
                  missing ? "-" : Num(v.now).c_str(), missing ? "-" : Num(v.delta).c_str(),
                  Num(v.entry.tolerance).c_str(), KindName(v.kind));
    table << line;
    if (v.kind != Verdict::Kind::kOk && !v.why.empty()) table << "    " << v.why << "\n";
    const bool bad = v.kind == Verdict::Kind::kRegressed || missing;
    regressions += bad;
    improvements += v.kind == Verdict::Kind::kImproved;
    if (v.kind != Verdict::Kind::kOk)
      md << "| " << v.entry.scenario << " | " << v.entry.algorithm << " | " << v.entry.metric << " | "
         << Num(v.entry.value) << " | " << (missing ? "-" : Num(v.now)) << " | " << (missing ? "-" : Num(v.delta))
         << " | " << Num(v.entry.tolerance) << " | " << (bad ? "**" : "") << KindName(v.kind) << (bad ? "**" : "")
         << (v.why.empty() ? "" : " (" + v.why + ")") << " |\n";
    checks.push_back({v.entry.scenario + "." + v.entry.algorithm, v.entry.metric, bad,
                      std::string(KindName(v.kind)) + ": baseline " + Num(v.entry.value) + ", now " +
                          (missing ? "missing" : Num(v.now)) + ", tolerance " + Num(v.entry.tolerance) +
                          (v.why.empty() ? "" : "; " + v.why)});
    floor += AtItsFloor(v.entry);
  }
  md << "\n" << verdicts.size() << " gated metrics: " << regressions << " regressed, " << improvements
     << " improved beyond tolerance (tighten the baseline with --update), "
     << verdicts.size() - regressions - improvements << " within tolerance. Each seed's value is gated, within "
     << kRelativeDrift << " of it plus " << kAbsoluteDrift << " (reruns reproduce every number), or as its note "
     << "says where another build's spread was measured wider; " << floor
     << " entries are at their floor (0, higher is better) and can only improve.\n";
  std::fputs(table.str().c_str(), stdout);
  std::printf("%zu gated metrics: %d regressed, %d improved beyond tolerance, %zu within tolerance\n", verdicts.size(),
              regressions, improvements, verdicts.size() - regressions - improvements);
  WriteFileAtomic(options.run.out / "regress.md", md.str());
  WriteFileAtomic(options.run.out / "junit.xml", reports::ToJunit(options.run.suite, checks, report.wall_ms / 1000));
  return regressions > 0 ? 1 : 0;
}

}  // namespace kinsim::harness
