#include "model/checkpoint.h"

#include "common/child_process.h"
#include "common/error.h"
#include "common/file_io.h"
#include "common/json_schema.h"
#include "common/version.h"
#include "model/options.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>

namespace idvo::model {

namespace {

// The probe child's exit status when the archive asks for more memory than it may have.
constexpr int kTooLarge = 3;

// Opens the archive at `path` and reads its record: 0, or kTooLarge. Runs in the probe's child.
int ReadArchive(const std::string& path) {
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path, torch::kCPU);
    c10::IValue value;
    archive.try_read("record", value);
  } catch (const std::bad_alloc&) {
    return kTooLarge;
  }
  return 0;
}

IDVO_PROBE_SERVER(ServeArchiveProbe, "checkpoint", &ReadArchive)

// LibTorch's archive reader can crash on a corrupted file (a segmentation fault in its pickle
// parser, found by fuzzing; not ours to fix): the archive is first opened in a child process
// (RunProbe: a fresh start of the executable where it can), and a child that dies makes the
// file one error line instead of the command's end. The child is bounded in time by
// IDVO_CHECKPOINT_PROBE_MS (default 120 s: a paper-sized checkpoint on a slow disk;
// scripts/fuzz.sh sets less, as a fuzzed input over a second is a hang).
void ProbeArchive(const std::string& path) {
  const long limit_ms = ChildLimitMs("IDVO_CHECKPOINT_PROBE_MS", 120000);
  std::error_code ec;
  const auto file_size = std::filesystem::file_size(path, ec);
  // A corrupted length can ask the unpickler for exabytes: the child's address space is bounded
  // (8 times the file, plus 1 GiB, beyond what it has).
  const ChildOutcome outcome =
      RunProbe("checkpoint", &ReadArchive, path, limit_ms,
               ec ? 0 : 8 * static_cast<size_t>(file_size) + (size_t{1} << 30));
  if (outcome.failed() && outcome.signal == 0 && outcome.exit_status == kTooLarge)
    throw InputError(path, 0, "is a corrupted checkpoint: it claims far more data than it holds");
  if (outcome.failed()) {
    throw InputError(
        path, 0, "is a corrupted checkpoint: LibTorch's reader " + outcome.Describe() + " on it");
  }
}

torch::serialize::InputArchive OpenArchive(const std::string& path, const torch::Device& device) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, 0, "no such checkpoint file");
  NoteInput(path);
  ProbeArchive(path);
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path, device);
  } catch (const std::exception&) {  // c10::Error and the TorchScript parser's own errors
    throw InputError(path, 0, "not a LibTorch archive (expected an idvo checkpoint)");
  }
  return archive;
}

nlohmann::json RecordOf(torch::serialize::InputArchive& archive, const std::string& path) {
  c10::IValue value;
  if (!archive.try_read("record", value) || !value.isString())
    throw InputError(path, 0, "has no idvo checkpoint record (not written by idvo train)");
  nlohmann::json record;
  try {
    record = nlohmann::json::parse(value.toStringRef());
  } catch (const nlohmann::json::exception&) {
    throw InputError(path, 0, "the checkpoint record is not valid JSON");
  }
  if (record.value("format", "") != kCheckpointFormat)
    throw InputError(path, 0, "is not an idvo checkpoint (format field)");
  if (record.value("format_version", 0) > kCheckpointVersion) {
    throw InputError(
        path, 0,
        "checkpoint format version " + std::to_string(record.value("format_version", 0)) +
            " is newer than this idvo reads (" + std::to_string(kCheckpointVersion) + ")");
  }
  return record;
}

void Restore(torch::serialize::InputArchive& archive, const char* key, torch::nn::Module& module,
             const std::string& path) {
  torch::serialize::InputArchive part;
  if (!archive.try_read(key, part))
    throw InputError(path, 0, std::string("has no ") + key + " network");
  try {
    module.load(part);
  } catch (const std::exception&) {
    throw InputError(
        path, 0,
        std::string("the ") + key + " network does not match the options recorded with it");
  }
}

}  // namespace

void SaveCheckpoint(const std::string& path, Model& model, torch::optim::Adam* optimizer,
                    const LstmState& lanes, nlohmann::json record, Model* average) {
  record["format"] = kCheckpointFormat;
  record["format_version"] = kCheckpointVersion;
  record["tool_version"] = kVersion;
  record["network"] = ToJson(model.options);
  record["frames"] = model.frames;
  torch::serialize::OutputArchive archive;
  torch::serialize::OutputArchive depth, pose;
  model.depth->save(depth);
  model.pose->save(pose);
  archive.write("depth", depth);
  archive.write("pose", pose);
  if (average != nullptr) {
    torch::serialize::OutputArchive average_depth, average_pose;
    average->depth->save(average_depth);
    average->pose->save(average_pose);
    archive.write("average_depth", average_depth);
    archive.write("average_pose", average_pose);
  }
  if (optimizer != nullptr) {
    torch::serialize::OutputArchive state;
    optimizer->save(state);
    archive.write("optimizer", state);
  }
  if (lanes.defined()) {
    archive.write("lanes_h", lanes.h.detach().cpu());
    archive.write("lanes_c", lanes.c.detach().cpu());
  }
  // LibTorch's CPU generator (the weights' initialisation; nothing in training draws from it
  // today, but a resumed run must not depend on that staying so).
  archive.write("torch_rng", at::detail::getDefaultCPUGenerator().get_state());
  archive.write("record", c10::IValue(DumpJson(record)));
  StagedFile staged(path, Replace::kOwnState);
  // Through our own writer: LibTorch's file writer throws from its destructor when a write
  // fails (a full disk), which ends the process. This one records the first failure and
  // swallows the rest, so the archive completes and the failure is reported here; the previous
  // checkpoint stays in place.
  std::FILE* file = std::fopen(staged.temporary().c_str(), "wb");
  if (file == nullptr)
    throw InputError(path, 0, std::string("cannot write (") + std::strerror(errno) + ")");
  int error = 0;
  archive.save_to([&](const void* data, size_t size) -> size_t {
    if (error == 0 && std::fwrite(data, 1, size, file) != size) error = errno != 0 ? errno : EIO;
    return size;
  });
  if (std::fflush(file) != 0 && error == 0) error = errno;
  if (std::fclose(file) != 0 && error == 0) error = errno;
  if (error != 0) {
    throw InputError(path, 0,
                     std::string("cannot write the checkpoint (") + std::strerror(error) + ")");
  }
  staged.Commit();
}

nlohmann::json ReadCheckpointRecord(const std::string& path) {
  torch::serialize::InputArchive archive = OpenArchive(path, torch::kCPU);
  return RecordOf(archive, path);
}

Model LoadModel(const std::string& path, const torch::Device& device, nlohmann::json* record_out) {
  torch::serialize::InputArchive archive = OpenArchive(path, device);
  const nlohmann::json record = RecordOf(archive, path);
  if (record_out != nullptr) *record_out = record;
  if (!record.contains("network") || !record.contains("frames") ||
      !record["frames"].is_number_integer() || record["frames"].get<int64_t>() < 2 ||
      record["frames"].get<int64_t>() > 64)
    throw InputError(path, 0, "the checkpoint record lacks its network or frame count");
  const NetworkOptions network = NetworkOptionsFromJson(record.at("network"), path);
  Model model(network, record.at("frames").get<int>());
  Restore(archive, "depth", *model.depth, path);
  Restore(archive, "pose", *model.pose, path);
  model.to(device);
  return model;
}

void LoadCheckpointInto(const std::string& path, Model* model, torch::optim::Adam* optimizer,
                        LstmState* lanes, const torch::Device& device, Model* average) {
  torch::serialize::InputArchive archive = OpenArchive(path, device);
  RecordOf(archive, path);
  Restore(archive, "depth", *model->depth, path);
  Restore(archive, "pose", *model->pose, path);
  if (average != nullptr) {
    torch::serialize::InputArchive probe;
    if (archive.try_read("average_depth", probe)) {
      Restore(archive, "average_depth", *average->depth, path);
      Restore(archive, "average_pose", *average->pose, path);
    } else {
      CopyWeights(average, *model);
    }
  }
  if (optimizer != nullptr) {
    torch::serialize::InputArchive state;
    if (!archive.try_read("optimizer", state)) throw InputError(path, 0, "has no optimizer state");
    try {
      optimizer->load(state);
    } catch (const std::exception&) {
      throw InputError(path, 0, "its optimizer state does not match this run's networks");
    }
  }
  torch::Tensor rng;
  if (optimizer != nullptr && archive.try_read("torch_rng", rng)) {
    at::Generator generator = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(generator.mutex());
    generator.set_state(rng.cpu());
  }
  if (lanes != nullptr) {
    torch::Tensor h, c;
    if (archive.try_read("lanes_h", h) && archive.try_read("lanes_c", c)) {
      lanes->h = h.to(device);
      lanes->c = c.to(device);
    } else {
      *lanes = LstmState{};
    }
  }
}

void LoadDepthInto(const std::string& path, Model* model, const torch::Device& device) {
  torch::serialize::InputArchive archive = OpenArchive(path, device);
  const nlohmann::json record = RecordOf(archive, path);
  if (!record.contains("network"))
    throw InputError(path, 0, "the checkpoint record lacks its network options");
  const NetworkOptions saved = NetworkOptionsFromJson(record.at("network"), path);
  if (saved.width_divisor != model->options.width_divisor) {
    throw InputError(path, 0,
                     "its depth network has width divisor " + std::to_string(saved.width_divisor) +
                         ", this run " + std::to_string(model->options.width_divisor));
  }
  Restore(archive, "depth", *model->depth, path);
}

}  // namespace idvo::model
