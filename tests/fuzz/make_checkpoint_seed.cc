// Writes checkpoint seeds: a record-only archive (~1 KB, kept in corpus/checkpoint/) and, with
// --models, real idvo checkpoints (model::SaveCheckpoint) of the smallest networks (~350 KB
// each: too large for the repository, so scripts/fuzz.sh writes them into its scratch corpus).
//   build/tests/fuzz/idvo_fuzz_checkpoint_seed tests/fuzz/corpus/checkpoint

#include "model/checkpoint.h"
#include "model/objective.h"

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  const bool models = argc == 3 && std::string(argv[2]) == "--models";
  if (argc != 2 && !models) {
    std::fprintf(stderr, "usage: %s OUTPUT_FOLDER [--models]\n", argv[0]);
    return 2;
  }
  const std::string out = argv[1];
  // Only the record: what ReadCheckpointRecord needs.
  torch::serialize::OutputArchive archive;
  nlohmann::json record = {{"format", idvo::model::kCheckpointFormat},
                           {"format_version", idvo::model::kCheckpointVersion},
                           {"network", {{"width_divisor", 64}, {"lstm_hidden", 4}}},
                           {"frames", 3}};
  archive.write("record", c10::IValue(record.dump()));
  archive.save_to(out + "/record_only.pt");
  if (!models) return 0;
  torch::manual_seed(1);
  idvo::model::NetworkOptions options;
  options.width_divisor = 64;
  options.lstm_hidden = 4;
  options.lstm_layers = 1;
  options.pool_rows = 1;
  options.pool_cols = 1;
  options.explainability = false;
  idvo::model::Model idvo_model(options, 3);
  idvo::model::SaveCheckpoint(out + "/tiny_idvo.pt", idvo_model, nullptr, {},
                              nlohmann::json{{"iteration", 1}});
  options.pose_net = idvo::model::PoseNetMode::kSfmLearner;
  idvo::model::Model sfm_model(options, 3);
  idvo::model::SaveCheckpoint(out + "/tiny_sfmlearner.pt", sfm_model, nullptr, {},
                              nlohmann::json{{"iteration", 2}});
  return 0;
}
