// libFuzzer target: arbitrary bytes as a mesh file through assimp. The first byte picks the
// format (OBJ, PLY, STL, OFF, glTF); the rest is the file. Acceptable: a mesh or an InputError.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "core/check.h"
#include "sim/mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* kExt[] = {".obj", ".ply", ".stl", ".off", ".gltf"};
  const std::string file = "/tmp/kinsim_mesh_fuzz_" + std::to_string(::getpid()) + kExt[data[0] % 5];
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  try {
    const kinsim::sim::Mesh mesh = kinsim::sim::LoadMeshFile(file, 1.0);
    KINSIM_DEMAND(mesh.TriangleCount() > 0);
  } catch (const kinsim::InputError&) {
  }
  return 0;
}
