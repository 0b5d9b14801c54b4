idvo_add_test(flow SRCS static_frames_test.cc travel_direction_test.cc
              LINK_LIBS idvo::flow idvo::synth opencv_imgproc)
