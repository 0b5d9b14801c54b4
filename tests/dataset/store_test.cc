#include "dataset/store.h"

#include "common/error.h"
#include "common/json_schema.h"
#include "common/random.h"
#include "schemas/schemas.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace idvo::dataset {
namespace {

using testing::TempDir;

cv::Mat RandomFrame(int height, int width, uint64_t seed) {
  cv::Mat frame(height, width, CV_8UC3);
  Rng rng(seed);
  for (size_t i = 0; i < frame.total() * 3; ++i) frame.data[i] = static_cast<uint8_t>(rng.Next());
  return frame;
}

ShotMeta Meta(const std::string& drive, int camera) {
  ShotMeta meta;
  meta.kind = "kitti_raw";
  meta.date = "2011_09_26";
  meta.drive = drive;
  meta.camera = camera;
  meta.intrinsics << 241.7, 0, 204.2, 0, 246.2, 59.0, 0, 0, 1;
  return meta;
}

TEST(StoreWriter, RoundTripsFramesAndMetadataExactly) {
  TempDir dir;
  const std::string path = dir.File("store.h5");
  std::vector<cv::Mat> frames;
  {
    StoreWriter writer(path, 32, 48, 3, 3);
    writer.BeginShot(Meta("2011_09_26_drive_0001_sync", 2));
    for (int k = 0; k < 7; ++k) {
      frames.push_back(RandomFrame(32, 48, static_cast<uint64_t>(k) + 1));
      const Pose pose =
          MakePose(Eigen::AngleAxisd(0.01 * k, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                   Eigen::Vector3d(0.1 * k, 0, 1.2 * k));
      writer.AddFrame(frames.back(), 0.1036 * k, 10 + k, k == 0 ? std::nan("") : 1.5 * k, &pose);
    }
    EXPECT_TRUE(writer.EndShot());
    // A shot of two frames holds no 3-frame window: dropped.
    writer.BeginShot(Meta("2011_09_26_drive_0001_sync", 3));
    writer.AddFrame(RandomFrame(32, 48, 100), 0.0, 0, 0.0, nullptr);
    writer.AddFrame(RandomFrame(32, 48, 101), 0.1, 1, 0.0, nullptr);
    EXPECT_FALSE(writer.EndShot());
    writer.BeginShot(Meta("2011_09_26_drive_0005_sync", 3));
    for (int k = 0; k < 4; ++k) {
      frames.push_back(RandomFrame(32, 48, static_cast<uint64_t>(k) + 50));
      writer.AddFrame(frames.back(), 0.1 * k, k, 2.0, nullptr);
    }
    writer.Finish({{"width", 48}}, nlohmann::json::array());
    EXPECT_EQ(writer.shots_written(), 2u);
    EXPECT_EQ(writer.frames_written(), 11u);
    EXPECT_EQ(writer.snippets(), 5u + 2u);
  }
  const SnippetStore store(path);
  EXPECT_EQ(store.height(), 32);
  EXPECT_EQ(store.width(), 48);
  EXPECT_EQ(store.window(), 3);
  ASSERT_EQ(store.shots().size(), 2u);
  const ShotInfo& a = store.shots()[0];
  EXPECT_EQ(a.meta.drive, "2011_09_26_drive_0001_sync");
  EXPECT_EQ(a.meta.camera, 2);
  EXPECT_EQ(a.meta.intrinsics(0, 0), 241.7);
  EXPECT_EQ(a.meta.intrinsics(1, 2), 59.0);
  EXPECT_EQ(a.frame_ids, (std::vector<int64_t>{10, 11, 12, 13, 14, 15, 16}));
  EXPECT_EQ(a.timestamps_s[3], 0.1036 * 3);
  EXPECT_TRUE(std::isnan(a.flow_px[0]));
  EXPECT_EQ(a.flow_px[2], 3.0);
  ASSERT_EQ(a.poses.size(), 7u);
  EXPECT_EQ(a.poses[5](2, 3), 1.2 * 5);
  EXPECT_TRUE(store.shots()[1].poses.empty());
  for (size_t k = 0; k < 7; ++k)
    EXPECT_EQ(cv::norm(store.ReadFrame(0, k), frames[k], cv::NORM_INF), 0.0) << k;
  for (size_t k = 0; k < 4; ++k)
    EXPECT_EQ(cv::norm(store.ReadFrame(1, k), frames[7 + k], cv::NORM_INF), 0.0) << k;
  ASSERT_EQ(store.snippets().size(), 7u);
  EXPECT_EQ(store.snippets().front(), std::make_pair(0u, 0u));
  EXPECT_EQ(store.snippets()[4], std::make_pair(0u, 4u));
  EXPECT_EQ(store.snippets()[5], std::make_pair(1u, 0u));
  EXPECT_EQ(store.options()["width"], 48);
  EXPECT_THROW(store.ReadFrame(1, 4), InputError);
  const auto errors = ValidateStore(path);
  EXPECT_TRUE(errors.empty()) << errors.front();
}

TEST(DescribeHdf5, ListsDatasetsWithTypesShapesAndFilters) {
  TempDir dir;
  const std::string path = dir.File("s.h5");
  {
    StoreWriter writer(path, 8, 8, 2, 5);
    writer.BeginShot(Meta("2011_09_26_drive_0001_sync", 2));
    for (int k = 0; k < 3; ++k) writer.AddFrame(RandomFrame(8, 8, 1), k, k, 1.0, nullptr);
    writer.Finish(nlohmann::json::object(), nlohmann::json::array());
  }
  const nlohmann::json d = DescribeHdf5(path);
  const auto& frames = d["groups"]["shots"]["groups"]["000000"]["datasets"]["frames"];
  EXPECT_EQ(frames["dtype"], "uint8");
  EXPECT_EQ(frames["shape"], nlohmann::json({3, 8, 8, 3}));
  EXPECT_EQ(frames["chunks"], nlohmann::json({1, 8, 8, 3}));
  EXPECT_EQ(frames["filters"], nlohmann::json({"deflate"}));
  EXPECT_EQ(d["attributes"]["format"]["value"], kStoreFormat);
  EXPECT_EQ(d["datasets"]["snippets"]["shape"], nlohmann::json({2, 2}));
}

TEST(SnippetStore, RejectsFilesThatAreNotStores) {
  TempDir dir;
  const std::string text = dir.Write("not.h5", "hello");
  testing::ExpectInputError([&] { SnippetStore store(text); }, text + ":", "is not an HDF5 file");
  testing::ExpectInputError([&] { SnippetStore store(dir.File("missing.h5")); },
                            dir.File("missing.h5") + ":", "is not an HDF5 file");
}

TEST(ValidateStore, ReportsALayoutThatBreaksTheSchema) {
  TempDir dir;
  const std::string path = dir.File("s.h5");
  {
    StoreWriter writer(path, 8, 8, 2, 0);  // deflate level 0: no filter is fine for the schema
    writer.BeginShot(Meta("2011_09_26_drive_0001_sync", 2));
    for (int k = 0; k < 3; ++k) writer.AddFrame(RandomFrame(8, 8, 1), k, k, 1.0, nullptr);
    writer.Finish(nlohmann::json::object(), nlohmann::json::array());
  }
  EXPECT_TRUE(ValidateStore(path).empty());
  // The schema itself refuses a description with a wrong dtype.
  nlohmann::json d = DescribeHdf5(path);
  d["groups"]["shots"]["groups"]["000000"]["datasets"]["frames"]["dtype"] = "float32";
  d["attributes"].erase("window");
  EXPECT_EQ(JsonSchema(nlohmann::json::parse(schemas::kSnippetStore)).Validate(d).size(), 2u);
}

}  // namespace
}  // namespace idvo::dataset
