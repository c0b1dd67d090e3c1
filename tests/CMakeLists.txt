find_package(GTest REQUIRED)
if(PANFLOW_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
include(GoogleTest)
# One test binary per module from tests/<module>/*.cpp; files named slow_*.cpp
# go into test_<module>_slow, labelled "slow" (skipped by the sanitizer run).
function(panflow_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE tomlplusplus::tomlplusplus panflow_sim panflow_dem panflow_analysis panflow_io panflow_figures panflow_render GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PANFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PANFLOW_BINARY="$<TARGET_FILE:panflow>")
  if(PANFLOW_MPI AND MPI_CXX_FOUND)
    target_compile_definitions(${name} PRIVATE PANFLOW_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
  add_dependencies(${name} panflow)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS ${label})
endfunction()

foreach(module core sim dem analysis figures render io app)
  file(GLOB all CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  file(GLOB slow CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/slow_*.cpp)
  set(fast ${all})
  if(slow)
    list(REMOVE_ITEM fast ${slow})
    panflow_test(test_${module}_slow slow ${slow})
  endif()
  if(fast)
    panflow_test(test_${module} fast ${fast})
  endif()
endforeach()

# test_app drives runs in-process too (the run loop and the movie, with its
# stage hooks), beside running the panflow binary.
target_link_libraries(test_app PRIVATE panflow_app)

# test_io compares the encoder's colour conversion with libswscale's.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SWSCALE REQUIRED IMPORTED_TARGET libswscale)
target_link_libraries(test_io PRIVATE PkgConfig::SWSCALE)
