idvo_add_test(model SRCS networks_test.cc geometry_test.cc losses_test.cc trainer_test.cc
              distributed_test.cc
              LINK_LIBS idvo::model idvo::synth idvo::cli_model ${TORCH_LIBRARIES} opencv_core
              GROUPED_SUITES Trainer Learning Distributed)
target_precompile_headers(idvo_model_tests PRIVATE <torch/torch.h> <gtest/gtest.h>)
# The data-parallel suite runs real idvo-model workers.
target_compile_definitions(idvo_model_tests PRIVATE IDVO_MODEL_BINARY_PATH="$<TARGET_FILE:idvo-model>")
add_dependencies(idvo_model_tests idvo-model)
