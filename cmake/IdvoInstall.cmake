# Installs the reusable evaluation library as a CMake package:
#   find_package(idvo REQUIRED)  then  target_link_libraries(app PRIVATE idvo::evaluate)
include_guard(GLOBAL)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set_target_properties(idvo_build_settings PROPERTIES EXPORT_NAME build_settings)
install(TARGETS idvo_build_settings idvo_common idvo_evaluate EXPORT idvoTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT evaluate)
foreach(module common evaluate)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${module}/ DESTINATION include/idvo/${module}
          COMPONENT evaluate FILES_MATCHING PATTERN "*.h")
endforeach()
install(DIRECTORY ${PROJECT_BINARY_DIR}/generated/common/ DESTINATION include/idvo/common
        COMPONENT evaluate FILES_MATCHING PATTERN "*.h")
install(EXPORT idvoTargets NAMESPACE idvo:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/idvo
        COMPONENT evaluate)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/idvoConfig.cmake.in
  ${PROJECT_BINARY_DIR}/idvoConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/idvo)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/idvoConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/idvoConfig.cmake ${PROJECT_BINARY_DIR}/idvoConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/idvo COMPONENT evaluate)
