#include "algorithms/calib/calib.h"
#include "algorithms/capture/capture.h"
#include "algorithms/colorseg/colorseg.h"
#include "algorithms/dynamic/dynamic.h"
#include "algorithms/figureground/figureground.h"
#include "algorithms/fusion/fusion.h"
#include "algorithms/nonrigid/tracker.h"
#include "algorithms/objects/objects.h"
#include "algorithms/pipelines/pipeline.h"
#include "algorithms/periodicity/periodicity.h"
#include "algorithms/planes/planes.h"
#include "algorithms/prescan/prescan.h"
#include "algorithms/pose/pose.h"
#include "algorithms/register/register.h"
#include "algorithms/registry.h"
#include "algorithms/skin/skin.h"
#include "algorithms/track/track.h"

namespace kinsim::algorithms {

Registry& GlobalRegistry() {
  static Registry* registry = [] {
    auto* r = new Registry;
    RegisterPlanes(*r);
    RegisterObjects(*r);
    RegisterRegistration(*r);
    RegisterDynamic(*r);
    RegisterTrack(*r);
    RegisterPose(*r);
    RegisterColorSeg(*r);
    RegisterSkin(*r);
    RegisterPeriodicity(*r);
    RegisterFigureGround(*r);
    RegisterPipeline(*r);
    RegisterCalib(*r);
    RegisterFusion(*r);
    RegisterPrescan(*r);
    RegisterNonrigid(*r);
    RegisterCapture(*r);
    return r;
  }();
  return *registry;
}

}  // namespace kinsim::algorithms
