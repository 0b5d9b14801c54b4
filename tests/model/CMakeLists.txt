idvo_add_test(model SRCS networks_test.cc geometry_test.cc losses_test.cc trainer_test.cc
              LINK_LIBS idvo::model idvo::synth idvo::cli_model ${TORCH_LIBRARIES} opencv_core
              GROUPED_SUITES Trainer Learning)
target_precompile_headers(idvo_model_tests PRIVATE <torch/torch.h> <gtest/gtest.h>)
