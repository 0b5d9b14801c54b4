# Readers (and, for synth/, writers) of the KITTI raw and odometry layouts.
idvo_add_library(ingest
  SRCS kitti_text.cc kitti_calibration.cc kitti_raw.cc kitti_dataset.cc
  PUBLIC_LINK_LIBS idvo::common
  PCH <Eigen/Core> <Eigen/Geometry> <string> <vector>)
