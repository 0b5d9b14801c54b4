idvo_add_test(synth SRCS motion_test.cc world_test.cc render_test.cc synth_test.cc noise_test.cc
              LINK_LIBS idvo::synth idvo::evaluate TBB::tbb opencv_imgcodecs opencv_imgproc
              GROUPED_SUITES SynthRaw)
