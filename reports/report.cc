#include "reports/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/check.h"
#include "metrics/metrics.h"

namespace kinsim::reports {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string Format(double v) {
  if (!std::isfinite(v)) return "–";
  char buf[32];
  const double a = std::abs(v);
  if (a != 0 && (a < 1e-3 || a >= 1e5)) std::snprintf(buf, sizeof buf, "%.3e", v);
  else std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        if (static_cast<unsigned char>(c) >= 0x20 || c == '\n' || c == '\t') out += c;
    }
  }
  return out;
}

int ScenarioRank(const Report& r, const std::string& s) {
  const auto it = std::find(r.scenarios.begin(), r.scenarios.end(), s);
  return it == r.scenarios.end() ? static_cast<int>(r.scenarios.size()) : static_cast<int>(it - r.scenarios.begin());
}

/// Tasks in first-seen order, each with its metric keys (sorted) and aggregates.
struct TaskTable {
  std::string task;
  std::vector<std::string> keys;
  std::vector<const Aggregate*> rows;
};
std::vector<TaskTable> Tables(const std::vector<Aggregate>& aggregates) {
  std::vector<TaskTable> tables;
  for (const auto& a : aggregates) {
    auto it = std::find_if(tables.begin(), tables.end(), [&](const TaskTable& t) { return t.task == a.task; });
    if (it == tables.end()) it = tables.insert(tables.end(), TaskTable{a.task, {}, {}});
    it->rows.push_back(&a);
    for (const auto& [k, s] : a.metrics)
      if (std::find(it->keys.begin(), it->keys.end(), k) == it->keys.end()) it->keys.push_back(k);
  }
  for (auto& t : tables) std::sort(t.keys.begin(), t.keys.end());
  return tables;
}

/// Whether row `a` holds the best value of `key` among the rows of its scenario.
bool IsBest(const TaskTable& t, const Aggregate& a, const std::string& key, MetricInfoOf info) {
  const auto it = a.metrics.find(key);
  if (it == a.metrics.end() || it->second.n == 0) return false;
  const bool lower = info(t.task, key).direction == metrics::Direction::kLower;
  int rivals = 0;
  for (const Aggregate* b : t.rows) {
    if (b->scenario != a.scenario || b == &a) continue;
    const auto jt = b->metrics.find(key);
    if (jt == b->metrics.end() || jt->second.n == 0) continue;
    ++rivals;
    if (lower ? jt->second.mean < it->second.mean : jt->second.mean > it->second.mean) return false;
  }
  return rivals > 0;
}

std::string Cell(const Report& r, const Aggregate& a, const std::string& key) {
  const auto it = a.metrics.find(key);
  if (it == a.metrics.end() || it->second.n == 0) return "–";
  std::string s = Format(it->second.mean);
  if (r.seeds > 1 && it->second.n > 1) s += " ± " + Format(it->second.std);
  return s;
}

}  // namespace

std::vector<Aggregate> Aggregates(const Report& report) {
  std::vector<Aggregate> out;
  std::map<std::pair<std::string, std::string>, size_t> index;
  std::map<size_t, std::map<std::string, std::vector<double>>> values;
  std::map<size_t, std::vector<double>> times;
  for (const auto& r : report.results) {
    const auto key = std::make_pair(r.scenario, r.algorithm);
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, out.size()).first;
      out.push_back(Aggregate{r.scenario, r.algorithm, r.task, {}, 0});
    }
    for (const auto& [k, v] : r.metrics) {
      auto& list = values[it->second][k];
      if (std::isfinite(v)) list.push_back(v);
    }
    times[it->second].push_back(r.median_ms);
  }
  for (size_t i = 0; i < out.size(); ++i) {
    for (const auto& [k, list] : values[i]) {
      Stat s;
      s.n = static_cast<int>(list.size());
      for (double v : list) s.mean += v;
      if (s.n > 0) s.mean /= s.n;
      for (double v : list) s.std += (v - s.mean) * (v - s.mean);
      s.std = s.n > 1 ? std::sqrt(s.std / (s.n - 1)) : 0.0;
      out[i].metrics[k] = s;
    }
    double t = 0;
    for (double v : times[i]) t += v;
    out[i].median_ms = times[i].empty() ? 0 : t / times[i].size();
  }
  return out;
}

void SortResults(Report* report) {
  std::stable_sort(report->results.begin(), report->results.end(), [&](const Result& a, const Result& b) {
    const int ra = ScenarioRank(*report, a.scenario), rb = ScenarioRank(*report, b.scenario);
    if (ra != rb) return ra < rb;
    if (a.seed_index != b.seed_index) return a.seed_index < b.seed_index;
    return a.algorithm < b.algorithm;
  });
}

std::string ToJson(const Report& report) {
  json results = json::array();
  for (const auto& r : report.results) {
    json metrics = json::object(), params = json::object(), per_frame = json::object();
    for (const auto& [k, v] : r.metrics) metrics[k] = Number(v);
    for (const auto& [k, v] : r.params) {
      if (const auto* text = std::get_if<std::string>(&v))
        params[k] = *text;
      else
        params[k] = Number(std::get<double>(v));
    }
    for (const auto& [k, series] : r.per_frame) {
      json a = json::array();
      for (double v : series) a.push_back(Number(v));
      per_frame[k] = a;
    }
    json j = {{"scenario", r.scenario}, {"seed", r.seed},         {"seed_index", r.seed_index},
              {"algorithm", r.algorithm}, {"task", r.task},        {"params", params},
              {"metrics", metrics},     {"timing_ms", {{"median", Number(r.median_ms)}, {"p95", Number(r.p95_ms)}}},
              {"per_frame", per_frame}};
    if (!r.per_object.empty()) {
      json objects = json::object();
      for (const auto& [name, values] : r.per_object)
        for (const auto& [k, v] : values) objects[name][k] = Number(v);
      j["per_object"] = objects;
    }
    if (!r.error.empty()) j["error"] = r.error;
    results.push_back(j);
  }
  json aggregates = json::array();
  for (const auto& a : Aggregates(report)) {
    json m = json::object();
    for (const auto& [k, s] : a.metrics) m[k] = {{"mean", Number(s.mean)}, {"std", Number(s.std)}, {"n", s.n}};
    aggregates.push_back({{"scenario", a.scenario}, {"algorithm", a.algorithm}, {"task", a.task}, {"metrics", m}});
  }
  json figures = json::array();
  for (const auto& f : report.figures)
    figures.push_back({{"scenario", f.scenario}, {"caption", f.caption}, {"path", f.path}});
  json j = {{"kinsim_version", report.kinsim_version},
            {"git_sha", report.git_sha},
            {"machine", report.machine},
            {"suite", report.suite},
            {"scenarios", report.scenarios},
            {"inputs", report.inputs},
            {"seeds", report.seeds},
            {"shard", report.shard},
            {"results", results},
            {"aggregates", aggregates},
            {"figures", figures},
            {"timing_ms",
             {{"render", report.render_ms},
              {"algorithms", report.algorithms_ms},
              {"harness", report.harness_ms},
              {"wall", report.wall_ms}}},
            {"frames", report.frames}};
  return j.dump(1) + "\n";
}

namespace {
double ReadNumber(const json& j, const std::string& where) {
  if (j.is_null()) return std::nan("");
  KINSIM_THROW_UNLESS(j.is_number(), where, ": expected a number, got ", j.dump());
  return j.get<double>();
}
const json& Field(const json& j, const char* key, json::value_t type, const std::string& where) {
  KINSIM_THROW_UNLESS(j.is_object() && j.contains(key), where, ": missing '", key, "'");
  const json& v = j.at(key);
  const bool ok = v.type() == type || (type == json::value_t::number_float && v.is_number()) ||
                  (type == json::value_t::number_unsigned && v.is_number_integer() && v.get<int64_t>() >= 0);
  KINSIM_THROW_UNLESS(ok, where, ".", key, ": wrong type (", v.type_name(), ")");
  return v;
}
}  // namespace

Report FromJson(const std::string& text, const std::string& where) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(where + ": not valid JSON (" + e.what() + ")");
  }
  using T = json::value_t;
  Report r;
  r.kinsim_version = Field(j, "kinsim_version", T::string, where).get<std::string>();
  r.git_sha = Field(j, "git_sha", T::string, where).get<std::string>();
  if (j.contains("machine")) r.machine = Field(j, "machine", T::string, where).get<std::string>();
  r.suite = Field(j, "suite", T::string, where).get<std::string>();
  for (const auto& s : Field(j, "scenarios", T::array, where)) {
    KINSIM_THROW_UNLESS(s.is_string(), where, ".scenarios: expected strings");
    r.scenarios.push_back(s.get<std::string>());
  }
  if (j.contains("inputs")) {  // absent in reports from before it was recorded
    for (const auto& [scenario, list] : Field(j, "inputs", T::object, where).items()) {
      KINSIM_THROW_UNLESS(list.is_array(), where, ".inputs.", scenario, ": expected a list of strings");
      for (const auto& v : list) {
        KINSIM_THROW_UNLESS(v.is_string(), where, ".inputs.", scenario, ": expected a list of strings");
        r.inputs[scenario].push_back(v.get<std::string>());
      }
    }
  }
  r.seeds = Field(j, "seeds", T::number_unsigned, where).get<int>();
  r.shard = Field(j, "shard", T::string, where).get<std::string>();
  r.frames = Field(j, "frames", T::number_unsigned, where).get<int>();
  const json& timing = Field(j, "timing_ms", T::object, where);
  r.render_ms = ReadNumber(Field(timing, "render", T::number_float, where), where);
  r.algorithms_ms = ReadNumber(Field(timing, "algorithms", T::number_float, where), where);
  r.harness_ms = ReadNumber(Field(timing, "harness", T::number_float, where), where);
  r.wall_ms = ReadNumber(Field(timing, "wall", T::number_float, where), where);
  const json& results = Field(j, "results", T::array, where);
  for (size_t i = 0; i < results.size(); ++i) {
    const std::string w = where + ": results[" + std::to_string(i) + "]";
    const json& x = results[i];
    Result res;
    res.scenario = Field(x, "scenario", T::string, w).get<std::string>();
    res.seed = Field(x, "seed", T::number_unsigned, w).get<uint64_t>();
    res.seed_index = Field(x, "seed_index", T::number_unsigned, w).get<int>();
    res.algorithm = Field(x, "algorithm", T::string, w).get<std::string>();
    res.task = Field(x, "task", T::string, w).get<std::string>();
    for (const auto& [k, v] : Field(x, "params", T::object, w).items()) {
      if (v.is_string())
        res.params[k] = v.get<std::string>();
      else
        res.params[k] = ReadNumber(v, w + ".params." + k);
    }
    for (const auto& [k, v] : Field(x, "metrics", T::object, w).items()) res.metrics[k] = ReadNumber(v, w + ".metrics." + k);
    for (const auto& [k, v] : Field(x, "per_frame", T::object, w).items()) {
      KINSIM_THROW_UNLESS(v.is_array(), w, ".per_frame.", k, ": expected an array");
      for (const auto& e : v) res.per_frame[k].push_back(ReadNumber(e, w + ".per_frame." + k));
    }
    if (x.contains("per_object"))
      for (const auto& [name, values] : Field(x, "per_object", T::object, w).items()) {
        KINSIM_THROW_UNLESS(values.is_object(), w, ".per_object.", name, ": expected an object");
        for (const auto& [k, v] : values.items())
          res.per_object[name][k] = ReadNumber(v, w + ".per_object." + name + "." + k);
      }
    const json& t = Field(x, "timing_ms", T::object, w);
    res.median_ms = ReadNumber(Field(t, "median", T::number_float, w), w);
    res.p95_ms = ReadNumber(Field(t, "p95", T::number_float, w), w);
    if (x.contains("error")) res.error = Field(x, "error", T::string, w).get<std::string>();
    r.results.push_back(std::move(res));
  }
  for (const auto& f : Field(j, "figures", T::array, where)) {
    const std::string w = where + ": figures";
    r.figures.push_back({Field(f, "scenario", T::string, w).get<std::string>(),
                         Field(f, "caption", T::string, w).get<std::string>(),
                         Field(f, "path", T::string, w).get<std::string>()});
  }
  return r;
}

std::string ToMarkdown(const Report& report, MetricInfoOf info) {
  std::ostringstream md;
  md << "# kinsim report: " << (report.suite.empty() ? "scenarios" : report.suite) << "\n\n";
  md << "kinsim " << report.kinsim_version << ", git " << report.git_sha << ", " << report.seeds << " seed"
     << (report.seeds == 1 ? "" : "s") << " per scenario" << (report.seeds > 1 ? " (mean ± std over seeds)" : "")
     << ", " << report.frames << " frames. Best value per scenario in bold.\n\n";
  if (!report.inputs.empty()) {
    md << "## Inputs\n\nWhat each scenario's algorithms were given; a best case is not a measurement of the "
          "realistic one.\n\n";
    for (const auto& [scenario, list] : report.inputs) {
      md << "- **" << scenario << "**:";
      for (size_t i = 0; i < list.size(); ++i) md << (i ? "; " : " ") << list[i];
      md << "\n";
    }
    md << "\n";
  }
  const std::vector<Aggregate> aggregates = Aggregates(report);
  for (const auto& t : Tables(aggregates)) {
    md << "## " << t.task << "\n\n| scenario | algorithm |";
    for (const auto& k : t.keys) md << ' ' << k << " |";
    md << " ms/frame |\n|---|---|";
    for (size_t i = 0; i < t.keys.size(); ++i) md << "---:|";
    md << "---:|\n";
    for (const Aggregate* a : t.rows) {
      md << "| " << a->scenario << " | " << a->algorithm << " |";
      for (const auto& k : t.keys) {
        const std::string c = Cell(report, *a, k);
        md << ' ' << (IsBest(t, *a, k, info) ? "**" + c + "**" : c) << " |";
      }
      md << ' ' << Format(a->median_ms) << " |\n";
    }
    md << "\n";
  }
  for (const auto& r : report.results)
    if (!r.error.empty()) md << "- **error** " << r.scenario << " / " << r.algorithm << ": " << r.error << "\n";
  if (report.wall_ms > 0) {
    md << "\nTime: " << Format(report.wall_ms / 1000) << " s wall; render " << Format(report.render_ms / 1000)
       << " s, algorithms " << Format(report.algorithms_ms / 1000) << " s, harness (ground truth, scoring, images) "
       << Format(report.harness_ms / 1000) << " s = " << Format(100 * report.harness_ms / report.wall_ms)
       << " % of the total.\n";
  }
  return md.str();
}

std::string ToHtml(const Report& report, const fs::path& dir, MetricInfoOf info) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>kinsim report</title>\n"
       "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;margin-bottom:1.5em}"
       "td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}td:first-child,td:nth-child(2){text-align:left}"
       "figure{display:inline-block;margin:6px}img{max-width:420px}</style></head><body>\n";
  h << "<h1>kinsim report: " << Escape(report.suite) << "</h1>\n<p>kinsim " << Escape(report.kinsim_version)
    << ", git " << Escape(report.git_sha) << ", " << report.seeds << " seed(s), " << report.frames << " frames.</p>\n";
  if (!report.inputs.empty()) {
    h << "<h2>Inputs</h2>\n<ul>\n";
    for (const auto& [scenario, list] : report.inputs) {
      h << "<li><b>" << Escape(scenario) << "</b>:";
      for (size_t i = 0; i < list.size(); ++i) h << (i ? "; " : " ") << Escape(list[i]);
      h << "</li>\n";
    }
    h << "</ul>\n";
  }
  const std::vector<Aggregate> aggregates = Aggregates(report);
  for (const auto& t : Tables(aggregates)) {
    h << "<h2>" << Escape(t.task) << "</h2>\n<table><tr><th>scenario</th><th>algorithm</th>";
    for (const auto& k : t.keys) h << "<th>" << Escape(k) << "</th>";
    h << "<th>ms/frame</th></tr>\n";
    for (const Aggregate* a : t.rows) {
      h << "<tr><td>" << Escape(a->scenario) << "</td><td>" << Escape(a->algorithm) << "</td>";
      for (const auto& k : t.keys) {
        const std::string c = Escape(Cell(report, *a, k));
        h << "<td>" << (IsBest(t, *a, k, info) ? "<b>" + c + "</b>" : c) << "</td>";
      }
      h << "<td>" << Format(a->median_ms) << "</td></tr>\n";
    }
    h << "</table>\n";
  }
  for (const auto& s : report.scenarios) {
    std::ostringstream figs;
    for (const auto& f : report.figures) {
      std::error_code ec;
      if (f.scenario != s || !fs::is_regular_file(dir / f.path, ec)) continue;
      figs << "<figure><img src=\"" << Escape(f.path) << "\" alt=\"" << Escape(f.caption) << "\"><figcaption>"
           << Escape(f.caption) << "</figcaption></figure>\n";
    }
    if (!figs.str().empty()) h << "<h2>" << Escape(s) << "</h2>\n" << figs.str();
  }
  h << "</body></html>\n";
  return h.str();
}

std::string ToJunit(const std::string& suite_name, const std::vector<Check>& checks, double seconds) {
  int failures = 0;
  for (const auto& c : checks) failures += c.failed;
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"kinsim\" tests=\"" << checks.size()
    << "\" failures=\"" << failures << "\">\n<testsuite name=\"" << Escape(suite_name) << "\" tests=\"" << checks.size()
    << "\" failures=\"" << failures << "\" errors=\"0\" time=\"" << seconds << "\">\n";
  for (const auto& c : checks) {
    x << "  <testcase classname=\"" << Escape(c.classname) << "\" name=\"" << Escape(c.name) << "\"";
    if (!c.failed && c.message.empty()) {
      x << "/>\n";
      continue;
    }
    x << ">";
    if (c.failed) x << "<failure message=\"" << Escape(c.message) << "\"/>";
    else x << "<system-out>" << Escape(c.message) << "</system-out>";
    x << "</testcase>\n";
  }
  x << "</testsuite>\n</testsuites>\n";
  return x.str();
}

std::vector<Check> RunChecks(const Report& report, MetricInfoOf info) {
  std::vector<Check> checks;
  std::set<std::pair<std::string, std::string>> errored;
  for (const auto& r : report.results)
    if (!r.error.empty()) errored.insert({r.scenario, r.algorithm});
  for (const auto& a : Aggregates(report)) {
    const std::string cls = a.scenario + "." + a.algorithm;
    if (errored.count({a.scenario, a.algorithm})) {
      checks.push_back({cls, "runs", true, "the algorithm threw (see report.md)"});
      continue;
    }
    for (const auto& [k, s] : a.metrics) {
      if (!info(a.task, k).gated) continue;
      checks.push_back({cls, k, false, "mean " + Format(s.mean) + " over " + std::to_string(s.n) + " seed(s)"});
    }
  }
  return checks;
}

namespace {

/// gnuplot line plots of the per-frame series (first seed): one per scenario, task and key.
std::vector<Figure> WritePlots(const Report& report, const fs::path& dir) {
  std::vector<Figure> figures;
  std::map<std::tuple<std::string, std::string, std::string>, std::vector<const Result*>> groups;
  for (const auto& r : report.results)
    if (r.seed_index == 0)
      for (const auto& [k, series] : r.per_frame)
        if (series.size() >= 2) groups[{r.scenario, r.task, k}].push_back(&r);
  if (groups.empty()) return figures;
  fs::create_directories(dir / "plots");
  std::ostringstream gp;
  gp << "set terminal pngcairo size 640,360 noenhanced\nset key outside right\nset grid\nset xlabel 'frame'\n";
  std::vector<Figure> pending;
  for (const auto& [key, results] : groups) {
    const auto& [scenario, task, metric] = key;
    const std::string stem = scenario + "_" + task + "_" + metric;
    std::ostringstream dat;
    size_t frames = 0;
    for (const Result* r : results) frames = std::max(frames, r->per_frame.at(metric).size());
    for (size_t i = 0; i < frames; ++i) {
      dat << i;
      for (const Result* r : results) {
        const auto& s = r->per_frame.at(metric);
        dat << ' ' << (i < s.size() && std::isfinite(s[i]) ? std::to_string(s[i]) : std::string("NaN"));
      }
      dat << '\n';
    }
    WriteFileAtomic(dir / "plots" / (stem + ".dat"), dat.str());
    gp << "set output '" << stem << ".png'\nset title '" << scenario << ": " << metric << "'\nset ylabel '" << metric
       << "'\nplot";
    for (size_t c = 0; c < results.size(); ++c)
      gp << (c ? "," : "") << " '" << stem << ".dat' using 1:" << c + 2 << " with linespoints title '"
         << results[c]->algorithm << "'";
    gp << "\n";
    pending.push_back({scenario, scenario + ": " + metric + " per frame", "plots/" + stem + ".png"});
  }
  WriteFileAtomic(dir / "plots" / "plots.gp", gp.str());
  const std::string cmd = "cd '" + (dir / "plots").string() + "' && gnuplot plots.gp >/dev/null 2>&1";
  if (std::system(cmd.c_str()) == 0) figures = pending;
  return figures;
}

}  // namespace

void WriteReport(const Report& report, const fs::path& dir, MetricInfoOf info) {
  fs::create_directories(dir);
  Report with_plots = report;
  for (auto& f : WritePlots(report, dir)) with_plots.figures.push_back(std::move(f));
  WriteFileAtomic(dir / "report.json", ToJson(report));
  WriteFileAtomic(dir / "report.md", ToMarkdown(report, info));
  WriteFileAtomic(dir / "report.html", ToHtml(with_plots, dir, info));
  WriteFileAtomic(dir / "junit.xml", ToJunit(report.suite, RunChecks(report, info), report.wall_ms / 1000));
}

}  // namespace kinsim::reports
