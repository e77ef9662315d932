// libFuzzer target: arbitrary bytes as a scenario file. The only acceptable outcomes are a
// loaded scenario or an InputError; anything else (a crash, another exception) is a finding.

#include <cstddef>
#include <cstdint>
#include <string>

#include "core/check.h"
#include "sim/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    // Mesh paths resolve next to the seeds (tests/fuzz/corpus), where no mesh lives: the
    // loader's path checks run, assimp is the mesh target's business.
    kinsim::sim::ParseScenario(text, KINSIM_FUZZ_DIR "/fuzz.yaml");
  } catch (const kinsim::InputError&) {
  }
  return 0;
}
