# Helpers that keep every module's CMakeLists.txt the same shape.
include_guard(GLOBAL)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(IDVO_CCACHE ccache)
if(IDVO_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${IDVO_CCACHE}")
endif()

# Settings every project target gets (never global flags).
add_library(idvo_build_settings INTERFACE)
target_compile_features(idvo_build_settings INTERFACE cxx_std_17)
target_compile_definitions(idvo_build_settings INTERFACE EIGEN_DONT_PARALLELIZE)
target_compile_options(idvo_build_settings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
if(IDVO_SANITIZE)
  target_compile_options(idvo_build_settings INTERFACE -fsanitize=${IDVO_SANITIZE} -fno-omit-frame-pointer)
  target_link_options(idvo_build_settings INTERFACE -fsanitize=${IDVO_SANITIZE})
endif()

# idvo_add_library(NAME SRCS a.cc b.cc PUBLIC_LINK_LIBS ... PRIVATE_LINK_LIBS ... PCH <hdr> ...)
# Creates static library idvo_<NAME> with alias idvo::<NAME>; includes are written from the
# repository root ("evaluate/ape.h").
function(idvo_add_library NAME)
  cmake_parse_arguments(ARG "" "" "SRCS;PUBLIC_LINK_LIBS;PRIVATE_LINK_LIBS;PCH" ${ARGN})
  set(target idvo_${NAME})
  add_library(${target} STATIC ${ARG_SRCS})
  add_library(idvo::${NAME} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${NAME} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
    $<INSTALL_INTERFACE:include/idvo>)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_LINK_LIBS}
                                  PRIVATE idvo_build_settings ${ARG_PRIVATE_LINK_LIBS})
  target_compile_features(${target} PUBLIC cxx_std_17)
  if(ARG_PCH)
    target_precompile_headers(${target} PRIVATE ${ARG_PCH})
  endif()
endfunction()

# idvo_add_test(NAME SRCS ... LINK_LIBS ... [GROUPED_SUITES suite...]): one GoogleTest binary
# per module, each TEST registered with CTest so `ctest -j2` spreads them over both cores.
# A suite listed in GROUPED_SUITES runs as one CTest test (one process), for suites whose
# SetUpTestSuite builds an expensive shared fixture.
function(idvo_add_test NAME)
  cmake_parse_arguments(ARG "" "" "SRCS;LINK_LIBS;GROUPED_SUITES" ${ARGN})
  set(target idvo_${NAME}_tests)
  add_executable(${target} ${ARG_SRCS})
  target_link_libraries(${target} PRIVATE idvo_build_settings idvo_test_support ${ARG_LINK_LIBS}
                                          GTest::gtest GTest::gtest_main)
  set(grouped "")
  foreach(suite ${ARG_GROUPED_SUITES})
    add_test(NAME ${NAME}.${suite} COMMAND ${target} --gtest_filter=${suite}.*)
    set_tests_properties(${NAME}.${suite} PROPERTIES LABELS ${NAME})
    list(APPEND grouped "${suite}.*")
  endforeach()
  if(grouped)
    list(JOIN grouped ":" patterns)
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${patterns}"
                         PROPERTIES LABELS ${NAME})
  else()
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${NAME})
  endif()
endfunction()
