# Open3D (Debian's libopen3d-dev), when installed: the fusion bench's reference entries. Its
# inline Eigen code is compiled for baseline x86-64, as Debian's library is (see the PCL families).
kinsim_add_library(kinsim_open3d_reference SRCS open3d_reference.cc PUBLIC_LINK_LIBS kinsim_algorithms_core kinsim_fusion Eigen3::Eigen)
if(Open3D_FOUND)
  message(STATUS "Open3D ${Open3D_VERSION}: kinsim bench fusion compares with it")
  target_link_libraries(kinsim_open3d_reference PRIVATE Open3D::Open3D)
  target_compile_definitions(kinsim_open3d_reference PRIVATE KINSIM_HAVE_OPEN3D)
  if(KINSIM_MARCH_FLAG)
    target_compile_options(kinsim_open3d_reference PRIVATE -march=x86-64 -mtune=generic)
  endif()
endif()

kinsim_add_library(kinsim_harness
  SRCS paths.cc bench.cc progress.cc report_noise.cc soak.cc runner.cc regress.cc templates.cc
       truth/frame.cc truth/planes.cc truth/objects.cc truth/moving.cc truth/random_views.cc truth/symmetry.cc
       truth/calibration.cc truth/surface.cc truth/solids.cc
       eval/tasks.cc eval/planes.cc eval/objects.cc eval/dynamic.cc eval/track.cc eval/register.cc eval/pose.cc
       eval/colorseg.cc eval/skin.cc eval/periodicity.cc eval/figureground.cc eval/pipeline.cc eval/calib.cc eval/fusion.cc eval/prescan.cc eval/nonrigid.cc eval/capture.cc eval/mesh_io.cc
  PUBLIC_LINK_LIBS kinsim_sim kinsim_algorithms kinsim_fusion kinsim_metrics kinsim_reports opencv_core
  PRIVATE_LINK_LIBS yaml-cpp nlohmann_json::nlohmann_json TBB::tbb opencv_imgproc opencv_imgcodecs kinsim_open3d_reference)
target_compile_definitions(kinsim_harness PRIVATE
  KINSIM_SCENARIO_DIR="${KINSIM_SCENARIO_DIR}" KINSIM_VERSION="${PROJECT_VERSION}")

add_executable(kinsim main.cc)
target_link_libraries(kinsim PRIVATE kinsim_harness CLI11::CLI11 TBB::tbb)
target_compile_definitions(kinsim PRIVATE KINSIM_VERSION="${PROJECT_VERSION}")
# The binary sits at the top of the build tree: build/kinsim.
set_target_properties(kinsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
