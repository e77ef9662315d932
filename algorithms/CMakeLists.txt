# The seed algorithms: one library per family, and kinsim_algorithms, the registry of them all.
kinsim_add_library(kinsim_algorithms_core
  SRCS calib.cc frame.cc registry.cc templates.cc
  PUBLIC_LINK_LIBS kinsim_core Eigen3::Eigen)

kinsim_add_library(kinsim_segmentation
  SRCS segmentation.cc
  PUBLIC_LINK_LIBS kinsim_algorithms_core
  PRIVATE_LINK_LIBS ${PCL_LIBRARIES} opencv_core opencv_imgproc)
target_include_directories(kinsim_segmentation SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(kinsim_segmentation PRIVATE ${PCL_DEFINITIONS})

kinsim_add_library(kinsim_registration
  SRCS registration.cc
  PUBLIC_LINK_LIBS kinsim_algorithms_core
  PRIVATE_LINK_LIBS ${PCL_LIBRARIES})
target_include_directories(kinsim_registration SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(kinsim_registration PRIVATE ${PCL_DEFINITIONS})

kinsim_add_library(kinsim_tracking
  SRCS tracking.cc colorseg.cc opencv_cpu.cc
  PUBLIC_LINK_LIBS kinsim_algorithms_core
  PRIVATE_LINK_LIBS opencv_core opencv_imgproc opencv_video)

kinsim_add_library(kinsim_pose
  SRCS pose.cc
  PUBLIC_LINK_LIBS kinsim_algorithms_core)

kinsim_add_library(kinsim_algorithms
  SRCS builtin.cc pipeline.cc
  PUBLIC_LINK_LIBS kinsim_segmentation kinsim_registration kinsim_tracking kinsim_pose)

# The PCL code is compiled for baseline x86-64, as Debian's PCL libraries are: inline PCL and
# Eigen code instantiated here interposes on the libraries' own and must match it.
if(KINSIM_MARCH_FLAG)
  target_compile_options(kinsim_segmentation PRIVATE -march=x86-64 -mtune=generic)
  target_compile_options(kinsim_registration PRIVATE -march=x86-64 -mtune=generic)
endif()
