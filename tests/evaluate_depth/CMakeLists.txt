idvo_add_test(evaluate_depth SRCS depth_metrics_test.cc depth_evaluation_test.cc schema_enums_test.cc
              LINK_LIBS idvo::evaluate_depth idvo::evaluate idvo::dataset idvo::synth idvo::h5 idvo::schemas
                        opencv_imgcodecs opencv_imgproc
              GROUPED_SUITES DepthOnGeneratedDrives)
