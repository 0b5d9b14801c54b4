# The Python front end: `import idvo` (schemas: the same JSON documents as the CLI). Two
# extension modules, so that `import idvo` loads only Eigen-only code: _idvo (poses, over
# idvo::evaluate) and _idvo_depth (depth, over idvo::evaluate_depth: OpenCV and HDF5), loaded
# on the first idvo.evaluate_depth() call. The package is assembled in
# <build>/python/idvo (PYTHONPATH=<build>/python) and installed into IDVO_PYTHON_INSTALL_DIR.
# Debian's interpreter by default (its numpy, h5py and torch are the ones the tests use), not
# whichever python3 comes first on PATH.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "idvo: Python module not built (needs python3-dev and pybind11-dev)")
  return()
endif()

# Relative to the install prefix: Debian's lib/python3/dist-packages for a /usr prefix.
if(NOT DEFINED IDVO_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c
            "import sysconfig; s = 'deb_system' if 'deb_system' in sysconfig.get_scheme_names() else 'posix_prefix'; print(sysconfig.get_path('platlib', s, {'platbase': '', 'base': ''}).lstrip('/'))"
    OUTPUT_VARIABLE detected OUTPUT_STRIP_TRAILING_WHITESPACE)
  # Not cached: it follows the interpreter (give -DIDVO_PYTHON_INSTALL_DIR=... to choose).
  set(IDVO_PYTHON_INSTALL_DIR "${detected}")
endif()

set(package_dir ${PROJECT_BINARY_DIR}/python/idvo)
set(python_sources __init__.py store.py)

pybind11_add_module(idvo_python_pose MODULE NO_EXTRAS src/pose_module.cc src/bindings.cc)
target_link_libraries(idvo_python_pose PRIVATE idvo_build_settings idvo::evaluate)
set_target_properties(idvo_python_pose PROPERTIES OUTPUT_NAME _idvo
                      LIBRARY_OUTPUT_DIRECTORY ${package_dir})
set(modules idvo_python_pose)
if(TARGET idvo_evaluate_depth)
  pybind11_add_module(idvo_python_depth MODULE NO_EXTRAS src/depth_module.cc src/bindings.cc)
  target_link_libraries(idvo_python_depth PRIVATE idvo_build_settings idvo::evaluate_depth
                                                  opencv_core)
  set_target_properties(idvo_python_depth PROPERTIES OUTPUT_NAME _idvo_depth
                        LIBRARY_OUTPUT_DIRECTORY ${package_dir})
  list(APPEND modules idvo_python_depth)
endif()

set(copied "")
foreach(file ${python_sources})
  add_custom_command(OUTPUT ${package_dir}/${file}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/idvo/${file}
                             ${package_dir}/${file}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/idvo/${file})
  list(APPEND copied ${package_dir}/${file})
endforeach()
add_custom_target(idvo_python ALL DEPENDS ${copied} ${modules})
set(IDVO_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "The interpreter the package is built for")
set(IDVO_PYTHON_INSTALL_DIR ${IDVO_PYTHON_INSTALL_DIR} PARENT_SCOPE)

install(TARGETS ${modules} LIBRARY DESTINATION ${IDVO_PYTHON_INSTALL_DIR}/idvo COMPONENT python)
install(FILES ${copied} DESTINATION ${IDVO_PYTHON_INSTALL_DIR}/idvo COMPONENT python)
