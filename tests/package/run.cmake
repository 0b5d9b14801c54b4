# Proves two promises of evaluate/: it builds without LibTorch (IDVO_WITH_TORCH=OFF, no CLI,
# no OpenCV/HDF5 needed) and installs as a CMake package that a separate project can use.
# Inputs: SOURCE_DIR, WORK_DIR.
file(REMOVE_RECURSE "${WORK_DIR}")
set(build "${WORK_DIR}/idvo-build")
set(prefix "${WORK_DIR}/prefix")

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "failed (${code}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

run(${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${build}" -G Ninja -DCMAKE_BUILD_TYPE=Release
    -DIDVO_WITH_TORCH=OFF -DIDVO_BUILD_CLI=OFF -DIDVO_BUILD_TESTS=OFF -DIDVO_BUILD_BENCH=OFF)
run(${CMAKE_COMMAND} --build "${build}" --target idvo_evaluate -j 2)
run(${CMAKE_COMMAND} --install "${build}" --prefix "${prefix}" --component evaluate)

file(GLOB_RECURSE exported "${prefix}/lib*/cmake/idvo/*.cmake")
foreach(file ${exported})
  file(READ "${file}" text)
  if(text MATCHES "[Tt]orch|[Oo]pen[Cc][Vv]|[Hh][Dd][Ff]5|TBB")
    message(FATAL_ERROR "the installed package mentions a heavy dependency: ${file}")
  endif()
endforeach()

run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/tests/package/consumer" -B "${WORK_DIR}/consumer-build"
    -G Ninja -DCMAKE_PREFIX_PATH=${prefix})
run(${CMAKE_COMMAND} --build "${WORK_DIR}/consumer-build" -j 2)

# A straight 60 m drive, 1 m per frame; the prediction 2 % too long.
set(gt "")
set(pred "")
foreach(i RANGE 0 60)
  math(EXPR z "${i}")
  math(EXPR zp "${i} * 102")
  string(APPEND gt "1 0 0 0 0 1 0 0 0 0 1 ${z}\n")
  string(APPEND pred "1 0 0 0 0 1 0 0 0 0 1 ${zp}e-2\n")
endforeach()
file(WRITE "${WORK_DIR}/gt.txt" "${gt}")
file(WRITE "${WORK_DIR}/pred.txt" "${pred}")
run("${WORK_DIR}/consumer-build/consumer" "${WORK_DIR}/gt.txt" "${WORK_DIR}/pred.txt")
# 57 windows of 5 frames; scale-aligned snippets are exact; the devkit sees the 2 % (plus
# the one-frame overshoot of each segment: 0.02 * 11/10 and 0.02 * 21/20 -> about 2.1 %).
if(NOT last_output MATCHES "^windows=57 ate=[0-9.e-]+ t_rel=2\\.1")
  message(FATAL_ERROR "unexpected consumer output: ${last_output}")
endif()
message(STATUS "consumer: ${last_output}")
