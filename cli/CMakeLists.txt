idvo_add_library(cli
  SRCS cli.cc evaluate_depth_command.cc evaluate_pose_command.cc inspect_prepare_command.cc report_command.cc synth_command.cc version_command.cc
  PUBLIC_LINK_LIBS idvo::evaluate idvo::evaluate_depth idvo::report idvo::synth idvo::dataset
  PRIVATE_LINK_LIBS CLI11::CLI11
  PCH <CLI/CLI.hpp> <Eigen/Core> <string> <vector>)
if(IDVO_WITH_TORCH)
  # train/infer: the model library's interface is torch-free, so the CLI never parses
  # <torch/torch.h>.
  target_sources(idvo_cli PRIVATE train_infer_command.cc)
  target_link_libraries(idvo_cli PUBLIC idvo::model)
  target_compile_definitions(idvo_cli PRIVATE IDVO_HAVE_MODEL)
endif()

add_executable(idvo main.cc)
target_link_libraries(idvo PRIVATE idvo_build_settings idvo::cli)
install(TARGETS idvo RUNTIME DESTINATION bin COMPONENT cli)
