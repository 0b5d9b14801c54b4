idvo_add_test(flow SRCS static_frames_test.cc LINK_LIBS idvo::flow opencv_imgproc)
