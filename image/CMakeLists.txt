# PNG/JPEG reading and writing with libpng and libjpeg (not OpenCV's imgcodecs, whose
# dependencies cost every command ~0.2 s at start-up; see image_io.h).
idvo_add_library(image
  SRCS image_io.cc
  PUBLIC_LINK_LIBS opencv_core
  PRIVATE_LINK_LIBS idvo::common PNG::PNG JPEG::JPEG
  PCH <opencv2/core.hpp> <string>)
