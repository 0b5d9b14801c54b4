# Test helpers shared by every module's suite: temporary folders, the real data folder,
# tolerance matchers and trajectory generators.
add_library(idvo_test_support STATIC test_support.cc)
target_include_directories(idvo_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idvo_test_support PUBLIC idvo::common GTest::gtest PRIVATE idvo_build_settings)
target_compile_definitions(idvo_test_support PUBLIC IDVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_subdirectory(common)
add_subdirectory(evaluate)
if(IDVO_BUILD_CLI)
  add_subdirectory(image)
  add_subdirectory(ingest)
  add_subdirectory(flow)
  add_subdirectory(dataset)
  add_subdirectory(synth)
  add_subdirectory(evaluate_depth)
  add_subdirectory(report)
  add_subdirectory(cli)
  add_subdirectory(fuzz)
  if(TARGET idvo_python)
    add_subdirectory(python)
  endif()
  if(IDVO_WITH_TORCH)
    add_subdirectory(model)
    # SIGKILL during every command that writes (scripts/faults.py; its long form, 20 kills per
    # command, is a script run whose figures the README gives): one kill per command here, and
    # one full disk and one read-only folder (as root; skipped otherwise).
    find_package(Python3 COMPONENTS Interpreter)
    if(Python3_Interpreter_FOUND)
      add_test(NAME faults.every_writing_command
               COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/faults.py --kills 1 --disk-full --fractions 0.3
                       --seed 2 --build ${PROJECT_BINARY_DIR})
      set_tests_properties(faults.every_writing_command PROPERTIES LABELS faults TIMEOUT 600)
    endif()
  endif()
endif()

# evaluate/ without LibTorch, installed and used from a separate project (about a minute).
add_test(NAME package.evaluate_without_torch_installs_and_links
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package-test
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run.cmake)
set_tests_properties(package.evaluate_without_torch_installs_and_links PROPERTIES LABELS package TIMEOUT 600)
