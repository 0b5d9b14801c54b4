# The three binaries (cli/handover.h): `idvo` links none of the data stages' libraries and hands
# their commands, unchanged, to idvo-data. Inputs: IDVO (the binary), WORK_DIR (scratch).
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

function(expect_run)
  cmake_parse_arguments(ARG "" "CODE;STDOUT;STDERR" "COMMAND" ${ARGN})
  execute_process(COMMAND ${ARG_COMMAND} RESULT_VARIABLE code OUTPUT_VARIABLE out
                  ERROR_VARIABLE err WORKING_DIRECTORY "${WORK_DIR}")
  if(NOT DEFINED ARG_CODE)
    set(ARG_CODE 0)
  endif()
  if(NOT code EQUAL ARG_CODE)
    message(FATAL_ERROR "${ARG_COMMAND}: exit ${code}, expected ${ARG_CODE}\n${out}\n${err}")
  endif()
  if(ARG_STDOUT AND NOT out MATCHES "${ARG_STDOUT}")
    message(FATAL_ERROR "${ARG_COMMAND}: stdout does not match ${ARG_STDOUT}:\n${out}")
  endif()
  if(ARG_STDERR AND NOT err MATCHES "${ARG_STDERR}")
    message(FATAL_ERROR "${ARG_COMMAND}: stderr does not match ${ARG_STDERR}:\n${err}")
  endif()
endfunction()

# What the dynamic loader maps for `idvo`: the C and C++ runtimes only (and a sanitizer's
# runtime in a sanitizer build, scripts/sanitize.sh).
execute_process(COMMAND readelf -d "${IDVO}" OUTPUT_VARIABLE dynamic RESULT_VARIABLE code)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "readelf failed on ${IDVO}")
endif()
string(REGEX MATCHALL "Shared library: \\[[^]]+\\]" needed "${dynamic}")
foreach(library ${needed})
  if(NOT library MATCHES "\\[(libstdc\\+\\+|libm|libgcc_s|libc|ld-linux[^]]*|libasan|libubsan|libtsan)\\.so")
    message(FATAL_ERROR "idvo links ${library}: the light binary must not (cli/handover.h)")
  endif()
endforeach()

# The data stages' commands, handed over: their own --help, their own work.
expect_run(COMMAND "${IDVO}" synth --help STDOUT "--layout")
expect_run(COMMAND "${IDVO}" evaluate depth --help STDOUT "--gt-cache")
expect_run(COMMAND "${IDVO}" evaluate presets STDOUT "eigen-garg-median")
expect_run(COMMAND "${IDVO}" --help STDOUT "synth.*prepare.*inspect.*train.*infer.*evaluate.*report")

# evaluate pose runs in idvo itself, and with --report in idvo-data (the same numbers).
set(gt "")
foreach(i RANGE 0 30)
  string(APPEND gt "1 0 0 0 0 1 0 0 0 0 1 ${i}\n")
endforeach()
file(WRITE "${WORK_DIR}/gt.txt" "${gt}")
expect_run(COMMAND "${IDVO}" evaluate pose --gt gt.txt --pred gt.txt --json a.json)
expect_run(COMMAND "${IDVO}" evaluate pose --gt gt.txt --pred gt.txt --json b.json
                   --report b.html)
if(NOT EXISTS "${WORK_DIR}/b.html")
  message(FATAL_ERROR "evaluate pose --report wrote no page")
endif()
file(READ "${WORK_DIR}/a.json" a)
file(READ "${WORK_DIR}/b.json" b)
if(NOT a STREQUAL b)
  message(FATAL_ERROR "evaluate pose in idvo and in idvo-data differ")
endif()

# A config file for several commands: each binary checks the sections it runs.
file(WRITE "${WORK_DIR}/flags.toml" "[evaluate.pose]\nalign = \"se3\"\n[synth]\nframes = 20\n")
expect_run(COMMAND "${IDVO}" --config flags.toml evaluate pose --gt gt.txt --pred gt.txt
           STDOUT "se3")
file(WRITE "${WORK_DIR}/bad.toml" "[synth]\nframez = 20\n")
expect_run(COMMAND "${IDVO}" --config bad.toml synth --out s CODE 2
           STDERR "unknown key \"framez\" in section \\[synth\\]")

# Without idvo-data, one line saying where the command runs.
expect_run(COMMAND ${CMAKE_COMMAND} -E env IDVO_DATA_BINARY=${WORK_DIR}/none "${IDVO}" synth
                   --out s CODE 1 STDERR "none: is missing: this command runs in idvo-data")

# The handed-over process runs with glibc's huge-page heap (cli/handover.h): added to the
# caller's own tunables, left alone where the caller sets hugetlb or IDVO_NO_HUGE_HEAP.
file(WRITE "${WORK_DIR}/show-tunables" "#!/bin/sh\necho \"tunables=[$GLIBC_TUNABLES]\"\n")
file(CHMOD "${WORK_DIR}/show-tunables" PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE)
set(show IDVO_DATA_BINARY=${WORK_DIR}/show-tunables)
expect_run(COMMAND ${CMAKE_COMMAND} -E env --unset=GLIBC_TUNABLES --unset=IDVO_NO_HUGE_HEAP ${show}
                   "${IDVO}" synth STDOUT "tunables=\\[glibc.malloc.hugetlb=1\\]")
expect_run(COMMAND ${CMAKE_COMMAND} -E env --unset=IDVO_NO_HUGE_HEAP
                   GLIBC_TUNABLES=glibc.malloc.arena_max=2 ${show} "${IDVO}" synth
                   STDOUT "tunables=\\[glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1\\]")
expect_run(COMMAND ${CMAKE_COMMAND} -E env --unset=IDVO_NO_HUGE_HEAP
                   GLIBC_TUNABLES=glibc.malloc.hugetlb=0 ${show} "${IDVO}" synth
                   STDOUT "tunables=\\[glibc.malloc.hugetlb=0\\]")
expect_run(COMMAND ${CMAKE_COMMAND} -E env --unset=GLIBC_TUNABLES IDVO_NO_HUGE_HEAP=1 ${show}
                   "${IDVO}" synth STDOUT "tunables=\\[\\]")
