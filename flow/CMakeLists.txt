# Optical flow with OpenCV: static-frame detection, and the direction of travel in the camera.
idvo_add_library(flow
  SRCS static_frames.cc travel_direction.cc
  PUBLIC_LINK_LIBS idvo::common opencv_core
  PRIVATE_LINK_LIBS opencv_video opencv_imgproc opencv_calib3d)
