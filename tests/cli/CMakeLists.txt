idvo_add_test(cli SRCS evaluate_batch_cli_test.cc evaluate_pose_cli_test.cc field_flags_test.cc
  LINK_LIBS idvo::cli idvo::schemas idvo::dataset opencv_core CLI11::CLI11)

# The installed binary itself: exit statuses as a shell sees them.
add_test(NAME cli.binary_version COMMAND idvo version)
set_tests_properties(cli.binary_version PROPERTIES PASS_REGULAR_EXPRESSION "^idvo [0-9]+\\.[0-9]+\\.[0-9]+")
add_test(NAME cli.binary_bad_input_exits_1
         COMMAND ${CMAKE_COMMAND} -DIDVO=$<TARGET_FILE:idvo> -P ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.cmake)
# `idvo` links no data stage and hands their commands to idvo-data (cli/handover.h).
add_test(NAME cli.binary_hands_data_commands_over_to_idvo_data
         COMMAND ${CMAKE_COMMAND} -DIDVO=$<TARGET_FILE:idvo>
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/binaries-test
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/binaries.cmake)
set_tests_properties(cli.binary_hands_data_commands_over_to_idvo_data PROPERTIES LABELS cli)

# `idvo` starts without LibTorch and hands train/infer over to idvo-model (cli/cli.h).
if(IDVO_WITH_TORCH)
  add_test(NAME cli.binary_hands_train_over_to_idvo_model COMMAND idvo train --help)
  set_tests_properties(cli.binary_hands_train_over_to_idvo_model PROPERTIES
                       PASS_REGULAR_EXPRESSION "--store" LABELS cli)
  add_test(NAME cli.binary_does_not_link_libtorch
           COMMAND sh -c "ldd \"$1\" | grep -q libtorch && exit 1 || exit 0" sh $<TARGET_FILE:idvo>)
  set_tests_properties(cli.binary_does_not_link_libtorch PROPERTIES LABELS cli)
endif()
