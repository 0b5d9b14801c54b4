# The evaluation library: pose and (later) depth metrics for any VO method. Needs Eigen and
# nlohmann_json only, so other projects can use it without LibTorch (see cmake/IdvoInstall).
idvo_add_library(evaluate
  SRCS alignment.cc ape_rpe.cc association.cc batch.cc error_stats.cc kitti_odometry.cc pose_presets.cc
       outputs.cc pose_evaluation.cc pose_import.cc pose_report.cc smoothness.cc snippet_ate.cc
       trajectory_io.cc
  PUBLIC_LINK_LIBS idvo::common
  PCH <Eigen/Core> <Eigen/Geometry> <string> <vector>)

# Depth evaluation (Eigen split): needs the KITTI readers, OpenCV and HDF5, so it is its own
# library; the pose library above stays Eigen-only.
if(IDVO_BUILD_CLI)
  idvo_add_library(evaluate_depth
    SRCS depth_evaluation.cc depth_ground_truth.cc depth_metrics.cc depth_presets.cc npy.cc
    PUBLIC_LINK_LIBS idvo::common idvo::ingest opencv_core
    PRIVATE_LINK_LIBS idvo::h5 TBB::tbb idvo::image opencv_imgproc nlohmann_json::nlohmann_json
    PCH <Eigen/Core> <opencv2/core.hpp> <string> <vector>)
endif()
