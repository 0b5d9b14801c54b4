idvo_add_test(cli SRCS evaluate_pose_cli_test.cc LINK_LIBS idvo::cli idvo::schemas)

# The installed binary itself: exit statuses as a shell sees them.
add_test(NAME cli.binary_version COMMAND idvo version)
set_tests_properties(cli.binary_version PROPERTIES PASS_REGULAR_EXPRESSION "^idvo [0-9]+\\.[0-9]+\\.[0-9]+")
add_test(NAME cli.binary_bad_input_exits_1
         COMMAND ${CMAKE_COMMAND} -DIDVO=$<TARGET_FILE:idvo> -P ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.cmake)
