cmake_minimum_required(VERSION 3.22)
project(idvo VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "iDVO: self-supervised monocular VO for road vehicles, data pipeline and evaluation toolkit")

option(IDVO_BUILD_TESTS "Build the GoogleTest suites" ON)
option(IDVO_BUILD_CLI "Build the idvo command-line tool" ON)
option(IDVO_BUILD_BENCH "Build the benchmarks under bench/" ON)
option(IDVO_WITH_TORCH "Find LibTorch and build the modules that need it (model/)" ON)
set(IDVO_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(IdvoHelpers)
include(IdvoDependencies)

add_subdirectory(common)
add_subdirectory(schemas)
add_subdirectory(evaluate)
if(IDVO_BUILD_CLI)
  # The data stages: readers of the KITTI layouts, the synthetic-drive generator.
  add_subdirectory(ingest)
  add_subdirectory(synth)
endif()
if(IDVO_BUILD_CLI)
  add_subdirectory(cli)
endif()
if(IDVO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IDVO_BUILD_BENCH AND IDVO_BUILD_CLI)
  add_subdirectory(bench)
endif()

include(IdvoInstall)
