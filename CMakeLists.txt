cmake_minimum_required(VERSION 3.25)
project(panflow VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(PANFLOW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PANFLOW_TESTS "Build the tests" ON)
option(PANFLOW_BENCH "Build the benchmarks" ON)
option(PANFLOW_MPI "MPI sweeps (mpirun -n K panflow sweep) when an MPI is installed" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)

add_compile_options(-Wall -Wextra)
if(PANFLOW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(src/core)
add_subdirectory(src/sim)
add_subdirectory(src/dem)
add_subdirectory(src/analysis)
add_subdirectory(src/figures)
add_subdirectory(src/render)
add_subdirectory(src/io)
add_subdirectory(src/app)

if(PANFLOW_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PANFLOW_BENCH)
  add_subdirectory(bench)
endif()

# `cmake --install build/release [--prefix P]`: panflow in P/bin, the scenes
# and the Python package in P/share/panflow, the docs in P/share/doc/panflow.
include(GNUInstallDirs)
install(TARGETS panflow RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/panflow/scenes)
install(DIRECTORY python/ DESTINATION ${CMAKE_INSTALL_DATADIR}/panflow/python
        PATTERN "__pycache__" EXCLUDE PATTERN "*.egg-info" EXCLUDE PATTERN "build" EXCLUDE)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
