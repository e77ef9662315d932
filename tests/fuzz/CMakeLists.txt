# libFuzzer targets (clang only): configure a separate tree with
#   CC=clang-14 CXX=clang++-14 cmake -B build-fuzz -DKINSIM_FUZZ=ON -DKINSIM_BUILD_TESTS=OFF
foreach(target scenario_fuzz mesh_fuzz)
  add_executable(${target} ${target}.cc)
  target_link_libraries(${target} PRIVATE kinsim_sim)
  target_compile_definitions(${target} PRIVATE KINSIM_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}/corpus")
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
