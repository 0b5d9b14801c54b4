idvo_add_test(report SRCS plot_test.cc figures_test.cc inputs_test.cc report_test.cc browser_test.cc
              LINK_LIBS idvo::report idvo::cli idvo::synth opencv_imgcodecs opencv_imgproc
              GROUPED_SUITES DepthReport)
