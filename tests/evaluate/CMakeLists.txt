idvo_add_test(evaluate
  SRCS alignment_test.cc ape_rpe_test.cc association_test.cc kitti_odometry_test.cc
       pose_evaluation_test.cc pose_import_test.cc real_data_test.cc smoothness_test.cc
       presets_batch_test.cc snippet_ate_test.cc trajectory_io_test.cc
  LINK_LIBS idvo::evaluate idvo::schemas)
