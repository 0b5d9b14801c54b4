# The iDVO model: networks, view synthesis, losses, DHEM, trainer and inference. The only
# module that includes LibTorch; its public headers for the CLI (options.h, train.h,
# infer.h) do not.
idvo_add_library(model
  SRCS options.cc networks.cc warp.cc dhem.cc icp.cc losses.cc objective.cc odometry.cc batch.cc
       checkpoint.cc readout.cc trainer.cc infer.cc
  PUBLIC_LINK_LIBS idvo::dataset idvo::evaluate idvo::evaluate_depth nlohmann_json::nlohmann_json
  PRIVATE_LINK_LIBS ${TORCH_LIBRARIES} idvo::ingest idvo::image idvo::flow opencv_imgproc
  PCH <torch/torch.h> <Eigen/Core> <Eigen/Geometry> <nlohmann/json.hpp> <string> <vector>)
