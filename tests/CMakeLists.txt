include(GoogleTest)
add_library(kinsim_test_main STATIC test_main.cc)
target_link_libraries(kinsim_test_main PUBLIC GTest::gtest kinsim_core)
target_include_directories(kinsim_test_main PUBLIC ${PROJECT_SOURCE_DIR})

set(KINSIM_TEST_DEFS KINSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" KINSIM_BINARY="$<TARGET_FILE:kinsim>")

# The simulator alone (no algorithms, no harness): CI also runs it under the sanitizers.
kinsim_add_test(sim_test
  SRCS scenario_test.cc motion_test.cc raycaster_test.cc rgb_test.cc determinism_test.cc skin_test.cc
  LINK_LIBS kinsim_sim nlohmann_json::nlohmann_json TBB::tbb
  LABELS quick)
target_compile_definitions(sim_test PRIVATE ${KINSIM_TEST_DEFS})

# Datasets written by the real binary (render, resume, formats).
kinsim_add_test(dataset_test
  SRCS dataset_test.cc
  LINK_LIBS kinsim_sim kinsim_core opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json
  LABELS quick)
target_compile_definitions(dataset_test PRIVATE ${KINSIM_TEST_DEFS})
add_dependencies(dataset_test kinsim)

# The TSDF volume against analytic surfaces.
kinsim_add_test(fusion_test
  SRCS fusion_test.cc
  LINK_LIBS kinsim_fusion kinsim_prescan kinsim_sim TBB::tbb
  LABELS quick)

kinsim_add_test(nonrigid_test
  SRCS nonrigid_test.cc
  LINK_LIBS kinsim_nonrigid kinsim_fusion kinsim_sim Ceres::ceres
  LABELS quick)

# KINECT.md's checks of the noise models (statistics over seeds): the accuracy label.
kinsim_add_test(noise_test
  SRCS noise_test.cc
  LINK_LIBS kinsim_sim kinsim_harness TBB::tbb
  LABELS accuracy)
target_compile_definitions(noise_test PRIVATE ${KINSIM_TEST_DEFS})

# The bad-input corpus through the real binary.
kinsim_add_test(bad_input_test
  SRCS bad_input_test.cc
  LINK_LIBS kinsim_core
  LABELS quick)
target_compile_definitions(bad_input_test PRIVATE ${KINSIM_TEST_DEFS})
add_dependencies(bad_input_test kinsim)

# Soak: memory stays flat over many frames (outside the quick set).
kinsim_add_test(soak_test
  SRCS soak_test.cc
  LINK_LIBS kinsim_harness
  LABELS soak
  TIMEOUT 900)
target_compile_definitions(soak_test PRIVATE ${KINSIM_TEST_DEFS})

# METRICS.md against hand-computed values.
kinsim_add_test(metrics_test
  SRCS metrics_test.cc
  LINK_LIBS kinsim_metrics
  LABELS quick)

# The harness end to end: scoring, the regression gate, sharding, report files.
kinsim_add_test(harness_test
  SRCS harness_test.cc
  LINK_LIBS kinsim_harness GTest::gmock nlohmann_json::nlohmann_json
  LABELS quick
  TIMEOUT 600)
target_compile_definitions(harness_test PRIVATE ${KINSIM_TEST_DEFS})

# Task accuracy over several seeds, end to end (about a minute).
kinsim_add_test(accuracy_test
  SRCS accuracy_test.cc
  LINK_LIBS kinsim_harness kinsim_open3d_reference GTest::gmock
  LABELS accuracy
  TIMEOUT 600)
target_compile_definitions(accuracy_test PRIVATE ${KINSIM_TEST_DEFS})

# Every registered variant against its task interface.
kinsim_add_test(algorithms_test
  SRCS algorithms_test.cc
  LINK_LIBS kinsim_algorithms kinsim_harness kinsim_sim kinsim_metrics GTest::gmock
  LABELS quick)
target_compile_definitions(algorithms_test PRIVATE ${KINSIM_TEST_DEFS})

# Scaling Series pose estimation on synthetic clouds.
kinsim_add_test(pose_test
  SRCS pose_test.cc
  LINK_LIBS kinsim_pose kinsim_metrics
  LABELS quick)

# Seed 001's tracker on rendered people (a few seconds a test): the accuracy label.
kinsim_add_test(nonrigid_tracker_test
  SRCS nonrigid_tracker_test.cc
  LINK_LIBS kinsim_nonrigid kinsim_fusion kinsim_sim kinsim_harness TBB::tbb
  LABELS accuracy)
target_compile_definitions(nonrigid_tracker_test PRIVATE ${KINSIM_TEST_DEFS})

# Seed 001's capture system: known answers (quick) and a rendered rig (a few seconds).
kinsim_add_test(capture_test
  SRCS capture_test.cc
  LINK_LIBS kinsim_capture kinsim_nonrigid kinsim_fusion kinsim_sim kinsim_harness TBB::tbb
  LABELS accuracy)
target_compile_definitions(capture_test PRIVATE ${KINSIM_TEST_DEFS})
