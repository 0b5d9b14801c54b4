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

# A Debian package of everything `cmake --install` installs (the executables, the library and
# its CMake package, the Python package): `cpack -G DEB` in the build folder writes
# idvo_<version>_<arch>.deb, and `apt install ./idvo_*.deb` pulls its dependencies by name
# (the shared libraries' packages found by dpkg-shlibdeps, and the Python ones named here).
set(CPACK_PACKAGE_NAME idvo)
set(CPACK_PACKAGE_VENDOR "idvo developers")
set(CPACK_PACKAGE_CONTACT "idvo developers <idvo@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3 (>= 3.11), python3 (<< 3.12), python3-numpy")
# The C++ package's headers need Eigen and nlohmann-json; idvo.store needs h5py, and its
# SnippetDataset PyTorch.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-h5py, libeigen3-dev, nlohmann-json3-dev")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3-torch")
set(CPACK_GENERATOR DEB)
include(CPack)
