# The seed algorithms: a folder (and a library) per task family, file names = task names, and
# kinsim_algorithms, the registry of them all (builtin.cc: one registration line per family).
kinsim_add_library(kinsim_algorithms_core
  SRCS frame.cc registry.cc templates.cc opencv_cpu.cc
  PUBLIC_LINK_LIBS kinsim_core Eigen3::Eigen
  PRIVATE_LINK_LIBS opencv_core)

# kinsim_add_family(NAME SRCS ... [PCL] [LINK_LIBS ...]): a task family's library. PCL
# families are compiled for baseline x86-64, as Debian's PCL libraries are: inline PCL and
# Eigen code instantiated here interposes on the libraries' own and must match it.
function(kinsim_add_family NAME)
  cmake_parse_arguments(ARG "PCL" "" "SRCS;LINK_LIBS" ${ARGN})
  kinsim_add_library(kinsim_${NAME} SRCS ${ARG_SRCS} PUBLIC_LINK_LIBS kinsim_algorithms_core PRIVATE_LINK_LIBS ${ARG_LINK_LIBS})
  if(ARG_PCL)
    target_link_libraries(kinsim_${NAME} PRIVATE ${PCL_LIBRARIES})
    target_include_directories(kinsim_${NAME} SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
    target_compile_definitions(kinsim_${NAME} PRIVATE ${PCL_DEFINITIONS})
    if(KINSIM_MARCH_FLAG)
      target_compile_options(kinsim_${NAME} PRIVATE -march=x86-64 -mtune=generic)
    endif()
  endif()
endfunction()

kinsim_add_family(planes SRCS planes/planes.cc PCL LINK_LIBS opencv_core opencv_imgproc)
kinsim_add_family(objects SRCS objects/objects.cc PCL LINK_LIBS kinsim_planes)
kinsim_add_family(register SRCS register/register.cc PCL)
kinsim_add_family(dynamic SRCS dynamic/dynamic.cc LINK_LIBS opencv_core opencv_imgproc opencv_video)
kinsim_add_family(track SRCS track/track.cc LINK_LIBS opencv_core opencv_imgproc opencv_video)
kinsim_add_family(pose SRCS pose/pose.cc)
kinsim_add_family(colorseg SRCS colorseg/colorseg.cc LINK_LIBS opencv_core opencv_imgproc)
kinsim_add_family(skin SRCS skin/skin.cc)
kinsim_add_family(periodicity SRCS periodicity/periodicity.cc LINK_LIBS kinsim_skin opencv_core opencv_imgproc opencv_video)
kinsim_add_family(figureground SRCS figureground/figureground.cc LINK_LIBS kinsim_periodicity opencv_core opencv_imgproc opencv_ximgproc)
kinsim_add_family(calib SRCS calib/calib.cc LINK_LIBS opencv_core opencv_imgproc opencv_calib3d)
kinsim_add_family(fusion SRCS fusion/tsdf.cc fusion/fusion.cc LINK_LIBS TBB::tbb)
kinsim_add_family(prescan SRCS prescan/prescan.cc LINK_LIBS kinsim_fusion)
kinsim_add_family(nonrigid SRCS nonrigid/deformation_graph.cc nonrigid/tracker.cc LINK_LIBS kinsim_fusion Ceres::ceres TBB::tbb)
if(KINSIM_MARCH_FLAG)  # Ceres' inline Eigen code, as the PCL families': baseline x86-64 like Debian's library
  target_compile_options(kinsim_nonrigid PRIVATE -march=x86-64 -mtune=generic)
endif()
kinsim_add_family(capture SRCS capture/capture.cc LINK_LIBS kinsim_nonrigid kinsim_fusion TBB::tbb)
kinsim_add_family(pipelines SRCS pipelines/pipeline.cc LINK_LIBS kinsim_objects kinsim_register kinsim_dynamic)

kinsim_add_library(kinsim_algorithms
  SRCS builtin.cc
  PUBLIC_LINK_LIBS kinsim_planes kinsim_objects kinsim_register kinsim_dynamic kinsim_track kinsim_pose
                   kinsim_colorseg kinsim_skin kinsim_periodicity kinsim_figureground kinsim_calib kinsim_fusion kinsim_prescan kinsim_nonrigid kinsim_capture kinsim_pipelines)
