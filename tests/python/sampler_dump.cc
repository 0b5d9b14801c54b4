// idvo_sampler_dump: what the C++ reader and sampler see in a store, as JSON lines, for
// tests/python/test_store.py to compare the pure-Python idvo.store with, byte for byte.
//
//   idvo_sampler_dump STORE [--batch 4] [--lanes 0] [--window 0] [--seed 1] [--shard 0]
//                     [--shards 1] [--batches 10] [--shots 0,2,5] [--raw-dir DIR]
//
// Line 1, {"type": "store", ...}: the SnippetStore's frame size, window, snippet index and every
// shot's ShotInfo, with the FNV-1a 64 hash of each frame (and depth map) as ReadFrame (ReadDepth)
// returns it. Then one line per sample of `--batches` ShotSampler batches, augmentation disabled,
// {"type": "sample", "batch", "slot", "shot", "start", "lane", "continues", "intrinsics",
// "timestamps_s", "poses", "frames_fnv", "depths_fnv", "epochs"} (epochs: the sampler's
// completed passes once the sample's batch is drawn). Hashes are 16 hex digits (JSON numbers are
// doubles in many readers); NaN (a first frame's flow_px) prints as null. --raw-dir also writes
// each sample's frames, concatenated, to DIR/<batch>_<slot>.rgb. An InputError is one line on
// stderr and exit status 1; bad usage exits 2.
#include "common/error.h"
#include "dataset/sampler.h"
#include "dataset/store.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using idvo::Pose;
using idvo::dataset::SamplerOptions;
using idvo::dataset::ShotSampler;
using idvo::dataset::SnippetStore;
using nlohmann::json;

std::string Fnv1a64(const cv::Mat& mat) {
  const cv::Mat m = mat.isContinuous() ? mat : mat.clone();
  const auto* bytes = m.ptr<uint8_t>();
  const size_t size = m.total() * m.elemSize();
  uint64_t hash = 0xcbf29ce484222325ULL;
  for (size_t i = 0; i < size; ++i) {
    hash ^= bytes[i];
    hash *= 0x100000001b3ULL;
  }
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

json Matrix(const Eigen::Matrix3d& k) {
  json values = json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) values.push_back(k(r, c));
  return values;
}

json PoseValues(const Pose& pose) {
  json values = json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) values.push_back(pose(r, c));
  return values;
}

json StoreLine(const SnippetStore& store) {
  json shots = json::array();
  for (size_t s = 0; s < store.shots().size(); ++s) {
    const idvo::dataset::ShotInfo& info = store.shots()[s];
    json poses = json::array(), frames = json::array(), depths = json::array();
    for (const Pose& p : info.poses) poses.push_back(PoseValues(p));
    for (size_t i = 0; i < info.size(); ++i) {
      frames.push_back(Fnv1a64(store.ReadFrame(s, i)));
      if (store.has_depth(s)) depths.push_back(Fnv1a64(store.ReadDepth(s, i)));
    }
    shots.push_back({{"name", info.name},
                     {"kind", info.meta.kind},
                     {"date", info.meta.date},
                     {"drive", info.meta.drive},
                     {"camera", info.meta.camera},
                     {"depth_source", info.meta.depth_source},
                     {"frame_count", info.size()},
                     {"intrinsics", Matrix(info.meta.intrinsics)},
                     {"timestamps_s", info.timestamps_s},
                     {"frame_ids", info.frame_ids},
                     {"flow_px", info.flow_px},
                     {"poses", poses},
                     {"frames_fnv", frames},
                     {"depths_fnv", depths}});
  }
  json snippets = json::array();
  for (const auto& [shot, start] : store.snippets()) snippets.push_back({shot, start});
  return {{"type", "store"},
          {"path", store.path()},
          {"height", store.height()},
          {"width", store.width()},
          {"window", store.window()},
          {"tool_version", store.tool_version()},
          {"options", store.options()},
          {"snippets", snippets},
          {"shots", shots}};
}

void WriteRaw(const std::string& path, const std::vector<cv::Mat>& frames) {
  std::ofstream out(path, std::ios::binary);
  for (const cv::Mat& f : frames) {
    const cv::Mat m = f.isContinuous() ? f : f.clone();
    out.write(reinterpret_cast<const char*>(m.ptr<uint8_t>()),
              static_cast<std::streamsize>(m.total() * m.elemSize()));
  }
  if (!out) throw idvo::InputError(path, 0, "cannot write the raw frames");
}

int Usage(const std::string& why) {
  std::cerr << "idvo_sampler_dump: " << why
            << "\nusage: idvo_sampler_dump STORE [--batch N] [--lanes N] [--window N] [--seed N]"
               " [--shard K] [--shards N] [--batches N] [--shots a,b,...] [--raw-dir DIR]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string store_path, raw_dir;
  SamplerOptions options;
  options.augment.enabled = false;  // the Python side replicates the draws, not OpenCV's resize
  long long batches = 10;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg.rfind("--", 0) != 0) {
        if (!store_path.empty()) return Usage("one store only");
        store_path = arg;
        continue;
      }
      if (i + 1 >= argc) return Usage(arg + " needs a value");
      const std::string value = argv[++i];
      if (arg == "--batch") {
        options.batch = std::stoi(value);
      } else if (arg == "--lanes") {
        options.lanes = std::stoi(value);
      } else if (arg == "--window") {
        options.window = std::stoi(value);
      } else if (arg == "--seed") {
        options.seed = std::stoull(value);
      } else if (arg == "--shard") {
        options.shard = std::stoi(value);
      } else if (arg == "--shards") {
        options.shards = std::stoi(value);
      } else if (arg == "--batches") {
        batches = std::stoll(value);
      } else if (arg == "--shots") {
        size_t begin = 0;
        while (begin <= value.size()) {
          const size_t end = std::min(value.find(',', begin), value.size());
          options.shots.push_back(static_cast<uint32_t>(std::stoul(value.substr(begin, end))));
          begin = end + 1;
        }
      } else if (arg == "--raw-dir") {
        raw_dir = value;
      } else {
        return Usage("unknown option " + arg);
      }
    }
  } catch (const std::logic_error&) {
    return Usage("a value is not a number");
  }
  if (store_path.empty()) return Usage("no store given");
  try {
    const SnippetStore store(store_path);
    std::cout << StoreLine(store).dump() << '\n';
    ShotSampler sampler(store, options);
    for (long long b = 0; b < batches; ++b) {
      const std::vector<idvo::dataset::Sample> batch = sampler.NextBatch();
      for (size_t slot = 0; slot < batch.size(); ++slot) {
        const idvo::dataset::Sample& s = batch[slot];
        json poses = json::array(), frames = json::array(), depths = json::array();
        for (const Pose& p : s.poses) poses.push_back(PoseValues(p));
        for (const cv::Mat& f : s.frames) frames.push_back(Fnv1a64(f));
        for (const cv::Mat& d : s.depths) depths.push_back(Fnv1a64(d));
        std::cout << json{{"type", "sample"},
                          {"batch", b},
                          {"slot", slot},
                          {"shot", s.shot},
                          {"start", s.start},
                          {"lane", s.lane},
                          {"continues", s.continues},
                          {"intrinsics", Matrix(s.intrinsics)},
                          {"timestamps_s", s.timestamps_s},
                          {"poses", poses},
                          {"frames_fnv", frames},
                          {"depths_fnv", depths},
                          {"epochs", sampler.epochs()}}
                         .dump()
                  << '\n';
        if (!raw_dir.empty())
          WriteRaw(raw_dir + "/" + std::to_string(b) + "_" + std::to_string(slot) + ".rgb",
                   s.frames);
      }
    }
  } catch (const idvo::InputError& e) {
    std::cerr << "idvo_sampler_dump: error: " << idvo::PrintableLine(e.what()) << '\n';
    return 1;
  }
  return 0;
}
