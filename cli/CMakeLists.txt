idvo_add_library(cli
  SRCS cli.cc evaluate_depth_command.cc evaluate_pose_command.cc inspect_prepare_command.cc synth_command.cc version_command.cc
  PUBLIC_LINK_LIBS idvo::evaluate idvo::evaluate_depth idvo::synth idvo::dataset
  PRIVATE_LINK_LIBS CLI11::CLI11
  PCH <CLI/CLI.hpp> <Eigen/Core> <string> <vector>)

add_executable(idvo main.cc)
target_link_libraries(idvo PRIVATE idvo_build_settings idvo::cli)
install(TARGETS idvo RUNTIME DESTINATION bin COMPONENT cli)
