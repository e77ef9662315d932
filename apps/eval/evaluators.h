#pragma once
/// Each task's spec (apps/tasks.h), defined beside its evaluator in apps/eval/<task>.cc and
/// listed once in apps/eval/tasks.cc.

#include "apps/eval/evaluator.h"
#include "apps/tasks.h"

namespace kinsim::harness {

TaskSpec PlanesTask();
TaskSpec ObjectsTask();
TaskSpec DynamicTask();
TaskSpec TrackTask();
TaskSpec RegisterTask();
TaskSpec PoseTask();
TaskSpec ColorSegTask();
TaskSpec SkinTask();
TaskSpec PeriodicityTask();
TaskSpec FigureGroundTask();
TaskSpec PipelineTask();
TaskSpec CalibTask();
TaskSpec FusionTask();
TaskSpec PrescanTask();
TaskSpec NonrigidTask();
TaskSpec CaptureTask();

}  // namespace kinsim::harness
