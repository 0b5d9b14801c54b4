#include "dataset/store.h"

#include "common/error.h"
#include "common/json_schema.h"
#include "common/random.h"
#include "dataset/leakage.h"
#include "h5/h5.h"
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

// A depth map with exact zeros (no depth) among values of 0.5..80 m.
cv::Mat RandomDepth(int height, int width, uint64_t seed) {
  cv::Mat depth(height, width, CV_32F);
  Rng rng(seed);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u)
      depth.at<float>(v, u) = rng.Chance(0.3) ? 0.0f : static_cast<float>(rng.Uniform(0.5, 80.0));
  }
  return depth;
}

TEST(StoreWriter, RoundTripsDepthExactly) {
  TempDir dir;
  const std::string path = dir.File("store.h5");
  std::vector<cv::Mat> depths;
  {
    StoreWriter writer(path, 16, 24, 3, 3);
    ShotMeta meta = Meta("2011_09_26_drive_0001_sync", 2);
    meta.depth_source = kDepthVelodyne;
    writer.BeginShot(meta);
    for (int k = 0; k < 5; ++k) {  // the first frames wait in the buffer, the later do not
      depths.push_back(RandomDepth(16, 24, static_cast<uint64_t>(k) + 7));
      writer.AddFrame(RandomFrame(16, 24, static_cast<uint64_t>(k) + 1), 0.1 * k, k, 1.0, nullptr,
                      depths.back());
    }
    EXPECT_TRUE(writer.EndShot());
    writer.BeginShot(Meta("2011_09_26_drive_0001_sync", 3));  // no depth
    for (int k = 0; k < 3; ++k) writer.AddFrame(RandomFrame(16, 24, 9), 0.1 * k, k, 1.0, nullptr);
    writer.Finish(nlohmann::json::object(), nlohmann::json::array());
  }
  const SnippetStore store(path);
  ASSERT_TRUE(store.has_depth(0));
  EXPECT_FALSE(store.has_depth(1));
  EXPECT_EQ(store.shots()[0].meta.depth_source, kDepthVelodyne);
  EXPECT_EQ(store.shots()[1].meta.depth_source, "");
  for (size_t k = 0; k < 5; ++k) {
    const cv::Mat depth = store.ReadDepth(0, k);
    ASSERT_EQ(depth.type(), CV_32F);
    EXPECT_EQ(cv::norm(depth, depths[k], cv::NORM_INF), 0.0) << k;
  }
  EXPECT_THROW(store.ReadDepth(0, 5), InputError);
  testing::ExpectInputError([&] { store.ReadDepth(1, 0); }, path + ":", "holds no depth");
  const nlohmann::json d = DescribeHdf5(path);
  const auto& depth = d["groups"]["shots"]["groups"]["000000"]["datasets"]["depth"];
  EXPECT_EQ(depth["dtype"], "float32");
  EXPECT_EQ(depth["shape"], nlohmann::json({5, 16, 24}));
  EXPECT_EQ(depth["chunks"], nlohmann::json({1, 16, 24}));
  EXPECT_EQ(depth["filters"], nlohmann::json({"shuffle", "deflate"}));
  EXPECT_EQ(depth["attributes"]["source"]["value"], "velodyne");
  EXPECT_FALSE(d["groups"]["shots"]["groups"]["000001"]["datasets"].contains("depth"));
  const auto errors = ValidateStore(path);
  EXPECT_TRUE(errors.empty()) << errors.front();
}

TEST(ValidateStore, RejectsDepthOfAnotherLengthOrWithoutSource) {
  TempDir dir;
  const std::string path = dir.File("s.h5");
  {
    StoreWriter writer(path, 8, 8, 2, 1);
    for (int camera : {2, 3}) {
      writer.BeginShot(Meta("2011_09_26_drive_0001_sync", camera));
      for (int k = 0; k < 3; ++k) writer.AddFrame(RandomFrame(8, 8, 1), k, k, 1.0, nullptr);
    }
    writer.Finish(nlohmann::json::object(), nlohmann::json::array());
  }
  {  // shot 0: four depth maps for three frames; shot 1: maps of the right length, no source
    h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    h5::Handle shot0 = h5::OpenGroup(file.get(), "shots/000000", path);
    h5::WriteFloats(shot0.get(), "depth", {4, 8, 8}, std::vector<float>(4 * 64, 1.0f), {1, 8, 8}, 1,
                    path);
    h5::Handle depth(H5Dopen2(shot0.get(), "depth", H5P_DEFAULT), H5Dclose);
    h5::WriteString(depth.get(), "source", kDepthSynthDense, path);
  }
  std::vector<std::string> errors = ValidateStore(path);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("/shots/000000/depth: length differs from frames"), std::string::npos)
      << errors[0];
  {
    h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    h5::Handle shot1 = h5::OpenGroup(file.get(), "shots/000001", path);
    h5::WriteFloats(shot1.get(), "depth", {3, 8, 8}, std::vector<float>(3 * 64, 1.0f), {1, 8, 8}, 1,
                    path);
  }
  errors = ValidateStore(path);  // the schema requires the source attribute
  EXPECT_FALSE(errors.empty());
}

TEST(ResizeDepth, TakesTheNearestValidDepthOfEachFootprint) {
  cv::Mat depth = (cv::Mat_<float>(4, 4) << 5, 0, 0, 0,  //
                   3, 7, 0, 0,                           //
                   9, 9, 0, 2,                           //
                   9, 8, 4, 0);
  const cv::Mat half = ResizeDepth(depth, cv::Size(2, 2));
  EXPECT_EQ(half.at<float>(0, 0), 3.0f);
  EXPECT_EQ(half.at<float>(0, 1), 0.0f);  // no depth in the block: none, not an average
  EXPECT_EQ(half.at<float>(1, 0), 8.0f);
  EXPECT_EQ(half.at<float>(1, 1), 2.0f);
  EXPECT_EQ(cv::norm(ResizeDepth(depth, depth.size()), depth, cv::NORM_INF), 0.0);
  // Enlarging repeats the pixel under each output pixel's centre.
  const cv::Mat twice = ResizeDepth(depth, cv::Size(8, 8));
  for (int v = 0; v < 8; ++v) {
    for (int u = 0; u < 8; ++u) EXPECT_EQ(twice.at<float>(v, u), depth.at<float>(v / 2, u / 2));
  }
}

TEST(ResizeDepth, KeepsEverySparsePointsValueAtAnySize) {
  Rng rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const int width = 20 + static_cast<int>(rng.Next() % 200),
              height = 10 + static_cast<int>(rng.Next() % 100);
    cv::Mat depth = cv::Mat::zeros(height, width, CV_32F);
    const int u = static_cast<int>(rng.Next() % static_cast<uint64_t>(width)),
              v = static_cast<int>(rng.Next() % static_cast<uint64_t>(height));
    depth.at<float>(v, u) = 12.5f;
    const cv::Size size(8 + static_cast<int>(rng.Next() % 100),
                        8 + static_cast<int>(rng.Next() % 60));
    const cv::Mat out = ResizeDepth(depth, size);
    if (size.width <= width && size.height <= height) {
      // Reducing: the point lands in exactly one output pixel, the one whose box holds it.
      EXPECT_EQ(cv::countNonZero(out), 1) << width << "x" << height << " -> " << size;
      cv::Point at;
      cv::minMaxLoc(out, nullptr, nullptr, nullptr, &at);
      EXPECT_EQ(out.at<float>(at), 12.5f);
      EXPECT_NEAR((at.x + 0.5) * width / size.width, u + 0.5, 0.5 * width / size.width + 1e-9);
      EXPECT_NEAR((at.y + 0.5) * height / size.height, v + 0.5, 0.5 * height / size.height + 1e-9);
    }
    double largest = 0;
    cv::minMaxLoc(out, nullptr, &largest);
    EXPECT_TRUE(largest == 12.5 || largest == 0.0);  // never a new value
  }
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

// A store written per drive, `shots` shots of `frames` random frames each.
std::string WriteStore(const std::string& path, const std::string& drive, int shots, int frames,
                       int height, uint64_t seed) {
  StoreWriter writer(path, height, 12, 3, 1);
  for (int s = 0; s < shots; ++s) {
    writer.BeginShot(Meta(drive, 2 + s));
    for (int k = 0; k < frames; ++k) {
      const Pose pose = MakePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, k));
      writer.AddFrame(RandomFrame(height, 12, seed + 100 * s + k), 0.1 * k, k, 1.0, &pose);
    }
    writer.EndShot();
  }
  writer.Finish(nlohmann::json::object(), nlohmann::json::array());
  return path;
}

// A folder of stores is one store: the files' shots one after the other (name order), each
// frame read from its file, the snippet index shifted; other frame sizes are refused.
TEST(SnippetStore, AFolderOfStoresIsOneStore) {
  TempDir dir;
  std::filesystem::create_directories(dir.File("stores"));
  const std::string a =
      WriteStore(dir.File("stores/a.h5"), "2011_09_26_drive_0001_sync", 2, 5, 8, 1);
  const std::string b =
      WriteStore(dir.File("stores/b.h5"), "2011_09_26_drive_0002_sync", 1, 4, 8, 7);
  dir.Write("stores/notes.txt", "not a store");
  const SnippetStore folder(dir.File("stores"));
  const SnippetStore first(a), second(b);
  ASSERT_EQ(folder.shots().size(), 3u);
  EXPECT_EQ(folder.shots()[2].meta.drive, "2011_09_26_drive_0002_sync");
  EXPECT_EQ(folder.snippets().size(), first.snippets().size() + second.snippets().size());
  EXPECT_EQ(folder.snippets().back(), std::make_pair(2u, 1u));
  EXPECT_EQ(cv::norm(folder.ReadFrame(1, 4), first.ReadFrame(1, 4), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(folder.ReadFrame(2, 3), second.ReadFrame(0, 3), cv::NORM_INF), 0.0);
  // The leakage guard sees every file's drives.
  const StoreFrames frames = ReadStoreFrames(dir.File("stores"));
  EXPECT_EQ(frames.raw.size(), 2u);
  EXPECT_EQ(frames.raw.count("2011_09_26_drive_0002"), 1u);
  WriteStore(dir.File("stores/c.h5"), "2011_09_26_drive_0003_sync", 1, 4, 16, 9);
  testing::ExpectInputError([&] { SnippetStore mixed(dir.File("stores")); },
                            dir.File("stores/c.h5") + ":", "holds frames 12x16, window 3");
  std::filesystem::create_directories(dir.File("empty"));
  testing::ExpectInputError([&] { SnippetStore none(dir.File("empty")); }, dir.File("empty") + ":",
                            "is a folder without .h5 stores");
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

// A valid two-shot store (8x8, window 2, three frames each, poses), then one change made to
// it through the HDF5 API, as a corrupted or hand-edited file would have it.
class HostileStore : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = dir_.File("s.h5");
    StoreWriter writer(path_, 8, 8, 2, 4);
    for (int camera : {2, 3}) {
      writer.BeginShot(Meta("2011_09_26_drive_0001_sync", camera));
      for (int k = 0; k < 3; ++k) {
        Pose pose = Pose::Identity();
        pose(2, 3) = k;
        writer.AddFrame(RandomFrame(8, 8, static_cast<uint64_t>(k)), 0.1 * k, k, 1.0, &pose);
      }
    }
    writer.Finish(nlohmann::json::object(), nlohmann::json::array());
  }
  // Opens the file for writing and hands `edit` the root.
  template <typename Fn>
  void Edit(Fn&& edit) {
    h5::Handle file(H5Fopen(path_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    ASSERT_TRUE(file);
    edit(file.get());
  }
  void ReplaceDoubles(hid_t root, const std::string& name, const std::vector<hsize_t>& shape,
                      const std::vector<double>& values) {
    ASSERT_GE(H5Ldelete(root, name.c_str(), H5P_DEFAULT), 0);
    h5::WriteDoubles(root, name, shape, values, path_);
  }
  void ReplaceInts(hid_t root, const std::string& name, const std::vector<hsize_t>& shape,
                   const std::vector<int64_t>& values) {
    ASSERT_GE(H5Ldelete(root, name.c_str(), H5P_DEFAULT), 0);
    h5::WriteInts(root, name, shape, values, path_);
  }
  // Every reader refuses the file in one line naming it; inspect's validation refuses it too
  // (its layout checks may name the first problem differently).
  void ExpectRefused(const std::string& part) {
    testing::ExpectInputError([&] { SnippetStore store(path_); }, path_ + ": ", part);
    EXPECT_FALSE(ValidateStore(path_).empty());
  }
  TempDir dir_;
  std::string path_;
};

TEST_F(HostileStore, TheUntouchedStoreIsValidAndEveryFrameDecodes) {
  EXPECT_TRUE(ValidateStore(path_).empty());
  EXPECT_TRUE(CheckStoreData(SnippetStore(path_)).empty());
}

TEST_F(HostileStore, AShotWithoutFrames) {
  Edit([&](hid_t root) { ReplaceInts(root, "shots/000000/frame_ids", {0}, {}); });
  ExpectRefused("/shots/000000: 0 frames, fewer than a window of 2");
}

// The trainer reads frames into buffers sized by the file's attributes: frames of another size
// are refused when the store opens, not written past a buffer.
TEST_F(HostileStore, FramesOfAnotherSizeThanTheAttributesSay) {
  Edit([&](hid_t root) {
    ASSERT_GE(H5Adelete(root, "width"), 0);
    h5::WriteInt(root, "width", 16, path_);
  });
  testing::ExpectInputError([&] { SnippetStore store(path_); }, path_ + ": ",
                            "/shots/000000: frames is not [3, 8, 16, 3]");
}

TEST_F(HostileStore, NonFinitePosesAndTimestamps) {
  Edit([&](hid_t root) {
    std::vector<double> poses(48, 0.0);
    poses[5] = std::nan("");
    ReplaceDoubles(root, "shots/000001/poses", {3, 4, 4}, poses);
  });
  ExpectRefused("/shots/000001: poses holds NaN or infinite values");
  SetUp();
  Edit([&](hid_t root) {
    ReplaceDoubles(root, "shots/000000/timestamps_s", {3}, {0.0, INFINITY, 0.2});
  });
  ExpectRefused("/shots/000000: timestamps_s holds NaN or infinite values");
}

TEST_F(HostileStore, ZeroFocalLength) {
  Edit([&](hid_t root) {
    ReplaceDoubles(root, "shots/000000/intrinsics", {3, 3}, {0, 0, 4, 0, 240, 4, 0, 0, 1});
  });
  ExpectRefused("/shots/000000: intrinsics need finite values and positive focal lengths");
}

TEST_F(HostileStore, ASnippetOutsideItsShot) {
  Edit([&](hid_t root) { ReplaceInts(root, "snippets", {2, 2}, {0, 0, 1, 2}); });
  ExpectRefused("/snippets: entry 1 (1, 2) leaves its shot");
  Edit([&](hid_t root) { ReplaceInts(root, "snippets", {1, 2}, {7, 0}); });
  testing::ExpectInputError([&] { SnippetStore store(path_); }, path_ + ": ",
                            "/snippets: entry 0 (7, 0) leaves its shot");
}

TEST_F(HostileStore, OptionsThatAreNotJson) {
  Edit([&](hid_t root) {
    ASSERT_GE(H5Adelete(root, "options"), 0);
    h5::WriteString(root, "options", "{not json", path_);
  });
  testing::ExpectInputError([&] { SnippetStore store(path_); }, path_ + ": ",
                            "attribute options is not a JSON object");
}

// Strings of a corrupted file need not be UTF-8: the report names them with U+FFFD (the schema's
// message used to throw from nlohmann's dump of the value).
TEST_F(HostileStore, AStringAttributeThatIsNotUtf8) {
  Edit([&](hid_t root) {
    h5::Handle shot(H5Gopen2(root, "shots/000000", H5P_DEFAULT), H5Gclose);
    ASSERT_GE(H5Adelete(shot.get(), "kind"), 0);
    h5::WriteString(shot.get(), "kind", "kitti\x93raw", path_);
    h5::WriteString(root, "note\xff", "x", path_);
  });
  const std::vector<std::string> errors = ValidateStore(path_);
  ASSERT_FALSE(errors.empty());
  bool named = false;
  for (const std::string& e : errors)
    named = named || e.find("\"kitti\xef\xbf\xbdraw\" is not one of") != std::string::npos;
  EXPECT_TRUE(named) << errors[0];
  EXPECT_TRUE(DescribeHdf5(path_)["attributes"].contains("note\xef\xbf\xbd"));
}

// A group that links to its ancestor (legal in HDF5, never in a store) made the description
// recurse until the stack overflowed; it is refused by name.
TEST_F(HostileStore, AGroupThatLinksToItsAncestor) {
  Edit([&](hid_t root) {
    ASSERT_GE(H5Lcreate_hard(root, "shots", root, "shots/000000/loop", H5P_DEFAULT, H5P_DEFAULT),
              0);
  });
  testing::ExpectInputError([&] { ValidateStore(path_); }, path_ + ": ",
                            "has groups nested deeper than 16 levels (a link cycle?)");
}

// An attribute of many values read as one would write past the variable it is read into.
TEST_F(HostileStore, AnAttributeOfManyValuesWhereOneIsExpected) {
  Edit([&](hid_t root) {
    ASSERT_GE(H5Adelete(root, "height"), 0);
    const hsize_t n = 1000;
    h5::Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
    h5::Handle attribute(
        H5Acreate2(root, "height", H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    const std::vector<int64_t> values(n, 8);
    ASSERT_GE(H5Awrite(attribute.get(), H5T_NATIVE_INT64, values.data()), 0);
  });
  testing::ExpectInputError([&] { SnippetStore store(path_); }, path_ + ": ",
                            "attribute height does not hold one value");
  Edit([&](hid_t root) {
    ASSERT_GE(H5Adelete(root, "height"), 0);
    h5::WriteInt(root, "height", -8, path_);
  });
  testing::ExpectInputError([&] { SnippetStore store(path_); }, path_ + ": ",
                            "attribute height is -8, expected 1..16384");
}

// Bytes of a compressed frame chunk overwritten: the layout is intact, so only decoding the
// frames finds it (inspect does by default), with the shot and the frame.
TEST_F(HostileStore, ACorruptedFrameChunkIsFoundByDecoding) {
  haddr_t address = 0;
  hsize_t size = 0;
  {
    h5::Handle file(H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    h5::Handle frames(H5Dopen2(file.get(), "shots/000001/frames", H5P_DEFAULT), H5Dclose);
    h5::Handle space(H5Dget_space(frames.get()), H5Sclose);
    hsize_t offset[4] = {};
    unsigned mask = 0;
    ASSERT_GE(H5Dget_chunk_info(frames.get(), space.get(), 1, offset, &mask, &address, &size), 0);
  }
  ASSERT_GT(size, 8u);
  {
    std::FILE* file = std::fopen(path_.c_str(), "r+b");
    ASSERT_NE(file, nullptr);
    std::fseek(file, static_cast<long>(address), SEEK_SET);
    const std::string garbage(static_cast<size_t>(size), '\xAB');
    std::fwrite(garbage.data(), 1, garbage.size(), file);
    std::fclose(file);
  }
  EXPECT_TRUE(ValidateStore(path_).empty());
  const std::vector<std::string> errors = CheckStoreData(SnippetStore(path_));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0],
            "/shots/000001: frame 1 (and its depth) cannot be decoded: a corrupted chunk");
}

}  // namespace
}  // namespace idvo::dataset
