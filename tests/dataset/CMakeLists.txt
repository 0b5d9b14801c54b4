idvo_add_test(dataset SRCS store_test.cc sampler_test.cc prepare_test.cc leakage_test.cc
              LINK_LIBS idvo::dataset idvo::synth idvo::schemas opencv_imgcodecs opencv_imgproc
              GROUPED_SUITES Prepare)

# The store is readable from Python with h5py and numpy alone (Debian's python3-h5py); the
# test builds a small store with the CLI first. Skipped when h5py is missing.
add_test(NAME dataset.store_reads_with_h5py
         COMMAND ${CMAKE_COMMAND} -DIDVO=$<TARGET_FILE:idvo> -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/read_with_h5py.py
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/h5py-test -P ${CMAKE_CURRENT_SOURCE_DIR}/h5py_test.cmake)
set_tests_properties(dataset.store_reads_with_h5py PROPERTIES LABELS dataset SKIP_RETURN_CODE 77)
