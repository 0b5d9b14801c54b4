# Static-frame detection by dense optical flow (OpenCV).
idvo_add_library(flow
  SRCS static_frames.cc
  PUBLIC_LINK_LIBS idvo::common opencv_core
  PRIVATE_LINK_LIBS opencv_video opencv_imgproc)
