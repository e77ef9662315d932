# kinsim_add_library(NAME SRCS ... [PUBLIC_LINK_LIBS ...] [PRIVATE_LINK_LIBS ...])
# One folder = one library target = one namespace; includes are rooted at the repository.
function(kinsim_add_library NAME)
  cmake_parse_arguments(ARG "" "" "SRCS;PUBLIC_LINK_LIBS;PRIVATE_LINK_LIBS" ${ARGN})
  add_library(${NAME} STATIC ${ARG_SRCS})
  target_include_directories(${NAME} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${NAME} PUBLIC ${ARG_PUBLIC_LINK_LIBS} PRIVATE ${ARG_PRIVATE_LINK_LIBS})
endfunction()

# kinsim_add_test(NAME SRCS ... [LINK_LIBS ...] [LABELS label] [TIMEOUT seconds])
# A GoogleTest binary registered with CTest test by test, labelled (quick, accuracy, slow).
function(kinsim_add_test NAME)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SRCS;LINK_LIBS;LABELS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_executable(${NAME} ${ARG_SRCS})
  target_link_libraries(${NAME} PRIVATE ${ARG_LINK_LIBS} kinsim_test_main)
  # One label per binary: gtest_discover_tests cannot pass a list-valued property through.
  gtest_discover_tests(${NAME}
    PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT}
    DISCOVERY_TIMEOUT 60)
endfunction()
