// idvo evaluate depth on generated drives, whose dense depth is exact.
#include "evaluate/depth_evaluation.h"

#include "common/error.h"
#include "common/json_schema.h"
#include "common/log.h"
#include "evaluate/depth_presets.h"
#include "evaluate/npy.h"
#include "h5/h5.h"
#include "ingest/kitti_raw.h"
#include "schemas/schemas.h"
#include "synth/synth.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>

namespace fs = std::filesystem;

namespace idvo::evaluate {
namespace {

using testing::TempDir;

class DepthOnGeneratedDrives : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SetLogLevel(LogLevel::kQuiet);
    dir_ = new TempDir();
    synth::SynthOptions o;
    o.output_dir = dir_->File("raw");
    o.drives = 2;
    o.test_drives = 2;
    o.frames = 12;
    o.width = 621;
    o.height = 188;
    o.camera_03 = false;
    o.velodyne_model.azimuth_step_deg = 0.17;
    o.test_frames_per_drive = 6;
    synth::RunSynth(o);
    refs_ = ingest::ReadImageList(dir_->File("raw/test_files_eigen.txt"));
  }
  static void TearDownTestSuite() { delete dir_; }

  // The generator's dense depth (camera z) of every listed image, resized with `interpolation`.
  static std::string DensePredictions(const std::string& name, cv::Size size, int interpolation) {
    std::vector<float> all;
    for (const auto& ref : refs_) {
      char frame[32];
      std::snprintf(frame, sizeof(frame), "%010lld.png", static_cast<long long>(ref.frame));
      const cv::Mat png = cv::imread(
          dir_->File("raw/" + ref.date + "/" + ref.drive + "/proj_depth/groundtruth/image_02/") +
              frame,
          cv::IMREAD_UNCHANGED);
      cv::Mat depth, resized;
      png.convertTo(depth, CV_32F, 1.0 / 256.0);
      cv::resize(depth, resized, size, 0, 0, interpolation);
      all.insert(all.end(), resized.begin<float>(), resized.end<float>());
    }
    const std::string path = dir_->File(name);
    WriteNpyFloat(path,
                  {refs_.size(), static_cast<size_t>(size.height), static_cast<size_t>(size.width)},
                  all);
    return path;
  }
  static DepthEvalOptions Options(const std::string& predictions) {
    DepthEvalOptions o;
    o.data_root = dir_->File("raw");
    o.predictions = predictions;
    return o;
  }
  static TempDir* dir_;
  static std::vector<ingest::ImageRef> refs_;
};
TempDir* DepthOnGeneratedDrives::dir_ = nullptr;
std::vector<ingest::ImageRef> DepthOnGeneratedDrives::refs_;

// The generator renders on a 0-based pixel grid (pixel c is centred at u = c); the
// protocol's "round(u) - 1" puts each scan point one pixel up and left of where it was seen.
// Without that offset the dense truth at full size scores abs_rel ~0.01 against the camera-z
// ground truth: a scan point is compared with the depth at the centre of the pixel it falls
// in, up to half a pixel away, and on the road depth changes by ~3 % per row at 20 m (the
// 1/256 m PNG quantisation adds ~1e-4). With the offset, the one-pixel shift triples that. At
// a third of the size (as a network predicts) bilinear upsampling also blurs depth edges.
TEST_F(DepthOnGeneratedDrives, TheDenseTruthFedBackScoresNearZero) {
  ASSERT_EQ(refs_.size(), 12u);
  DepthEvalOptions full =
      Options(DensePredictions("full.npy", cv::Size(621, 188), cv::INTER_NEAREST));
  full.projection.value = DepthValue::kCameraZ;
  full.metrics.scaling = DepthScaling::kNone;
  full.projection.pixel_offset = 0;
  const DepthReport exact = EvaluateDepth(full);
  EXPECT_EQ(exact.images.size(), 12u);
  EXPECT_LT(exact.mean.abs_rel, 0.015);
  EXPECT_GT(exact.mean.a1, 0.985);
  full.projection.pixel_offset = 1;
  const DepthReport shifted = EvaluateDepth(full);
  DepthEvalOptions small =
      Options(DensePredictions("small.npy", cv::Size(207, 62), cv::INTER_AREA));
  small.projection.value = DepthValue::kCameraZ;
  small.projection.pixel_offset = 0;
  const DepthReport blurred = EvaluateDepth(small);
  std::printf(
      "dense truth fed back: full size abs_rel %.5f (protocol offset: %.4f); at 207x62 abs_rel "
      "%.4f, rmse %.3f m, "
      "a1 %.4f, scale %.4f\n",
      exact.mean.abs_rel, shifted.mean.abs_rel, blurred.mean.abs_rel, blurred.mean.rmse,
      blurred.mean.a1, blurred.scale_median);
  EXPECT_GT(shifted.mean.abs_rel, 2 * exact.mean.abs_rel);
  EXPECT_LT(blurred.mean.abs_rel, 0.03);
  EXPECT_GT(blurred.mean.a1, 0.97);
  EXPECT_NEAR(blurred.scale_median, 1.0, 0.02);
  // Against the published variant (Velodyne x, measured 0.27 m behind the camera) the same
  // prediction is off by that offset.
  DepthEvalOptions velo = full;
  velo.projection.value = DepthValue::kVelodyneX;
  velo.projection.pixel_offset = 0;
  EXPECT_GT(EvaluateDepth(velo).mean.abs_rel, exact.mean.abs_rel);
}

TEST_F(DepthOnGeneratedDrives, MedianScalingRecoversAConstantFactorExactly) {
  DepthEvalOptions o = Options(dir_->File("unused.npy"));
  o.export_gt = dir_->File("gt.h5");
  o.predictions = DensePredictions("tmp.npy", cv::Size(62, 19), cv::INTER_AREA);
  EvaluateDepth(o);
  o.export_gt = dir_->File("gt.npy");  // the dense form, for other tools
  EvaluateDepth(o);
  NpyFloatArray gt = ReadNpyFloat(dir_->File("gt.npy"));
  for (float& v : gt.values) v *= 0.25f;
  WriteNpyFloat(dir_->File("quarter.npy"), gt.shape, gt.values);
  DepthEvalOptions scaled = Options(dir_->File("quarter.npy"));
  const DepthReport r = EvaluateDepth(scaled);
  // Exact up to float32 rounding of the predictions' median (NumPy's arithmetic).
  EXPECT_NEAR(r.scale_median, 4.0, 4e-7);
  EXPECT_LT(r.scale_std_ratio, 1e-7);
  EXPECT_LT(r.mean.abs_rel, 1e-7);
  EXPECT_EQ(r.mean.a1, 1.0);
  // The cache gives the same ground truth as the scans.
  DepthEvalOptions cached = scaled;
  cached.data_root.clear();
  cached.gt_cache = dir_->File("gt.h5");
  const DepthReport c = EvaluateDepth(cached);
  EXPECT_EQ(c.images.size(), r.images.size());
  EXPECT_EQ(c.mean.pixels, r.mean.pixels);
  EXPECT_EQ(c.scale_median, r.scale_median);
  cached.gt_cache = dir_->File("gt.npy");
  cached.files = dir_->File("raw/test_files_eigen.txt");
  EXPECT_EQ(EvaluateDepth(cached).mean.pixels, r.mean.pixels);
  // A cache is not exported again (nothing would be written).
  cached.export_gt = dir_->File("again.h5");
  testing::ExpectInputError([&] { EvaluateDepth(cached); }, "", "--gt-cache already is one");
  EXPECT_FALSE(fs::exists(dir_->File("again.h5")));
}

TEST_F(DepthOnGeneratedDrives, SfmLearnerDuplicateRuleIsRecordedAndLeavesTheCropsUnchanged) {
  DepthEvalOptions o = Options(DensePredictions("dup.npy", cv::Size(207, 62), cv::INTER_AREA));
  const DepthReport nearest = EvaluateDepth(o);
  o.projection.duplicates = DuplicatePoints::kSfmLearner;
  o.export_gt = dir_->File("gt_sfm.h5");
  const DepthReport sfm = EvaluateDepth(o);
  EXPECT_EQ(sfm.mean.pixels, nearest.mean.pixels);
  EXPECT_EQ(sfm.mean.abs_rel, nearest.mean.abs_rel);  // columns 0 and W-1 lie outside the crop
  EXPECT_EQ(ReadDepthGroundTruth(dir_->File("gt_sfm.h5")).projection.duplicates,
            DuplicatePoints::kSfmLearner);
  const auto doc = nlohmann::json::parse(DepthReportJson(sfm));
  EXPECT_EQ(doc["settings"]["gt_duplicates"], "sfmlearner");
  EXPECT_NE(DepthProtocol(sfm.options).find("sub2ind"), std::string::npos);
  DepthEvalOptions cached = Options(o.predictions);
  cached.data_root.clear();
  cached.gt_cache = dir_->File("gt_sfm.h5");
  EXPECT_EQ(EvaluateDepth(cached).options.projection.duplicates, DuplicatePoints::kSfmLearner);
}

TEST_F(DepthOnGeneratedDrives, AKnownErrorGivesTheHandComputedMetrics) {
  // Prediction = ground truth + 1 m, no scaling: the metrics follow from the GT values alone.
  const NpyFloatArray gt = ReadNpyFloat(dir_->File("gt.npy"));
  std::vector<float> plus(gt.values);
  for (float& v : plus) v += 1.0f;
  WriteNpyFloat(dir_->File("plus.npy"), gt.shape, plus);
  DepthEvalOptions o = Options(dir_->File("plus.npy"));
  o.metrics.scaling = DepthScaling::kNone;
  const DepthReport r = EvaluateDepth(o);
  // Recompute with the Garg crop and caps by hand.
  const size_t h = gt.shape[1], w = gt.shape[2];
  double abs_rel = 0, rmse = 0;
  for (size_t i = 0; i < gt.shape[0]; ++i) {
    double sum = 0, sq = 0;
    size_t n = 0;
    for (size_t y = static_cast<size_t>(0.40810811 * h); y < static_cast<size_t>(0.99189189 * h);
         ++y) {
      for (size_t x = static_cast<size_t>(0.03594771 * w); x < static_cast<size_t>(0.96405229 * w);
           ++x) {
        const double g = gt.values[i * h * w + y * w + x];
        if (!(g > 1e-3 && g < 80.0)) continue;
        const double p = std::min(80.0, g + 1.0);
        sum += std::abs(g - p) / g;
        sq += (g - p) * (g - p);
        ++n;
      }
    }
    abs_rel += sum / n;
    rmse += std::sqrt(sq / n);
  }
  EXPECT_NEAR(r.mean.abs_rel, abs_rel / gt.shape[0], 1e-9);
  EXPECT_NEAR(r.mean.rmse, rmse / gt.shape[0], 1e-6);
}

TEST_F(DepthOnGeneratedDrives, WritesSchemaValidJsonAndPerImageCsv) {
  const DepthReport r = EvaluateDepth(Options(dir_->File("small.npy")));
  const auto doc = nlohmann::json::parse(DepthReportJson(r));
  const auto errors = JsonSchema(nlohmann::json::parse(schemas::kDepthMetrics)).Validate(doc);
  EXPECT_TRUE(errors.empty()) << errors.front();
  EXPECT_EQ(doc["settings"]["crop"], "garg");
  EXPECT_EQ(doc["images"]["scored"], 12);
  const std::string csv = DepthReportCsv(r);
  EXPECT_EQ(csv.rfind("# " + DepthSettingsLine(r.options) + "\n", 0), 0u);  // the settings first
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 14);
  const std::string md = DepthReportMarkdown(r);
  EXPECT_NE(md.find("| images | abs_rel | sq_rel | rmse | rmse_log | a1 | a2 | a3 |"),
            std::string::npos);
}

TEST_F(DepthOnGeneratedDrives, BadPredictionsAreNamed) {
  NpyFloatArray small = ReadNpyFloat(dir_->File("small.npy"));
  // One prediction too few.
  std::vector<size_t> shape = small.shape;
  shape[0] -= 1;
  WriteNpyFloat(dir_->File("short.npy"), shape,
                std::vector<float>(small.values.begin(),
                                   small.values.end() - static_cast<long>(shape[1] * shape[2])));
  testing::ExpectInputError([&] { EvaluateDepth(Options(dir_->File("short.npy"))); },
                            dir_->File("short.npy") + ":",
                            "holds 11 predictions but the file list has 12");
  // A NaN, and a negative depth, in the fourth prediction.
  std::vector<float> bad = small.values;
  bad[3 * shape[1] * shape[2] + 5] = std::nanf("");
  WriteNpyFloat(dir_->File("nan.npy"), small.shape, bad);
  testing::ExpectInputError([&] { EvaluateDepth(Options(dir_->File("nan.npy"))); },
                            dir_->File("nan.npy") + ":",
                            "prediction 3 (" + ingest::FormatImageRef(refs_[3]) + ") holds a NaN");
  bad[3 * shape[1] * shape[2] + 5] = -2.0f;
  WriteNpyFloat(dir_->File("neg.npy"), small.shape, bad);
  testing::ExpectInputError([&] { EvaluateDepth(Options(dir_->File("neg.npy"))); },
                            dir_->File("neg.npy") + ":", "a negative depth");
}

TEST_F(DepthOnGeneratedDrives, AMissingScanStopsOrIsSkippedAndCounted) {
  const std::string raw2 = dir_->File("raw_missing");
  fs::copy(dir_->File("raw"), raw2, fs::copy_options::recursive);
  char frame[32];
  std::snprintf(frame, sizeof(frame), "%010lld.bin", static_cast<long long>(refs_[2].frame));
  const std::string scan =
      raw2 + "/" + refs_[2].date + "/" + refs_[2].drive + "/velodyne_points/data/" + frame;
  fs::remove(scan);
  DepthEvalOptions o = Options(dir_->File("small.npy"));
  o.data_root = raw2;
  testing::ExpectInputError([&] { EvaluateDepth(o); }, scan + ":", "is missing");
  o.skip_missing = true;
  const DepthReport r = EvaluateDepth(o);
  EXPECT_EQ(r.skipped, 1u);
  EXPECT_EQ(r.images.size(), 11u);
  EXPECT_EQ(r.skipped_names.front(), ingest::FormatImageRef(refs_[2]));
  EXPECT_NE(DepthReportMarkdown(r).find("1 skipped"), std::string::npos);
  fs::remove_all(raw2);
}

TEST_F(DepthOnGeneratedDrives, PngFolderAndDisparityInputs) {
  // A folder of KITTI depth PNGs named %06d.png in list order.
  const NpyFloatArray small = ReadNpyFloat(dir_->File("small.npy"));
  const size_t h = small.shape[1], w = small.shape[2];
  fs::create_directories(dir_->File("png"));
  std::vector<float> disparity(small.values.size());
  for (size_t i = 0; i < small.shape[0]; ++i) {
    cv::Mat depth(static_cast<int>(h), static_cast<int>(w), CV_32F,
                  const_cast<float*>(small.values.data() + i * h * w));
    cv::Mat png;
    depth.convertTo(png, CV_16U, 256.0);
    char name[32];
    std::snprintf(name, sizeof(name), "%06zu.png", i);
    cv::imwrite(dir_->File("png/") + name, png);
  }
  // Where the truth has no depth (sky), a far disparity (a network never outputs 0).
  for (size_t i = 0; i < disparity.size(); ++i)
    disparity[i] = 1.0f / (small.values[i] > 0 ? small.values[i] : 200.0f);
  WriteNpyFloat(dir_->File("disp.npy"), small.shape, disparity);
  const DepthReport from_npy = EvaluateDepth(Options(dir_->File("small.npy")));
  const DepthReport from_png = EvaluateDepth(Options(dir_->File("png")));
  EXPECT_NEAR(from_png.mean.abs_rel, from_npy.mean.abs_rel, 2e-3);  // 1/256 m quantisation
  // HDF5 predictions: a dataset "depth", N x H x W float32.
  {
    h5::Handle file = h5::CreateFile(dir_->File("pred.h5"));
    h5::WriteFloats(file.get(), "depth", {small.shape[0], h, w}, small.values, {}, 0,
                    dir_->File("pred.h5"));
  }
  EXPECT_EQ(EvaluateDepth(Options(dir_->File("pred.h5"))).mean.abs_rel, from_npy.mean.abs_rel);
  DepthEvalOptions disp = Options(dir_->File("disp.npy"));
  disp.disparity = true;
  // The sky's far disparity (200 m instead of 0) blends into the skyline when resized.
  EXPECT_NEAR(EvaluateDepth(disp).mean.abs_rel, from_npy.mean.abs_rel, 3e-3);
}

}  // namespace
}  // namespace idvo::evaluate
