# The iDVO model: networks, view synthesis, losses, DHEM, trainer and inference. The only
# module that includes LibTorch; its public headers for the CLI (options.h, train.h,
# infer.h) do not.
idvo_add_library(model
  SRCS options.cc networks.cc warp.cc dhem.cc icp.cc losses.cc objective.cc odometry.cc batch.cc
       checkpoint.cc readout.cc distributed.cc validation.cc trainer.cc infer.cc
  PUBLIC_LINK_LIBS idvo::dataset idvo::evaluate idvo::evaluate_depth nlohmann_json::nlohmann_json
  PRIVATE_LINK_LIBS ${TORCH_LIBRARIES} idvo::ingest idvo::image idvo::flow opencv_imgproc
  PCH <torch/torch.h> <Eigen/Core> <Eigen/Geometry> <nlohmann/json.hpp> <string> <vector>)
# c10d's Gloo process group (and NCCL's on a CUDA LibTorch) for data-parallel training; the
# c10d headers are included by distributed.cc only.
# (distributed.cc defines USE_C10D_GLOO itself, after the precompiled header.)
if(IDVO_C10D_NCCL)
  set_source_files_properties(distributed.cc PROPERTIES COMPILE_DEFINITIONS USE_C10D_NCCL)
endif()
target_include_directories(idvo_model PRIVATE ${IDVO_GLOO_INCLUDE_DIR})
