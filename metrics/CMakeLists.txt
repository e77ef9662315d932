kinsim_add_library(kinsim_metrics
  SRCS metrics.cc
  PUBLIC_LINK_LIBS kinsim_core Eigen3::Eigen
  PRIVATE_LINK_LIBS TBB::tbb)
