// The task specs, one line per task, and what the harness asks of them.
#include <algorithm>
#include <sstream>

#include "apps/eval/evaluators.h"
#include "apps/evaluate.h"
#include "apps/eval/scoring.h"

namespace kinsim::harness {

const std::vector<TaskSpec>& TaskSpecs() {
  // One line per task, in the order `kinsim list metrics` prints them.
  static const std::vector<TaskSpec> specs = {PlanesTask(), ObjectsTask(), DynamicTask(), TrackTask(), RegisterTask(),
                                              PoseTask(),   ColorSegTask(), SkinTask(), PeriodicityTask(), FigureGroundTask(), PipelineTask(), CalibTask(), FusionTask(), PrescanTask(), NonrigidTask(),
                                              CaptureTask()};
  return specs;
}

const TaskSpec* FindTaskSpec(const std::string& task) {
  for (const auto& t : TaskSpecs())
    if (t.name == task) return &t;
  return nullptr;
}

const TaskSpec& TaskSpecOf(const std::string& task) {
  if (const TaskSpec* t = FindTaskSpec(task)) return *t;
  throw std::logic_error("task '" + task + "' has no spec (apps/eval/tasks.cc, TaskSpecs)");
}

const MetricSpec* FindMetric(const TaskSpec& task, const std::string& key) {
  for (const auto& m : task.metrics)
    if (m.key == key) return &m;
  return nullptr;
}

const MetricSpec& MetricOf(const std::string& task, const std::string& key) {
  const MetricSpec* m = FindMetric(TaskSpecOf(task), key);
  if (!m) throw std::logic_error("task '" + task + "' wrote metric '" + key + "', which its spec does not declare");
  return *m;
}

std::string MetricsListing() {
  std::string out;
  char line[512];
  for (const auto& t : TaskSpecs()) {
    out += t.name + ": " + t.doc + "\n";
    for (const auto& m : t.metrics) {
      std::snprintf(line, sizeof line, "  %-28s %-6s %-9s %-8s %s\n", m.key.c_str(),
                    m.direction == kLower ? "lower" : "higher", m.unit.empty() ? "-" : m.unit.c_str(),
                    m.gated ? "gated" : "ungated", m.doc.c_str());
      out += line;
    }
  }
  return out;
}

reports::MetricInfo MetricInfoFor(const std::string& task, const std::string& key) {
  const MetricSpec& m = MetricOf(task, key);
  return {m.direction, m.gated};
}

bool HasTruthFor(const std::string& task, const sim::Scenario& scenario) {
  if (!scenario.tasks.empty() && std::find(scenario.tasks.begin(), scenario.tasks.end(), task) == scenario.tasks.end())
    return false;
  const TaskSpec* spec = FindTaskSpec(task);
  return spec && spec->has_truth(scenario);
}

std::unique_ptr<TaskEvaluator> MakeEvaluator(const algorithms::Registry& registry,
                                             const algorithms::VariantInfo& variant,
                                             const sim::Scenario& scenario,
                                             const algorithms::TemplateDatabase& templates) {
  if (!HasTruthFor(variant.task, scenario)) return nullptr;
  return TaskSpecOf(variant.task).make_evaluator({registry, variant, scenario, templates});
}

}  // namespace kinsim::harness
