#include "apps/runner.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <set>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "apps/evaluate.h"
#include "apps/paths.h"
#include "apps/progress.h"
#include "apps/templates.h"
#include "core/atomic_file.h"
#include "core/check.h"
#include "sim/raycaster.h"
#include "sim/simulator.h"

#ifndef KINSIM_VERSION
#define KINSIM_VERSION "0"
#endif

namespace kinsim::harness {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

void RunOptions::Check() const {
  KINSIM_THROW_UNLESS(!scenarios.empty(), "run: no scenario to run");
  KINSIM_THROW_UNLESS(seeds >= 1 && seeds <= 1000, "run: --seeds ", seeds, " must be in [1, 1000]");
  KINSIM_THROW_UNLESS(shard_count >= 1 && shard_index >= 1 && shard_index <= shard_count, "run: --shard ", shard_index,
                      "/", shard_count, " must be i/N with 1 <= i <= N");
  KINSIM_THROW_UNLESS(!frames || *frames >= 1, "run: --frames ", frames.value_or(0), " must be >= 1");
  KINSIM_THROW_UNLESS(!out.empty(), "run: --out must be given");
}

algorithms::Registry WithSettings(const algorithms::Registry& registry, const std::vector<std::string>& settings) {
  algorithms::Registry out = registry;
  for (const std::string& s : settings) {
    const size_t colon = s.find(':'), eq = s.find('=', colon == std::string::npos ? 0 : colon);
    KINSIM_THROW_UNLESS(colon != std::string::npos && eq != std::string::npos && colon > 0 && eq > colon + 1,
                        "--set '", s, "': expected GLOB:OPTION=VALUE, e.g. planes.ransac:distance_threshold_m=0.02");
    out = out.WithSetting(s.substr(0, colon), s.substr(colon + 1, eq - colon - 1),
                          algorithms::ParseParamValue(s.substr(eq + 1)));
  }
  return out;
}

void ParseShard(const std::string& text, int* index, int* count) {
  const auto slash = text.find('/');
  int i = 0, n = 0;
  char rest = 0;
  const bool ok = slash != std::string::npos && std::sscanf(text.c_str(), "%d/%d%c", &i, &n, &rest) == 2;
  KINSIM_THROW_UNLESS(ok && n >= 1 && i >= 1 && i <= n, "--shard '", text, "' must be i/N with 1 <= i <= N");
  *index = i, *count = n;
}

void CheckWritableDir(const fs::path& dir, const std::string& what) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  KINSIM_THROW_UNLESS(!ec && fs::is_directory(dir), what, " '", dir.string(), "': cannot create the directory (",
                      ec ? ec.message() : "not a directory", ")");
  const fs::path probe = dir / ".kinsim_write_probe";
  FILE* f = std::fopen(probe.c_str(), "wb");
  KINSIM_THROW_UNLESS(f != nullptr, what, " '", dir.string(), "': not writable");
  std::fclose(f);
  fs::remove(probe, ec);
}

/// What a scenario's algorithms are given, each best case marked as such (README, Honest scores).
std::vector<std::string> InputsOf(const sim::Scenario& scenario) {
  std::vector<std::string> in;
  if (scenario.sensors.empty()) return in;
  const sim::SensorSpec& s = scenario.sensors[0];
  const auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return std::string(buf);
  };
  in.push_back("depth: " + s.noise + (s.noise == "ideal" ? " (best case)" : " noise"));
  if (s.noise != "ideal")
    in.push_back(s.params.distortion
                     ? "device depth bias: a smooth per-pixel field quadratic in depth and Herrera et al.'s disparity "
                       "distortion, which the calib variants' form does not describe"
                     : s.params.bias ? "device depth bias: a smooth per-pixel field quadratic in depth, the form the calib "
                                       "variants fit (best case for calibration)"
                                     : "device depth bias: none (best case)");
  in.push_back(s.accelerometer.exact() ? "accelerometer: exact (best case)"
                                       : "accelerometer: bias " + num(s.accelerometer.bias_deg) + " deg, noise " +
                                             num(s.accelerometer.noise_deg) + " deg");
  if (s.pose_error.rotation_deg == 0 && s.pose_error.translation_m == 0)
    in.push_back("sensor poses: exact (best case)");
  else
    in.push_back("sensor poses: off by " + num(s.pose_error.rotation_deg) + " deg, " + num(s.pose_error.translation_m) + " m");
  const bool templates = std::any_of(scenario.objects.begin(), scenario.objects.end(),
                                     [](const sim::ObjectSpec& o) { return o.is_template; });
  if (templates) {
    in.push_back(scenario.template_capture == "ideal" ? "templates: noise-free renders of the exact mesh (best case)"
                                                      : "templates: captured through the sensor");
    in.push_back("pose at 2 and 3 DOF: the true rotation (2 DOF) or tilt and height (3 DOF) given (best cases)");
  }
  return in;
}

/// The CPU's model, Embree's kernels and glibc's tunables (which pick its maths' FMA or
/// non-FMA versions): what the numbers may depend on beyond the build.
std::string MachineDescription() {
  std::string cpu = "unknown cpu";
  if (FILE* f = std::fopen("/proc/cpuinfo", "r")) {
    char line[512];
    while (std::fgets(line, sizeof line, f))
      if (std::strncmp(line, "model name", 10) == 0 && std::strchr(line, ':')) {
        cpu = std::strchr(line, ':') + 1;
        break;
      }
    std::fclose(f);
  }
  const auto trim = [](std::string s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.erase(s.begin());
    return s;
  };
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  return trim(cpu) + "; embree " + sim::EmbreeIsa() + "; GLIBC_TUNABLES=" + (tunables ? tunables : "");
}

std::string GitSha() {
  const fs::path source = ScenarioDir().parent_path();
  const std::string cmd = "git -C '" + source.string() + "' rev-parse --short=12 HEAD 2>/dev/null";
  std::string sha;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[64] = {};
    if (std::fgets(buf, sizeof buf, p)) sha = buf;
    pclose(p);
  }
  while (!sha.empty() && (sha.back() == '\n' || sha.back() == '\r')) sha.pop_back();
  return sha.empty() ? "unknown" : sha;
}

std::vector<fs::path> ResolveTargets(const std::vector<std::string>& targets, const std::string& default_suite,
                                     std::string* suite_name) {
  std::vector<fs::path> files;
  const auto is_suite = [](const std::string& t) {
    std::error_code ec;
    return fs::exists(ScenarioDir() / "suites" / (t + ".yaml"), ec) ||
           (t.find("suites") != std::string::npos && fs::is_regular_file(t, ec));
  };
  if (targets.empty()) {
    *suite_name = default_suite;
    return SuiteScenarios(default_suite);
  }
  suite_name->clear();
  for (const auto& t : targets) {
    if (is_suite(t)) {
      if (targets.size() == 1) *suite_name = fs::path(t).stem().string();
      for (auto& f : SuiteScenarios(t)) files.push_back(f);
    } else {
      files.push_back(ResolveScenario(t));
    }
  }
  return files;
}

namespace {

struct Job {
  int scenario = 0;
  int seed_index = 0;
};

/// What one job adds to the report.
struct JobOutput {
  std::vector<reports::Result> results;
  std::vector<reports::Figure> figures;
  int frames = 0;
  double render_ms = 0, algorithms_ms = 0;
};

/// Runs body(i, worker) for i in [0, count) on `workers` threads, each taking the next index
/// (so items run in about the given order). The first exception (in index order) is rethrown
/// once every worker has stopped; after one, no new item starts.
template <typename Body>
void ForEachParallel(size_t count, int workers, const Body& body) {
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::vector<std::exception_ptr> errors(count);
  auto work = [&](int w) {
    for (size_t i; !failed && (i = next++) < count;) {
      try {
        body(i, w);
      } catch (...) {
        errors[i] = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> threads;
  for (int w = 1; w < workers && static_cast<size_t>(w) < count; ++w) threads.emplace_back(work, w);
  work(0);
  for (auto& t : threads) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos)), hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - lo);
}


cv::Mat DepthColour(const Image<float>& depth, float max_m) {
  cv::Mat grey(depth.height(), depth.width(), CV_8UC1);
  for (int v = 0; v < depth.height(); ++v)
    for (int u = 0; u < depth.width(); ++u) {
      const float z = depth(u, v);
      grey.at<uint8_t>(v, u) = z > 0 ? static_cast<uint8_t>(std::clamp(255.f * z / max_m, 1.f, 255.f)) : 0;
    }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), grey == 0);
  return colour;
}

cv::Mat DepthGrey(const Image<float>& depth, float max_m) {
  cv::Mat grey(depth.height(), depth.width(), CV_8UC3);
  for (int v = 0; v < depth.height(); ++v)
    for (int u = 0; u < depth.width(); ++u) {
      const float z = depth(u, v);
      const uint8_t g = z > 0 ? static_cast<uint8_t>(std::clamp(255.f - 200.f * z / max_m, 40.f, 255.f)) : 0;
      grey.at<cv::Vec3b>(v, u) = {g, g, g};
    }
  return grey;
}

/// |measured - ideal| in mm, 0..50 mm as a colour map; black where either has no depth.
cv::Mat ErrorMap(const Image<float>& measured, const Image<float>& ideal) {
  cv::Mat grey(measured.height(), measured.width(), CV_8UC1);
  cv::Mat none(measured.height(), measured.width(), CV_8UC1);
  for (int v = 0; v < measured.height(); ++v)
    for (int u = 0; u < measured.width(); ++u) {
      const float a = measured(u, v), b = ideal(u, v);
      const bool valid = a > 0 && b > 0;
      none.at<uint8_t>(v, u) = valid ? 0 : 255;
      grey.at<uint8_t>(v, u) = valid ? static_cast<uint8_t>(std::clamp(std::abs(a - b) * 1000.f / 50.f * 255.f, 0.f, 255.f)) : 0;
    }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_INFERNO);
  colour.setTo(cv::Scalar(0, 0, 0), none);
  return colour;
}

cv::Mat RgbToBgr(const Image<Rgb8>& rgb) {
  cv::Mat bgr;
  cv::cvtColor(cv::Mat(rgb.height(), rgb.width(), CV_8UC3, const_cast<Rgb8*>(rgb.data())), bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

void WritePng(const fs::path& path, const cv::Mat& image) {
  std::vector<uint8_t> bytes;
  KINSIM_DEMAND(cv::imencode(".png", image, bytes));
  WriteFileAtomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

std::string FileSafe(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-') c = '_';
  return out;
}

}  // namespace

reports::Report RunSuite(const RunOptions& options, const algorithms::Registry& base_registry) {
  options.Check();
  const algorithms::Registry registry = WithSettings(base_registry, options.settings);
  const auto wall0 = Clock::now();
  // Validate everything before any work.
  std::vector<sim::Scenario> scenarios;
  for (const auto& f : options.scenarios) scenarios.push_back(LoadNamedScenario(f.string()));
  {
    std::set<std::string> names;
    for (const auto& s : scenarios)
      KINSIM_THROW_UNLESS(names.insert(s.name).second, "run: scenario '", s.name, "' is listed twice");
  }
  {
    std::set<std::string> tasks;
    for (const auto& t : TaskSpecs()) tasks.insert(t.name);
    std::string known;
    for (const auto& t : tasks) known += (known.empty() ? "" : ", ") + t;
    for (const auto& s : scenarios)
      for (const auto& t : s.tasks)
        KINSIM_THROW_UNLESS(tasks.count(t), s.file.string(), ": tasks: unknown task '", t, "' (known: ", known, ")");
  }
  const auto variants = registry.Match(options.algorithms);
  KINSIM_THROW_UNLESS(!variants.empty(), "--algorithms '", options.algorithms,
                      "' matches no registered algorithm (see kinsim list algorithms)");
  CheckWritableDir(options.out, "--out");

  reports::Report report;
  report.kinsim_version = KINSIM_VERSION;
  report.git_sha = GitSha();
  report.machine = MachineDescription();
  report.suite = options.suite;
  for (const auto& s : scenarios) {
    report.scenarios.push_back(s.name);
    report.inputs[s.name] = InputsOf(s);
  }
  report.seeds = options.seeds;
  if (options.shard_count > 1) report.shard = std::to_string(options.shard_index) + "/" + std::to_string(options.shard_count);

  for (auto& scenario : scenarios)
    if (options.frames) scenario.frames = *options.frames;
  std::vector<Job> jobs;
  for (int s = 0, j = 0; s < static_cast<int>(scenarios.size()); ++s)
    for (int k = 0; k < options.seeds; ++k, ++j)
      if (j % options.shard_count == options.shard_index - 1) jobs.push_back({s, k});

  // What each job will run, known before any work: its variants, and a cost estimate that
  // orders the jobs longest first (two workers then finish together) and drives the ETA.
  std::vector<std::vector<const algorithms::VariantInfo*>> job_variants(jobs.size());
  std::vector<double> cost(jobs.size(), 0.0);
  std::vector<bool> wants_templates(scenarios.size(), false);
  for (size_t j = 0; j < jobs.size(); ++j) {
    const sim::Scenario& scenario = scenarios[jobs[j].scenario];
    for (const auto* v : variants)
      if (HasTruthFor(v->task, scenario)) {
        job_variants[j].push_back(v);
        if (TaskSpecOf(v->task).needs_templates) wants_templates[jobs[j].scenario] = true;
      }
    // The task specs' estimates (a wrong one only costs idle time at the end).
    for (const auto* v : job_variants[j]) {
      const TaskSpec& task = TaskSpecOf(v->task);
      cost[j] += scenario.frames * task.cost_per_frame + task.cost_per_seed;
      if (jobs[j].seed_index == 0) cost[j] += task.cost_per_random_pose * scenario.random_poses;
    }
  }
  std::vector<size_t> order(jobs.size());
  for (size_t j = 0; j < order.size(); ++j) order[j] = j;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return cost[a] > cost[b]; });
  double total_cost = 0;
  for (double c : cost) total_cost += c;

  const int workers = static_cast<int>(std::max<size_t>(
      1, std::min<size_t>(jobs.size(), tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism))));
  RunProgress progress(workers, total_cost, options.quiet);

  // The template databases: built once per scenario into --out (never a stale one), before
  // the jobs that load them.
  std::vector<int> template_scenarios;
  for (int s = 0; s < static_cast<int>(scenarios.size()); ++s)
    if (wants_templates[s]) template_scenarios.push_back(s);
  const auto template_dir = [&](int s) { return options.out / "templates" / FileSafe(scenarios[s].name); };
  ForEachParallel(template_scenarios.size(), workers, [&](size_t i, int w) {
    const int s = template_scenarios[i];
    progress.Set(w, scenarios[s].name, "templates");
    fs::remove_all(template_dir(s));
    BuildTemplates(scenarios[s], template_dir(s));
    progress.Idle(w);
  });

  std::vector<JobOutput> outputs(jobs.size());
  ForEachParallel(order.size(), workers, [&](size_t i, int w) {
    const size_t j = order[i];
    const Job& job = jobs[j];
    const sim::Scenario& scenario = scenarios[job.scenario];
    if (job_variants[j].empty()) return;
    const uint64_t seed = scenario.seed + static_cast<uint64_t>(job.seed_index);
    const std::string label = scenario.name + " seed " + std::to_string(seed);
    JobOutput& out = outputs[j];
    algorithms::TemplateDatabase templates;
    if (wants_templates[job.scenario]) templates = algorithms::LoadTemplateDatabase(template_dir(job.scenario));
    std::vector<std::unique_ptr<TaskEvaluator>> evaluators;
    std::vector<const algorithms::VariantInfo*> used;
    for (const auto* v : job_variants[j])
      if (auto e = MakeEvaluator(registry, *v, scenario, templates)) evaluators.push_back(std::move(e)), used.push_back(v);
    const double n = static_cast<double>(job_variants[j].size());
    if (evaluators.empty()) {
      progress.Add(cost[j]);
      return;
    }

    sim::Simulator simulator(scenario);
    const sim::SensorSpec& sensor = scenario.sensors[0];
    const int snapshot = scenario.frames / 2;
    std::vector<sim::SensorFrame> frames;
    sim::FrameTruth truth;
    // The frames the variants see: the first sensor's, or every sensor's when a task takes the
    // rig. Their buffers are swapped with the simulator's, frame by frame.
    std::vector<char> takes_rig;  // per evaluator
    for (const auto* v : used) takes_rig.push_back(TaskSpecOf(v->task).takes_rig);
    const bool rig_wanted = std::count(takes_rig.begin(), takes_rig.end(), 1) > 0;
    const size_t sensors = rig_wanted ? scenario.sensors.size() : 1;
    algorithms::RigFrame rig = RigOf(scenario, sensors);
    std::vector<algorithms::DepthCalibration> calibrations;
    progress.Set(w, label, "depth calibration");
    for (size_t k = 0; k < sensors; ++k) calibrations.push_back(CalibrateDepth(scenario.sensors[k], scenario.depth_calibration));
    algorithms::RgbdFrame& input = rig.sensors[0];
    progress.Set(w, label, "frame");
    for (int i = 0; i < scenario.frames; ++i) {
      progress.Step(w, i + 1, scenario.frames);  // working on frame i + 1 of them
      const auto r0 = Clock::now();
      simulator.Render(i, seed, &truth, &frames);
      out.render_ms += std::chrono::duration<double, std::milli>(Clock::now() - r0).count();
      TakeFrames(scenario, truth, seed, calibrations, &frames, &rig);
      sim::SensorFrame& f = frames[0];
      TruthFrame truth_frame(scenario, truth, f, input, seed, &frames);
      // The variants of a frame are independent of one another (each has its own algorithm
      // instance and draws; the truth they share is derived once): they run on every core,
      // and the long pole of a run (one job's first frame, with its random poses) is shared.
      tbb::parallel_for(size_t{0}, evaluators.size(), [&](size_t k) {
        if (takes_rig[k])
          evaluators[k]->FrameOfRig(rig, truth_frame);
        else
          evaluators[k]->Frame(input, truth_frame);
      });
      if (options.images && job.seed_index == 0 && i == snapshot) {
        const fs::path dir = options.out / "images" / FileSafe(scenario.name);
        fs::create_directories(dir);
        const float max_m = static_cast<float>(sensor.params.depth_max_m);
        const std::string rel = "images/" + FileSafe(scenario.name) + "/";
        const cv::Mat bgr = RgbToBgr(input.rgb);
        WritePng(dir / "rgb.png", bgr);
        WritePng(dir / "depth.png", DepthColour(input.depth_m, max_m));
        WritePng(dir / "error.png", ErrorMap(input.depth_m, f.ideal.depth_m));
        out.figures.push_back({scenario.name, "RGB, frame " + std::to_string(i), rel + "rgb.png"});
        out.figures.push_back({scenario.name, "measured depth (0-" + std::to_string(int(max_m)) + " m)", rel + "depth.png"});
        out.figures.push_back({scenario.name, "|measured - ideal| depth, 0-50 mm", rel + "error.png"});
        for (size_t k = 0; k < evaluators.size(); ++k) {
          cv::Mat canvas = evaluators[k]->DrawsOnDepth() ? DepthGrey(input.depth_m, max_m) : bgr.clone();
          evaluators[k]->Draw(&canvas);
          const std::string file = FileSafe(used[k]->name) + ".png";
          WritePng(dir / file, canvas);
          out.figures.push_back({scenario.name, used[k]->name, rel + file});
        }
      }
      ++out.frames;
      progress.Add(n);
    }
    for (size_t k = 0; k < evaluators.size(); ++k) {
      progress.Set(w, label, "scoring " + used[k]->name);
      if (job.seed_index == 0) {
        evaluators[k]->WriteOutputs(options.out / "scenes" / FileSafe(scenario.name), FileSafe(used[k]->name));
      }
      for (double ms : evaluators[k]->frame_ms()) out.algorithms_ms += ms;
      reports::Result r;
      r.scenario = scenario.name;
      r.seed_index = job.seed_index;
      r.seed = seed;
      r.algorithm = used[k]->name;
      r.task = used[k]->task;
      r.params = used[k]->params;
      evaluators[k]->Finish(&r);
      r.median_ms = Percentile(evaluators[k]->frame_ms(), 0.5);
      r.p95_ms = Percentile(evaluators[k]->frame_ms(), 0.95);
      out.results.push_back(std::move(r));
    }
    progress.Add(cost[j] - n * scenario.frames);
    progress.Idle(w);
  });

  // In job order, whatever order the workers finished in.
  double render_ms = 0, algorithms_ms = 0;
  for (JobOutput& out : outputs) {
    for (auto& r : out.results) report.results.push_back(std::move(r));
    for (auto& f : out.figures) report.figures.push_back(std::move(f));
    report.frames += out.frames;
    render_ms += out.render_ms;
    algorithms_ms += out.algorithms_ms;
  }
  reports::SortResults(&report);
  report.wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - wall0).count();
  report.render_ms = render_ms;
  report.algorithms_ms = algorithms_ms;
  report.harness_ms = std::max(0.0, report.wall_ms - render_ms - algorithms_ms);
  return report;
}

reports::Report RunAndWrite(const RunOptions& options, const algorithms::Registry& registry) {
  reports::Report report = RunSuite(options, registry);
  const auto t0 = Clock::now();
  reports::WriteReport(report, options.out, MetricInfoFor);
  report.harness_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return report;
}

reports::Report MergeShards(const std::vector<fs::path>& shard_dirs, const fs::path& out) {
  KINSIM_THROW_UNLESS(!shard_dirs.empty(), "merge: no shard directory given");
  std::vector<reports::Report> shards;
  for (const auto& d : shard_dirs) {
    const fs::path file = d / "report.json";
    shards.push_back(reports::FromJson(ReadFile(file), file.string()));
  }
  const reports::Report& first = shards[0];
  std::set<int> seen;
  int count = 0;
  for (size_t i = 0; i < shards.size(); ++i) {
    const auto& s = shards[i];
    const std::string where = (shard_dirs[i] / "report.json").string();
    KINSIM_THROW_UNLESS(s.suite == first.suite && s.scenarios == first.scenarios && s.seeds == first.seeds, where,
                        ": a shard of a different run (suite, scenarios or seeds differ)");
    int index = 1, n = 1;
    if (!s.shard.empty()) ParseShard(s.shard, &index, &n);
    if (i == 0) count = n;
    KINSIM_THROW_UNLESS(n == count, where, ": shard ", s.shard, " is not one of ", count);
    KINSIM_THROW_UNLESS(seen.insert(index).second, where, ": shard ", index, "/", n, " given twice");
    for (const auto& r : s.results) {  // the report writer takes each key's direction from its spec
      const TaskSpec* task = FindTaskSpec(r.task);
      KINSIM_THROW_UNLESS(task, where, ": ", r.scenario, " ", r.algorithm, ": unknown task '", r.task, "'");
      for (const auto& [key, value] : r.metrics)
        KINSIM_THROW_UNLESS(FindMetric(*task, key), where, ": ", r.scenario, " ", r.algorithm, ": '", key,
                            "' is not a metric of task ", r.task, " (kinsim list metrics)");
    }
  }
  KINSIM_THROW_UNLESS(static_cast<int>(seen.size()) == count, "merge: ", seen.size(), " of ", count,
                      " shards given; all are needed");
  CheckWritableDir(out, "--out");
  reports::Report merged = first;
  for (const auto& s : shards) {  // shards run on several machines: each once
    if (merged.machine.find(s.machine) == std::string::npos) merged.machine += " | " + s.machine;
    merged.inputs.insert(s.inputs.begin(), s.inputs.end());
  }
  merged.shard.clear();
  merged.results.clear();
  merged.figures.clear();
  merged.frames = 0;
  merged.render_ms = merged.algorithms_ms = merged.harness_ms = merged.wall_ms = 0;
  for (size_t i = 0; i < shards.size(); ++i) {
    auto& s = shards[i];
    for (auto& r : s.results) merged.results.push_back(std::move(r));
    for (auto& f : s.figures) {
      std::error_code ec;
      const fs::path from = shard_dirs[i] / f.path;
      if (!fs::is_regular_file(from, ec)) continue;
      fs::create_directories((out / f.path).parent_path());
      WriteFileAtomic(out / f.path, ReadFile(from));
      merged.figures.push_back(std::move(f));
    }
    merged.frames += s.frames;
    merged.render_ms += s.render_ms, merged.algorithms_ms += s.algorithms_ms;
    merged.harness_ms += s.harness_ms;
    merged.wall_ms = std::max(merged.wall_ms, s.wall_ms);
  }
  reports::SortResults(&merged);
  // Figures in scenario order, as an unsharded run lists them.
  std::stable_sort(merged.figures.begin(), merged.figures.end(), [&](const auto& a, const auto& b) {
    const auto ra = std::find(merged.scenarios.begin(), merged.scenarios.end(), a.scenario);
    const auto rb = std::find(merged.scenarios.begin(), merged.scenarios.end(), b.scenario);
    return ra < rb;
  });
  reports::WriteReport(merged, out, MetricInfoFor);
  return merged;
}

}  // namespace kinsim::harness
