kinsim_add_library(kinsim_core
  SRCS atomic_file.cc numerics.cc
  PUBLIC_LINK_LIBS Eigen3::Eigen)
