// Writes the generated binary seeds of corpus/ (the text seeds are plain files written by hand
// or cut from ../shared/data): .npy arrays, depth predictions (.npy and .h5), ground-truth
// caches (.h5 and .npy, through the real writer), a tiny training store and PNGs of every kind
// the reader handles. Run by hand when a layout changes:
//   build/tests/fuzz/idvo_fuzz_make_seeds tests/fuzz/corpus

#include "dataset/store.h"
#include "evaluate/depth_evaluation.h"
#include "evaluate/npy.h"
#include "h5/h5.h"
#include "image/image_io.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

std::vector<float> Ramp(size_t n, float start, float step) {
  std::vector<float> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = start + step * static_cast<float>(i);
  return v;
}

void WriteH5Floats(const std::string& path, const std::string& name,
                   const std::vector<hsize_t>& shape, const std::vector<float>& values) {
  idvo::h5::Handle file = idvo::h5::CreateFile(path);
  idvo::h5::WriteFloats(file.get(), name, shape, values, {}, 0, path);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace idvo;
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_FOLDER\n", argv[0]);
    return 2;
  }
  namespace fs = std::filesystem;
  const std::string root = argv[1];
  for (const char* d : {"npy", "depth_pred", "depth_gt", "store", "store_validate", "png"})
    fs::create_directories(root + "/" + d);

  // .npy: the writer's own form; float64 and version-2 headers are written by hand below.
  evaluate::WriteNpyFloat(root + "/npy/f4_2x3.npy", {2, 3}, Ramp(6, 0.5f, 1.0f), Replace::kForced);
  evaluate::WriteNpyFloat(root + "/npy/f4_scalar.npy", {}, {7.0f}, Replace::kForced);
  evaluate::WriteNpyFloat(root + "/npy/f4_empty.npy", {0, 4}, {}, Replace::kForced);
  {
    std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }";
    header.append(64 - (12 + header.size() + 1) % 64, ' ');
    header += '\n';
    std::string bytes = "\x93NUMPY";
    bytes += '\x02';
    bytes += '\x00';
    for (int i = 0; i < 4; ++i) bytes += static_cast<char>((header.size() >> (8 * i)) & 0xff);
    bytes += header;
    const double values[3] = {1.0, -2.5, 1e30};
    bytes.append(reinterpret_cast<const char*>(values), sizeof(values));
    WriteBytes(root + "/npy/f8_v2_3.npy", bytes);
  }

  // Depth predictions: 2 maps of 4 x 6 (the target gives as many names as maps).
  evaluate::WriteNpyFloat(root + "/depth_pred/pred_2x4x6.npy", {2, 4, 6}, Ramp(48, 1.0f, 0.25f),
                          Replace::kForced);
  evaluate::WriteNpyFloat(root + "/depth_pred/pred_2x1x4x6.npy", {2, 1, 4, 6},
                          Ramp(48, 1.0f, 0.25f), Replace::kForced);
  evaluate::WriteNpyFloat(root + "/depth_pred/pred_2x4x6x1.npy", {2, 4, 6, 1},
                          Ramp(48, 1.0f, 0.25f), Replace::kForced);
  WriteH5Floats(root + "/depth_pred/pred_depth.h5", "depth", {2, 4, 6}, Ramp(48, 1.0f, 0.25f));
  WriteH5Floats(root + "/depth_pred/pred_disparity.h5", "disparity", {2, 4, 6},
                Ramp(48, 0.01f, 0.01f));

  // Ground-truth caches through the real writer: 2 images of 6 x 4 (one missing).
  {
    evaluate::DepthGroundTruth gt;
    gt.names = {"2011_09_26/2011_09_26_drive_0002_sync/image_02/data/0000000069.png",
                "2011_09_26/2011_09_26_drive_0002_sync/image_02/data/0000000070.png"};
    gt.missing = {false, false};
    for (int i = 0; i < 2; ++i) {
      cv::Mat dense(4, 6, CV_32F, cv::Scalar(0));
      dense.at<float>(1, 2) = 10.0f + static_cast<float>(i);
      dense.at<float>(3, 5) = 42.5f;
      gt.maps.push_back(evaluate::SparseDepth::FromDense(dense));
    }
    evaluate::WriteDepthGroundTruth(gt, root + "/depth_gt/gt_2x4x6.h5", Replace::kForced);
    evaluate::WriteDepthGroundTruth(gt, root + "/depth_gt/gt_2x4x6.npy", Replace::kForced);
    gt.missing = {false, true};
    gt.maps[1] = evaluate::SparseDepth{};
    gt.projection.value = evaluate::DepthValue::kCameraZ;
    gt.projection.duplicates = evaluate::DuplicatePoints::kSfmLearner;
    evaluate::WriteDepthGroundTruth(gt, root + "/depth_gt/gt_missing_camz.h5", Replace::kForced);
  }

  // A training store: one shot of 3 frames of 8 x 16 with poses and depth, window 3.
  for (const char* folder : {"store", "store_validate"}) {
    const std::string path = root + "/" + folder + "/tiny_store.h5";
    dataset::StoreWriter writer(path, 8, 16, 3, 1);
    dataset::ShotMeta meta;
    meta.kind = "kitti_raw";
    meta.date = "2011_09_26";
    meta.drive = "2011_09_26_drive_0001_sync";
    meta.camera = 2;
    meta.intrinsics << 10, 0, 8, 0, 10, 4, 0, 0, 1;
    meta.depth_source = dataset::kDepthVelodyne;
    writer.BeginShot(meta);
    for (int i = 0; i < 3; ++i) {
      cv::Mat rgb(8, 16, CV_8UC3, cv::Scalar(10 * i, 20, 30));
      cv::Mat depth(8, 16, CV_32F, cv::Scalar(0));
      depth.at<float>(4, 8) = 5.0f + static_cast<float>(i);
      Pose pose = Pose::Identity();
      pose(2, 3) = 0.8 * i;
      writer.AddFrame(rgb, 0.1 * i, i, i == 0 ? std::nan("") : 1.5, &pose, depth);
    }
    writer.EndShot();
    writer.Finish(nlohmann::json{{"width", 16}, {"height", 8}, {"window", 3}},
                  nlohmann::json::array({"2011_09_26_drive_0001_sync"}));
  }

  // PNGs: 8-bit BGR, 16-bit grey (KITTI depth), 8-bit grey, 8-bit BGRA, 16-bit BGR.
  WriteBytes(root + "/png/bgr8_4x3.png",
             image::EncodePng(cv::Mat(3, 4, CV_8UC3, cv::Scalar(1, 2, 3))));
  WriteBytes(root + "/png/grey16_4x3.png",
             image::EncodePng(cv::Mat(3, 4, CV_16UC1, cv::Scalar(256 * 20))));
  WriteBytes(root + "/png/grey8_5x2.png", image::EncodePng(cv::Mat(2, 5, CV_8UC1, cv::Scalar(7))));
  WriteBytes(root + "/png/bgra8_2x2.png",
             image::EncodePng(cv::Mat(2, 2, CV_8UC4, cv::Scalar(1, 2, 3, 128))));
  WriteBytes(root + "/png/bgr16_2x2.png",
             image::EncodePng(cv::Mat(2, 2, CV_16UC3, cv::Scalar(1000, 2000, 3000))));
  return 0;
}
