idvo_add_test(ingest SRCS kitti_text_test.cc kitti_calibration_test.cc kitti_raw_test.cc
              LINK_LIBS idvo::ingest)
