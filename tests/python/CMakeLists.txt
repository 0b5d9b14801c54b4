# The Python package, tested with pytest (Debian's python3-pytest) against the CLI: every
# file runs as one ctest test, with the package from <build>/python on PYTHONPATH.
execute_process(COMMAND ${IDVO_PYTHON_EXECUTABLE} -c "import pytest, numpy"
                RESULT_VARIABLE has_pytest OUTPUT_QUIET ERROR_QUIET)
if(NOT has_pytest EQUAL 0)
  message(STATUS "idvo: Python tests not registered (needs python3-pytest and python3-numpy)")
  return()
endif()

# idvo_add_pytest(NAME FILE [ENVIRONMENT VAR=VALUE ...] [TIMEOUT s])
function(idvo_add_pytest NAME FILE)
  cmake_parse_arguments(ARG "" "TIMEOUT" "ENVIRONMENT" ${ARGN})
  add_test(NAME python.${NAME}
           COMMAND ${IDVO_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/${FILE})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set_tests_properties(python.${NAME} PROPERTIES LABELS python TIMEOUT ${ARG_TIMEOUT}
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;IDVO=$<TARGET_FILE:idvo>;IDVO_SOURCE_DIR=${PROJECT_SOURCE_DIR};IDVO_BINARY_DIR=${PROJECT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1;${ARG_ENVIRONMENT}")
endfunction()

idvo_add_pytest(evaluate test_evaluate.py)
idvo_add_pytest(depth test_depth.py)
# cmake --install, the .deb (cpack) and pip, each importing and running the KITTI 00 example
# away from the build tree (about a minute).
idvo_add_pytest(install test_install.py TIMEOUT 600
                ENVIRONMENT IDVO_PYTHON_INSTALL_DIR=${IDVO_PYTHON_INSTALL_DIR})
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/store.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/store.cmake)
endif()
