# Test helpers shared by every module's suite: temporary folders, the real data folder,
# tolerance matchers and trajectory generators.
add_library(idvo_test_support STATIC test_support.cc)
target_include_directories(idvo_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idvo_test_support PUBLIC idvo::common GTest::gtest PRIVATE idvo_build_settings)
target_compile_definitions(idvo_test_support PUBLIC IDVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_subdirectory(common)
add_subdirectory(evaluate)
if(IDVO_BUILD_CLI)
  add_subdirectory(cli)
endif()
