kinsim_add_library(kinsim_reports
  SRCS report.cc
  PUBLIC_LINK_LIBS kinsim_core
  PRIVATE_LINK_LIBS kinsim_metrics nlohmann_json::nlohmann_json)
