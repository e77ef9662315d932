#pragma once
/// The evaluation layer's public face: the ground truth of a frame (apps/truth/), the
/// evaluator interface (apps/eval/evaluator.h), each task's evaluator and spec (apps/eval/<task>.cc,
/// listed in apps/eval/tasks.cc), and the scoring policy they share (apps/eval/scoring.h).
/// Only this layer reads both the simulator's truth and the algorithms' results.

#include <memory>
#include <string>

#include "algorithms/registry.h"
#include "algorithms/templates.h"
#include "apps/eval/evaluator.h"
#include "apps/eval/pose.h"
#include "apps/tasks.h"
#include "apps/truth/truth.h"
#include "sim/scenario.h"

namespace kinsim::harness {

/// Whether the scenario has ground truth for the task (and the frames it needs): its spec's
/// has_truth, within the scenario's `tasks:` list when it has one.
bool HasTruthFor(const std::string& task, const sim::Scenario& scenario);

/// An evaluator of the variant on the scenario; nullptr for a task the harness cannot score.
/// `templates` is the scenario's template database (register needs it).
std::unique_ptr<TaskEvaluator> MakeEvaluator(const algorithms::Registry& registry,
                                             const algorithms::VariantInfo& variant,
                                             const sim::Scenario& scenario,
                                             const algorithms::TemplateDatabase& templates);

}  // namespace kinsim::harness
