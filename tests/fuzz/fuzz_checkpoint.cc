// Checkpoints (model/checkpoint.h): ReadCheckpointRecord on any bytes (LibTorch's zip archive
// reader, then the JSON record), and LoadModel (the networks built from the record, the
// weights restored) when the record names a small network. Needs LibTorch.

#include "model/checkpoint.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

// LoadModel builds the networks the record describes: with the paper's widths (the default
// width_divisor 1, 1000 LSTM units) that is ~150 MB and most of a second per input. Only the
// small networks a fuzzed record can describe cheaply are built.
bool SmallNetwork(const nlohmann::json& record) {
  const auto it = record.find("network");
  if (it == record.end() || !it->is_object()) return true;  // refused by LoadModel: cheap
  const auto divisor = it->find("width_divisor");
  const auto hidden = it->find("lstm_hidden");
  const auto layers = it->find("lstm_layers");
  const auto pose_divisor = it->find("pose_width_divisor");
  if (pose_divisor != it->end() && pose_divisor->is_number_integer() && *pose_divisor != 0 &&
      *pose_divisor < 8)
    return false;
  return divisor != it->end() && divisor->is_number_integer() && *divisor >= 8 &&
         hidden != it->end() && hidden->is_number_integer() && *hidden <= 64 &&
         (layers == it->end() || (layers->is_number_integer() && *layers <= 4));
}

}  // namespace

// One LibTorch thread. The archive is opened in a forked child (model/checkpoint.cc); under
// ASan a fork while another thread is inside the allocator leaves its lock held in the child,
// which then waits forever (clang 14's ASan has no fork handlers; glibc's malloc, in the
// commands, has). LoadModel's operations would otherwise leave LibTorch's intra-op workers
// freeing memory as the next input forks.
extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  torch::set_num_threads(1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string path = fuzz::WriteInput("checkpoint.pt", data, size);
  nlohmann::json record;
  bool have_record = false;
  fuzz::RunReader([&] {
    record = model::ReadCheckpointRecord(path);
    have_record = true;
  });
  if (have_record && SmallNetwork(record)) {
    fuzz::RunReader([&] { model::LoadModel(path, torch::kCPU); });
  }
  return 0;
}
