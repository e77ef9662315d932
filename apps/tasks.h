#pragma once
/// Everything the harness knows of a task, in one place: whether a scenario has ground truth
/// for it, its evaluator, what it needs from the harness, its cost, and every metric key its
/// evaluator writes (direction, unit, gated, a line of doc; METRICS.md has the definitions).
/// The runner, `kinsim list metrics`, the regression gate and the conformance suite read these
/// specs and never switch on a task's name. Adding a task is its evaluator and one entry in
/// TaskSpecs() (apps/eval/tasks.cc).

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "algorithms/registry.h"
#include "algorithms/templates.h"
#include "metrics/metrics.h"
#include "reports/report.h"
#include "sim/scenario.h"

namespace kinsim::harness {

class TaskEvaluator;

/// One key of report.json's `metrics` that a task's evaluator writes.
struct MetricSpec {
  std::string key;
  metrics::Direction direction = metrics::Direction::kLower;
  std::string unit;   // "m", "deg", "px", "frames", "m/frame^2"; empty for a count, fraction or ratio
  bool gated = true;  // the regression gate compares it against the baseline
  std::string doc;
  /// The worst value a higher-is-better metric can take (0 for rates and counts; -inf for
  /// MOTA, which goes negative): a baseline at it can only improve (the gate counts those).
  double floor = 0;
};

/// What an evaluator is made from.
struct EvaluatorInputs {
  const algorithms::Registry& registry;
  const algorithms::VariantInfo& variant;
  const sim::Scenario& scenario;
  const algorithms::TemplateDatabase& templates;  // empty unless the task needs_templates
};

struct TaskSpec {
  std::string name;
  std::string doc;
  /// The runner builds the scenario's template database (seed 000's registration) first.
  bool needs_templates = false;
  /// Whether the scenario has ground truth (and the frames) for the task; the scenario's own
  /// `tasks:` list is applied on top (HasTruthFor).
  bool (*has_truth)(const sim::Scenario&) = nullptr;
  std::unique_ptr<TaskEvaluator> (*make_evaluator)(const EvaluatorInputs&) = nullptr;
  std::vector<MetricSpec> metrics;
  /// The runner's cost estimate, in units of one frame of a typical variant (it orders the jobs
  /// longest first, so that the long ones do not run alone at the end, and drives the ETA):
  /// each frame costs cost_per_frame, plus this much per seed, plus this much per random pose
  /// on the scenario's own seed.
  double cost_per_frame = 1;
  double cost_per_seed = 0;
  double cost_per_random_pose = 0;
  /// The task takes every sensor of the scenario (TaskEvaluator::FrameOfRig); otherwise its
  /// evaluator sees the first sensor's frame.
  bool takes_rig = false;
};

/// Every task, in the order `kinsim list metrics` prints them.
const std::vector<TaskSpec>& TaskSpecs();
/// nullptr for an unknown task.
const TaskSpec* FindTaskSpec(const std::string& task);
/// The spec of a task that must exist (a registered variant's): std::logic_error otherwise.
const TaskSpec& TaskSpecOf(const std::string& task);
/// The key's spec within the task's; nullptr when the task does not write it.
const MetricSpec* FindMetric(const TaskSpec& task, const std::string& key);
/// The spec of a key a task's evaluator wrote: std::logic_error when its spec does not declare
/// it (the specs and the evaluators must not drift apart).
const MetricSpec& MetricOf(const std::string& task, const std::string& key);
/// `kinsim list metrics`: each task with its doc, then a line per key (key, direction, unit,
/// gated or not, doc).
std::string MetricsListing();
/// MetricOf as the report writer takes it.
reports::MetricInfo MetricInfoFor(const std::string& task, const std::string& key);

}  // namespace kinsim::harness
