# The evaluation library: pose and (later) depth metrics for any VO method. Needs Eigen and
# nlohmann_json only, so other projects can use it without LibTorch (see cmake/IdvoInstall).
idvo_add_library(evaluate
  SRCS alignment.cc ape_rpe.cc association.cc error_stats.cc kitti_odometry.cc
       pose_evaluation.cc pose_report.cc smoothness.cc snippet_ate.cc trajectory_io.cc
  PUBLIC_LINK_LIBS idvo::common
  PCH <Eigen/Core> <Eigen/Geometry> <string> <vector>)
