# Inputs: IDVO (the binary), SCRIPT (read_with_h5py.py), WORK_DIR (scratch, recreated).
execute_process(COMMAND /usr/bin/python3 -c "import h5py, numpy" RESULT_VARIABLE has_h5py OUTPUT_QUIET ERROR_QUIET)
if(NOT has_h5py EQUAL 0)
  message("h5py not installed (apt-get install python3-h5py): skipped")
  cmake_language(EXIT 77)
endif()
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
execute_process(COMMAND ${IDVO} -q synth --out ${WORK_DIR}/raw --drives 1 --test-drives 0 --frames 40 --width 310
                        --height 94 --sensors cam2,cam3,depth RESULT_VARIABLE code ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "synth failed: ${err}")
endif()
execute_process(COMMAND ${IDVO} -q prepare --raw ${WORK_DIR}/raw --out ${WORK_DIR}/store.h5 --width 156 --height 48
                RESULT_VARIABLE code ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "prepare failed: ${err}")
endif()
execute_process(COMMAND /usr/bin/python3 ${SCRIPT} ${WORK_DIR}/store.h5 RESULT_VARIABLE code OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
if(NOT code EQUAL 0 OR NOT out MATCHES "^ok 2 [0-9]+ depth 2")
  message(FATAL_ERROR "h5py could not read the store: ${out} ${err}")
endif()
file(REMOVE_RECURSE "${WORK_DIR}")
