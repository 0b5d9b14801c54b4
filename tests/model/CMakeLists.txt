idvo_add_test(model SRCS networks_test.cc geometry_test.cc losses_test.cc trainer_test.cc
              distributed_test.cc
              LINK_LIBS idvo::model idvo::synth idvo::cli_model ${TORCH_LIBRARIES} opencv_core
              GROUPED_SUITES Trainer Learning Distributed)
target_precompile_headers(idvo_model_tests PRIVATE <torch/torch.h> <gtest/gtest.h>)
# The data-parallel suite runs real idvo-model workers.
target_compile_definitions(idvo_model_tests PRIVATE IDVO_MODEL_BINARY_PATH="$<TARGET_FILE:idvo-model>")
add_dependencies(idvo_model_tests idvo-model)
# The longest tests start first (a fresh clone has no CTest cost data, and these three left to
# the end ran one after the other while the other core idled).
set_tests_properties(model.Learning PROPERTIES COST 400)
set_tests_properties(model.Trainer PROPERTIES COST 300)
set_tests_properties(model.Distributed PROPERTIES COST 250)
