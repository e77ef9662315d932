kinsim_add_library(kinsim_sim
  SRCS kinect.cc mesh.cc scenario.cc motion.cc noise.cc noise_speckle.cc raycaster.cc rgb_renderer.cc simulator.cc
       dataset.cc
  PUBLIC_LINK_LIBS kinsim_core
  PRIVATE_LINK_LIBS embree TBB::tbb assimp::assimp yaml-cpp nlohmann_json::nlohmann_json
                    PkgConfig::OSMESA opencv_core opencv_imgproc opencv_imgcodecs)
