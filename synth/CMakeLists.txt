# The synthetic KITTI generator: smooth vehicle motion with stops, a procedural street,
# exact ray casting of cameras and Velodyne, writers of the raw and odometry layouts.
idvo_add_library(synth
  SRCS motion.cc world.cc shading.cc rig.cc render.cc screen_bins.cc synth.cc
  PUBLIC_LINK_LIBS idvo::ingest opencv_core
  PRIVATE_LINK_LIBS TBB::tbb idvo::image opencv_imgproc nlohmann_json::nlohmann_json
  PCH <Eigen/Core> <Eigen/Geometry> <opencv2/core.hpp> <string> <vector>)
