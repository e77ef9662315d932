kinsim_add_library(kinsim_sim
  SRCS kinect.cc mesh.cc scenario.cc motion.cc noise.cc noise_speckle.cc raycaster.cc rgb_renderer.cc simulator.cc
       dataset.cc skin.cc human.cc
  PUBLIC_LINK_LIBS kinsim_core
  PRIVATE_LINK_LIBS embree TBB::tbb assimp::assimp yaml-cpp nlohmann_json::nlohmann_json
                    PkgConfig::OSMESA opencv_core opencv_imgproc opencv_imgcodecs)

# The per-pixel noise loops read no errno and no floating-point exception flags. Without these,
# every std::sqrt keeps a branch to the library call, and a division under a condition stays a
# branch, so no loop with either vectorizes. Values are unchanged (IEEE results either way).
set_source_files_properties(noise.cc noise_speckle.cc PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
