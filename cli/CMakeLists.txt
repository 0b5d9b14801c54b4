# The CLI in three binaries, so that a command loads only what it uses (cli/handover.h):
# idvo (cli_core: the pose evaluation, Eigen only), idvo-data (cli: + the data stages,
# OpenCV, HDF5, TBB, librsvg) and idvo-model (cli_model: + LibTorch).
idvo_add_library(cli_core
  SRCS cli.cc data_hooks.cc evaluate_batch_command.cc evaluate_pose_command.cc handover.cc
       leakage_flags.cc manifest_file.cc version_command.cc
  PUBLIC_LINK_LIBS idvo::evaluate
  PRIVATE_LINK_LIBS CLI11::CLI11 toml11::toml11
  PCH <CLI/CLI.hpp> <Eigen/Core> <string> <vector>)
idvo_add_library(cli
  SRCS data_stages.cc evaluate_depth_command.cc evaluate_presets_command.cc
       inspect_prepare_command.cc leakage_check.cc report_command.cc synth_command.cc
  PUBLIC_LINK_LIBS idvo::cli_core idvo::evaluate_depth idvo::report idvo::synth idvo::dataset
  PRIVATE_LINK_LIBS CLI11::CLI11 toml11::toml11
  PCH <CLI/CLI.hpp> <Eigen/Core> <string> <vector>)
add_executable(idvo main.cc)
target_link_libraries(idvo PRIVATE idvo_build_settings idvo::cli_core)
add_executable(idvo-data data_main.cc)
target_link_libraries(idvo-data PRIVATE idvo_build_settings idvo::cli)
install(TARGETS idvo idvo-data RUNTIME DESTINATION bin COMPONENT cli)
# Every command but the pose evaluation runs in idvo-data: build it whenever idvo is built.
add_dependencies(idvo idvo-data)

if(IDVO_WITH_TORCH)
  # train/infer: the model library's interface is torch-free, so the CLI never parses
  # <torch/torch.h>. They live in idvo-model, so that `idvo` itself starts without loading
  # LibTorch (~0.9 s and ~150 MB on this machine) and hands them over (cli/cli.h).
  idvo_add_library(cli_model
    SRCS train_infer_command.cc
    PUBLIC_LINK_LIBS idvo::cli idvo::model
    PRIVATE_LINK_LIBS CLI11::CLI11
    PCH <CLI/CLI.hpp> <string> <vector>)
  add_executable(idvo-model model_main.cc)
  target_link_libraries(idvo-model PRIVATE idvo_build_settings idvo::cli_model)
  install(TARGETS idvo-model RUNTIME DESTINATION bin COMPONENT cli)
  # `idvo train` needs it: build it whenever idvo is built.
  add_dependencies(idvo idvo-model)
endif()
