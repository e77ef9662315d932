// kinsim: the command line. Exit codes: 0 success, 1 failed check, 2 bad input (one line on
// stderr, nothing written), 3 a failure of the environment (disk, Embree, OSMesa).

#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/bench.h"
#include "apps/paths.h"
#include "apps/progress.h"
#include "apps/regress.h"
#include "apps/runner.h"
#include "algorithms/registry.h"
#include "apps/report_noise.h"
#include "apps/soak.h"
#include "apps/tasks.h"
#include "core/check.h"
#include "core/numerics.h"
#include "sim/dataset.h"
#include "sim/noise.h"
#include "sim/raycaster.h"

namespace kinsim {
namespace {

namespace fs = std::filesystem;

struct Common {
  int threads = 0;  // 0 = all cores
  std::vector<std::string> mesh_dirs;
};

sim::RenderSummary RenderOne(const sim::Scenario& scenario,
                             const fs::path& out,
                             std::optional<int> frames,
                             std::optional<uint64_t> seed,
                             sim::ExistingOutput existing) {
  sim::RenderOptions options;
  options.out = out;
  options.existing = existing;
  options.frames = frames;
  options.seed = seed;
  options.Check();  // before anything is written
  harness::Progress progress("render " + scenario.name, frames.value_or(scenario.frames));
  options.progress = [&](int done, int) { progress.Update(done); };
  return sim::RenderDataset(scenario, options);
}

std::vector<fs::path> ToPaths(const std::vector<std::string>& v) { return {v.begin(), v.end()}; }

int Main(int argc, char** argv) {
  CLI::App app{"kinsim: a synthetic Kinect v1 and evaluation harness for RGB-D scene capture"};
  app.set_version_flag("--version", KINSIM_VERSION);
  app.require_subcommand(1);
  Common common;
  app.add_option("--threads", common.threads, "worker threads (0 = all cores)")->check(CLI::Range(0, 1024));

  // render
  auto* render = app.add_subcommand("render", "render a scenario to a dataset (native format)");
  std::string scenario_arg, out_dir;
  std::optional<int> frames;
  std::optional<uint64_t> seed;
  render->add_option("scenario", scenario_arg, "scenario file or bundled name")->required();
  render->add_option("--out", out_dir, "output directory")->required();
  render->add_option("--frames", frames, "frame count (overrides the scenario)")->check(CLI::Range(1, 10000000));
  render->add_option("--seed", seed, "seed (overrides the scenario)");
  render->add_option("--mesh-dir", common.mesh_dirs, "extra directory mesh paths may point into");
  std::string format = "native";
  render->add_option("--format", format, "output format")->check(CLI::IsMember({"native"}));
  bool resume = false, overwrite = false;
  auto* resume_flag = render->add_flag("--resume", resume, "continue an interrupted render in --out");
  render->add_flag("--overwrite", overwrite, "replace a dataset already in --out")->excludes(resume_flag);

  // run
  auto* run = app.add_subcommand("run", "render a suite or scenarios once per seed, run every algorithm, score, report");
  std::vector<std::string> run_targets;
  std::string run_out = "reports/latest";
  std::string suite = "ci";
  harness::RunOptions run_options;
  std::string shard;
  run->add_option("targets", run_targets, "scenario files or names, or suite names (default: the default suite)");
  run->add_option("--suite", suite, "suite to run when no scenario is named");
  run->add_option("--out", run_out, "report directory");
  run->add_option("--frames", frames, "frame count per scenario (overrides)")->check(CLI::Range(1, 10000000));
  run->add_option("--algorithms", run_options.algorithms, "glob over algorithm names (default *)");
  run->add_option("--seeds", run_options.seeds, "seeds per scenario (mean and spread are reported)");
  run->add_option("--set", run_options.settings,
                  "GLOB:OPTION=VALUE: set an option of the matching variants (repeatable; see kinsim list algorithms)");
  run->add_option("--shard", shard, "run shard i/N of the (scenario, seed) jobs; combine with kinsim merge");
  run->add_flag("--no-images", "leave out the PNG images and overlays");

  // regress
  auto* regress = app.add_subcommand("regress", "run a suite and compare it with a baseline; exit 1 on a regression");
  std::string regress_suite = "ci", baseline = "reports/baselines/ci.json", regress_out = "reports/regress";
  harness::RegressOptions regress_options;
  regress_options.run.seeds = 3;
  regress->add_option("--suite", regress_suite, "suite (scenarios/suites/NAME.yaml or a file)");
  regress->add_option("--baseline", baseline, "baseline file");
  regress->add_option("--out", regress_out, "report directory");
  regress->add_option("--seeds", regress_options.run.seeds, "seeds per scenario (default 3)");
  regress->add_option("--algorithms", regress_options.run.algorithms, "glob over algorithm names (default *)");
  regress->add_flag("--update", regress_options.update, "rewrite the baseline from this run");
  regress->add_option("--spread-from", regress_options.spread_from,
                      "with --update: report.json of the same suite and seeds from another build or instruction set; "
                      "tolerances it exceeds are widened to cover it (repeatable)");

  // merge
  auto* merge = app.add_subcommand("merge", "combine the report directories of a sharded run");
  std::vector<std::string> merge_dirs;
  std::string merge_out;
  merge->add_option("shards", merge_dirs, "shard report directories")->required();
  merge->add_option("--out", merge_out, "merged report directory")->required();

  // list
  auto* list = app.add_subcommand("list", "list scenarios, algorithms, metrics or noise models");
  std::string what = "scenarios";
  list->add_option("what", what, "scenarios | algorithms | metrics | noise")
      ->check(CLI::IsMember({"scenarios", "algorithms", "metrics", "noise"}));

  // bench
  auto* bench = app.add_subcommand("bench", "benchmarks, each as a ratio to a reference in the same run");
  std::string bench_what = "render";
  std::optional<std::string> bench_json;
  harness::BenchOptions bench_options;
  bench->add_option("what", bench_what, "render | pipeline | fusion | nonrigid | humancues | soak | all")
      ->check(CLI::IsMember({"render", "pipeline", "fusion", "nonrigid", "humancues", "soak", "all"}));
  harness::SoakOptions soak_options;
  bench->add_option("--frames", soak_options.frames, "soak: frames to render");
  bench->add_option("--every", soak_options.sample_every, "soak: frames between memory samples");
  bench->add_option("--scenario", soak_options.scenario, "soak: scenario");
  bench->add_option("--json", bench_json, "write DESIGN.md's bench JSON here");
  bench->add_option("--seconds", bench_options.seconds_per_case, "measuring time per benchmark (s)");

  // report
  auto* report = app.add_subcommand("report", "measured datasheets (noise: the Kinect noise model)");
  std::string report_what = "noise";
  harness::NoiseReportOptions report_options;
  std::string report_out = "reports/noise";
  report->add_option("what", report_what, "noise")->check(CLI::IsMember({"noise"}));
  report->add_option("--out", report_out, "output directory");
  report->add_option("--seeds", report_options.seeds, "frames (seeds) per measurement");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "kinsim: error: %s (see kinsim --help)\n", e.what());
    return 2;
  }

  sim::EmbreeIsa();  // a bad KINSIM_EMBREE_ISA is refused before anything is written
  std::unique_ptr<tbb::global_control> threads;
  if (common.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, common.threads);

  if (*render) {
    const sim::Scenario scenario = harness::LoadNamedScenario(scenario_arg, ToPaths(common.mesh_dirs));
    const auto existing = resume ? sim::ExistingOutput::kResume
                                 : (overwrite ? sim::ExistingOutput::kOverwrite : sim::ExistingOutput::kRefuse);
    const auto summary = RenderOne(scenario, out_dir, frames, seed, existing);
    if (summary.already_complete) {
      std::printf("%s: already complete (complete.json present)\n", out_dir.c_str());
      return 0;
    }
    std::printf("rendered %s: %d frames%s, %zu files in %s (%.1f ms/frame)\n", scenario.name.c_str(), summary.frames,
                summary.resumed_from > 0 ? (" (resumed at frame " + std::to_string(summary.resumed_from) + ")").c_str() : "",
                summary.files, out_dir.c_str(), 1000.0 * summary.seconds / std::max(1, summary.frames));
    return 0;
  }
  if (*run) {
    run_options.scenarios = harness::ResolveTargets(run_targets, suite, &run_options.suite);
    run_options.out = run_out;
    run_options.frames = frames;
    run_options.images = run->count("--no-images") == 0;
    if (!shard.empty()) harness::ParseShard(shard, &run_options.shard_index, &run_options.shard_count);
    const reports::Report report = harness::RunAndWrite(run_options, algorithms::GlobalRegistry());
    std::printf("%zu results on %zu scenarios, %d frames in %.1f s -> %s/report.{json,md,html}, junit.xml\n",
                report.results.size(), report.scenarios.size(), report.frames, report.wall_ms / 1000, run_out.c_str());
    int errors = 0;
    for (const auto& r : report.results) errors += !r.error.empty();
    return errors ? 1 : 0;
  }
  if (*regress) {
    regress_options.run.scenarios = harness::SuiteScenarios(regress_suite);
    regress_options.run.suite = fs::path(regress_suite).stem().string();
    regress_options.run.out = regress_out;
    regress_options.baseline = baseline;
    return harness::Regress(regress_options, algorithms::GlobalRegistry());
  }
  if (*merge) {
    const reports::Report report = harness::MergeShards(ToPaths(merge_dirs), merge_out);
    std::printf("merged %zu shards: %zu results -> %s\n", merge_dirs.size(), report.results.size(), merge_out.c_str());
    return 0;
  }
  if (*list) {
    if (what == "algorithms") {
      for (const auto* v : algorithms::GlobalRegistry().All()) {
        std::printf("%-28s %-9s %s\n", v->name.c_str(), v->task.c_str(), v->description.c_str());
        for (const auto& [k, value] : v->params) {
          const algorithms::ParamSpec& spec = v->param_specs.at(k);
          std::string allowed = spec.type;
          if (spec.type == "enum") {
            allowed = "";
            for (const auto& c : spec.choices) allowed += (allowed.empty() ? "" : "|") + c;
          } else if (spec.type == "number" || spec.type == "integer") {
            allowed += " " + spec.range.Text();
          }
          std::printf("    %-28s = %-14s %-22s %s\n", k.c_str(), algorithms::ParamText(value).c_str(), allowed.c_str(),
                      spec.doc.c_str());
        }
      }
      return 0;
    }
    if (what == "metrics") {
      // Every key each task's evaluator writes, from the task specs (METRICS.md defines them).
      std::fputs(harness::MetricsListing().c_str(), stdout);
      return 0;
    }
    if (what == "noise") {
      for (const auto& n : sim::NoiseModelNames()) std::printf("%s\n", n.c_str());
      return 0;
    }
    std::printf("%-12s %7s %8s %8s  %s\n", "scenario", "frames", "sensors", "objects", "description");
    for (const auto& file : harness::ListScenarioFiles()) {
      try {
        const sim::Scenario s = harness::LoadNamedScenario(file.string());
        std::printf("%-12s %7d %8zu %8zu  %s\n", s.name.c_str(), s.frames, s.sensors.size(), s.objects.size(),
                    s.description.c_str());
      } catch (const InputError& e) {
        std::printf("%-12s  (invalid: %s)\n", file.stem().c_str(), e.what());
      }
    }
    return 0;
  }
  if (*report) {
    report_options.out = report_out;
    report_options.Check();
    std::printf("%s", harness::WriteNoiseReport(report_options).c_str());
    return 0;
  }
  if (*bench) {
    bench_options.Check();
    int status = 0;
    if (bench_what == "soak" || bench_what == "all") {
      const auto soak = harness::RunSoak(soak_options);
      std::printf("%10s %10s %10s %14s\n", "frame", "rss_mib", "peak_mib", "depth_rmse_mm");
      for (const auto& s : soak.samples)
        std::printf("%10d %10.1f %10.1f %14.3f\n", s.frame, s.rss_mib, s.peak_mib, 1000 * s.depth_rmse_m);
      std::printf("peak memory growth after the first sample: %.2f %% (%s)\n", 100 * soak.growth,
                  soak.flat ? "flat" : "GROWING");
      if (!soak.flat) status = 1;
    }
    std::vector<harness::BenchResult> results;
    if (bench_what == "render" || bench_what == "all") results = harness::RunRenderBench(bench_options);
    if (bench_what == "fusion" || bench_what == "all") {
      const auto fusion = harness::RunFusionBench(bench_options);
      results.insert(results.end(), fusion.begin(), fusion.end());
    }
    if (bench_what == "nonrigid" || bench_what == "all") {
      const auto nonrigid = harness::RunNonrigidBench(bench_options);
      results.insert(results.end(), nonrigid.begin(), nonrigid.end());
    }
    if (bench_what == "humancues" || bench_what == "all") {
      const auto cues = harness::RunHumanCuesBench(bench_options);
      results.insert(results.end(), cues.begin(), cues.end());
    }
    if (bench_what == "pipeline" || bench_what == "all") {
      const auto pipeline = harness::RunPipelineBench(bench_options);
      results.insert(results.end(), pipeline.begin(), pipeline.end());
    }
    if (!results.empty())
      harness::ReportBench(results, bench_json ? std::optional<fs::path>(*bench_json) : std::nullopt);
    return status;
  }
  return 2;
}

}  // namespace
}  // namespace kinsim

int main(int argc, char** argv) {
  kinsim::PinNumerics();
  try {
    return kinsim::Main(argc, argv);
  } catch (const kinsim::InputError& e) {
    std::fprintf(stderr, "kinsim: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "kinsim: failure: %s\n", e.what());
    return 3;
  }
}
