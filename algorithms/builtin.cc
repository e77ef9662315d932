#include "algorithms/colorseg.h"
#include "algorithms/dynamic.h"
#include "algorithms/objects.h"
#include "algorithms/pipeline.h"
#include "algorithms/planes.h"
#include "algorithms/pose.h"
#include "algorithms/register.h"
#include "algorithms/registry.h"
#include "algorithms/track.h"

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
    RegisterPipeline(*r);
    return r;
  }();
  return *registry;
}

}  // namespace kinsim::algorithms
