// `idvo evaluate pose --preset`, `idvo evaluate batch` (manifest in TOML and JSON, or flags),
// `idvo report --manifest` and the leakage guard, through the command line.
#include "common/json_schema.h"
#include "dataset/store.h"
#include "schemas/schemas.h"
#include "tests/cli_run.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <filesystem>

namespace fs = std::filesystem;

namespace idvo::cli {
namespace {

using testing::CliRun;
using testing::Idvo;
using testing::TempDir;

nlohmann::json ReadJson(const std::string& path) {
  return nlohmann::json::parse(testing::ReadAll(path));
}

class PresetCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto gt = testing::CarTrajectory(400, 2);
    gt_ = dir_.Write("09.txt", testing::KittiText(gt));
    auto pred = gt;
    for (size_t i = 0; i < pred.size(); ++i) {
      pred[i].topRightCorner<3, 1>() *= 1.3;
      pred[i](0, 3) += 0.02 * std::sin(0.2 * static_cast<double>(i));
    }
    pred_ = dir_.Write("pred.txt", testing::KittiText(pred));
  }
  TempDir dir_;
  std::string gt_, pred_;
};

TEST_F(PresetCli, PresetEqualsItsPlainFlagsAndFlagsRefineIt) {
  const CliRun a = Idvo({"evaluate", "pose", "--gt", gt_, "--pred", pred_, "--preset",
                         "kitti-devkit", "--step", "1", "--json", dir_.File("a.json")});
  ASSERT_EQ(a.code, 0) << a.err;
  const CliRun b =
      Idvo({"evaluate", "pose", "--gt", gt_, "--pred", pred_, "--align", "none",
            "--kitti-precision", "float32", "--step", "1", "--json", dir_.File("b.json")});
  ASSERT_EQ(b.code, 0) << b.err;
  nlohmann::json ja = ReadJson(dir_.File("a.json"));
  nlohmann::json jb = ReadJson(dir_.File("b.json"));
  EXPECT_EQ(ja["settings"]["preset"], "kitti-devkit");
  EXPECT_EQ(ja["settings"]["kitti"]["step_frames"], 1);  // refined by --step
  EXPECT_EQ(ja["settings"]["kitti"]["precision"], "float32");
  EXPECT_EQ(ja["settings"]["alignment"], "none");
  EXPECT_TRUE(jb["settings"]["preset"].is_null());
  ja["settings"].erase("preset");
  jb["settings"].erase("preset");
  EXPECT_EQ(ja, jb);
  EXPECT_NE(a.out.find("Settings: `idvo "), std::string::npos);
  EXPECT_NE(a.out.find("preset=kitti-devkit"), std::string::npos);
  const JsonSchema schema(nlohmann::json::parse(schemas::kPoseMetrics));
  const auto errors = schema.Validate(ReadJson(dir_.File("a.json")));
  EXPECT_TRUE(errors.empty()) << errors.front();

  // An alignment flag on top of a preset wins over the preset's.
  const CliRun c = Idvo({"evaluate", "pose", "--gt", gt_, "--pred", pred_, "--preset",
                         "kitti-devkit", "--align", "sim3", "--json", dir_.File("c.json")});
  ASSERT_EQ(c.code, 0) << c.err;
  const nlohmann::json jc = ReadJson(dir_.File("c.json"));
  EXPECT_EQ(jc["settings"]["alignment"], "sim3");
  EXPECT_EQ(jc["settings"]["kitti"]["step_frames"], 10);
  // Aligned and unaligned side by side.
  EXPECT_TRUE(jc["sequences"][0].contains("ape_unaligned"));
  EXPECT_GT(jc["sequences"][0]["ape_unaligned"]["translation_m"]["rmse"].get<double>(),
            jc["sequences"][0]["ape"]["translation_m"]["rmse"].get<double>());
  // The list of presets.
  const CliRun list = Idvo({"evaluate", "presets"});
  ASSERT_EQ(list.code, 0);
  for (const char* name :
       {"kitti-devkit", "kitti-odom-eval-7dof", "sfmlearner-ate5", "evo-ape-sim3", "tum-rgbd-ate",
        "eigen-garg-median", "monodepth2-stereo"}) {
    EXPECT_NE(list.out.find(std::string("**") + name + "**"), std::string::npos) << name;
  }
  EXPECT_EQ(Idvo({"evaluate", "pose", "--gt", gt_, "--pred", pred_, "--preset", "devkit"}).code, 2);
}

TEST_F(PresetCli, ImportFlagsReadRelativePoses) {
  // The prediction as relative motions (12 numbers a line): the same numbers as absolute.
  const auto gt = testing::CarTrajectory(400, 2);
  std::string rel;
  for (size_t i = 0; i + 1 < gt.size(); ++i) {
    const Pose m = InverseRigid(gt[i]) * gt[i + 1];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        char v[32];
        std::snprintf(v, sizeof(v), "%.17g", m(r, c));
        rel += std::string(v) + (r == 2 && c == 3 ? "\n" : " ");
      }
    }
  }
  const std::string rel_path = dir_.Write("rel.txt", rel);
  const CliRun r = Idvo({"evaluate", "pose", "--gt", gt_, "--pred", rel_path, "--relative",
                         "matrix", "--json", dir_.File("r.json")});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = ReadJson(dir_.File("r.json"));
  EXPECT_LT(j["sequences"][0]["ape"]["translation_m"]["max"].get<double>(), 1e-6);
  EXPECT_NE(j["settings"]["import"]["relative"].get<std::string>().find("cam_i_from_cam_i+1"),
            std::string::npos);
  EXPECT_NE(r.out.find("prediction: relative poses"), std::string::npos);
  // Read as absolute, the count is one short: the message says why.
  const CliRun wrong = Idvo({"evaluate", "pose", "--gt", gt_, "--pred", rel_path});
  EXPECT_EQ(wrong.code, 1);
  EXPECT_NE(wrong.err.find("counts differ by 1"), std::string::npos) << wrong.err;
}

class BatchCli : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const std::string seq : {"09", "10"}) {
      const auto gt = testing::CarTrajectory(300, seq == "09" ? 3 : 4);
      dir_.Write("poses/" + seq + ".txt", testing::KittiText(gt));
      for (int run = 1; run <= 3; ++run) {
        auto p = gt;
        for (size_t i = 0; i < p.size(); ++i)
          p[i](0, 3) += 0.01 * run * std::sin(0.1 * static_cast<double>(i) + run);
        dir_.Write("ours/" + std::to_string(run) + "/" + seq + ".txt", testing::KittiText(p));
      }
      auto q = gt;
      for (auto& pose : q) pose(2, 3) += 0.5;
      dir_.Write("classic/" + seq + ".txt", testing::KittiText(q));
    }
    manifest_ = dir_.Write("m.toml",
                           "ground_truth = \"poses/{seq}.txt\"\n"
                           "sequences = [\"09\", \"10\"]\n"
                           "runs = [\"1\", \"2\", \"3\"]\n"
                           "preset = \"evo-ape-se3\"\n"
                           "[[methods]]\nname = \"ours\"\npattern = \"ours/{run}/{seq}.txt\"\n"
                           "[[methods]]\nname = \"classic\"\npattern = \"classic/{seq}.txt\"\n");
  }
  TempDir dir_;
  std::string manifest_;
};

TEST_F(BatchCli, ManifestWritesEveryExportAndNeverOverwrites) {
  const std::vector<std::string> args = {"evaluate",   "batch",
                                         "--manifest", manifest_,
                                         "--markdown", dir_.File("t.md"),
                                         "--csv",      dir_.File("t.csv"),
                                         "--json",     dir_.File("t.json"),
                                         "--latex",    dir_.File("t.tex"),
                                         "--report",   dir_.File("t.html")};
  const CliRun r = Idvo(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(testing::ReadAll(dir_.File("t.md")), r.out);
  EXPECT_NE(r.out.find("2 methods x 2 sequences x 3 runs"), std::string::npos);
  EXPECT_NE(r.out.find("preset=evo-ape-se3"), std::string::npos);
  const nlohmann::json j = ReadJson(dir_.File("t.json"));
  const auto errors = JsonSchema(nlohmann::json::parse(schemas::kPoseBatch)).Validate(j);
  EXPECT_TRUE(errors.empty()) << errors.front();
  nlohmann::json broken = j;
  broken["cells"][0]["metric"] = "ate";
  EXPECT_FALSE(JsonSchema(nlohmann::json::parse(schemas::kPoseBatch)).Validate(broken).empty());
  EXPECT_EQ(j["settings"]["alignment"], "se3");
  EXPECT_EQ(j["manifest"]["methods"][1]["runs"], nlohmann::json::array({""}));  // no {run}
  const std::string tex = testing::ReadAll(dir_.File("t.tex"));
  EXPECT_NE(tex.find("\\begin{tabular}"), std::string::npos);
  const std::string html = testing::ReadAll(dir_.File("t.html"));
  for (const char* name : {"ours#1", "ours#3", "classic", "Methods and runs"})
    EXPECT_NE(html.find(name), std::string::npos) << name;
  // Again without --force: refused, nothing changed.
  const std::string before = testing::ReadAll(dir_.File("t.json"));
  const CliRun again = Idvo(args);
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.err.find("already exists; pass --force"), std::string::npos) << again.err;
  EXPECT_EQ(testing::ReadAll(dir_.File("t.json")), before);

  // The same batch from flags gives the same cells.
  const CliRun flags = Idvo(
      {"evaluate", "batch", "--gt", dir_.File("poses/{seq}.txt"), "--sequences", "09,10", "--runs",
       "1,2,3", "--preset", "evo-ape-se3", "--method", "ours=" + dir_.File("ours/{run}/{seq}.txt"),
       "--method", "classic=" + dir_.File("classic/{seq}.txt"), "--json", dir_.File("f.json")});
  ASSERT_EQ(flags.code, 0) << flags.err;
  EXPECT_EQ(ReadJson(dir_.File("f.json"))["cells"], j["cells"]);

  // idvo report takes the same manifest.
  const CliRun page = Idvo({"report", "--manifest", manifest_, "-o", dir_.File("page.html")});
  ASSERT_EQ(page.code, 0) << page.err;
  const std::string p = testing::ReadAll(dir_.File("page.html"));
  EXPECT_NE(p.find("ours#2"), std::string::npos);
  EXPECT_NE(p.find("Methods and runs"), std::string::npos);
}

TEST_F(BatchCli, BadManifestIsOneLineNamingTheFile) {
  const std::string bad = dir_.Write("bad.toml", "sequences = [\"09\"\nmethods = 3\n");
  const CliRun r = Idvo({"evaluate", "batch", "--manifest", bad});
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err.rfind("idvo: error: " + bad + ":", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  const CliRun missing = Idvo({"evaluate", "batch", "--manifest", manifest_, "--runs", "1,4"});
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("method ours, sequence 09, run 4"), std::string::npos) << missing.err;
}

// Deep nesting overflowed toml11's recursive parser (issue 17): refused before parsing, in one
// line naming the file and the line; brackets inside strings and comments do not count.
TEST_F(BatchCli, DeeplyNestedTomlIsRefusedBeforeParsing) {
  const std::string deep = dir_.Write("deep.toml", "x = " + std::string(200000, '[') + "\n");
  const CliRun r = Idvo({"evaluate", "batch", "--manifest", deep});
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "idvo: error: " + deep +
                       ":1: nests arrays or tables more than 32 deep; a manifest needs a few "
                       "levels\n");
  const std::string quoted =
      dir_.Write("quoted.toml", "# [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[\ntitle = \"" +
                                    std::string(40, '[') + "\"\nsequences = 3\n");
  const CliRun q = Idvo({"evaluate", "batch", "--manifest", quoted});
  EXPECT_EQ(q.code, 1);
  EXPECT_EQ(q.err.find("nests"), std::string::npos) << q.err;  // an ordinary manifest error
}

// A store of tiny blank frames: one raw shot per (drive, first, last).
std::string WriteStore(const TempDir& dir, const std::string& drive, int64_t first, int64_t last) {
  const std::string path = dir.File("train.h5");
  dataset::StoreWriter writer(path, 16, 16, 2, 1);
  const cv::Mat frame(16, 16, CV_8UC3, cv::Scalar(0, 0, 0));
  dataset::ShotMeta meta;
  meta.kind = "kitti_raw";
  meta.drive = drive;
  meta.date = drive.substr(0, 10);
  writer.BeginShot(meta);
  for (int64_t id = first; id <= last; ++id)
    writer.AddFrame(frame, 0.1 * static_cast<double>(id - first), id, 1.0, nullptr);
  EXPECT_TRUE(writer.EndShot());
  writer.Finish(nlohmann::json::object(), nlohmann::json::array());
  return path;
}

TEST(LeakageGuardCli, RefusesAStoreBuiltFromAnOdometryTestDrive) {
  const std::string shared = testing::SharedDataDir();
  const std::string splits = shared + "/kitti/splits";
  if (shared.empty() || !fs::exists(splits + "/odometry_to_raw.txt")) {
    GTEST_SKIP() << "../shared/data not found: leakage test skipped";
  }
  TempDir dir;
  const auto gt = testing::CarTrajectory(200, 9);
  const std::string gt_path = dir.Write("09.txt", testing::KittiText(gt));
  // Sequence 09 was cut from 2011_09_30_drive_0033 frames 0-1590.
  const std::string store = WriteStore(dir, "2011_09_30_drive_0033_sync", 200, 219);
  const std::vector<std::string> base = {"evaluate", "pose",          "--gt", gt_path,    "--pred",
                                         gt_path,    "--train-store", store,  "--splits", splits};
  std::vector<std::string> args = base;
  args.insert(args.end(), {"--json", dir.File("out.json")});
  const CliRun refused = Idvo(args);
  EXPECT_EQ(refused.code, 1);
  EXPECT_NE(refused.err.find("odometry sequence 09"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("20 frames"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("--allow-overlap"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(dir.File("out.json")));
  // Flagged with --allow-overlap, in every output.
  args.push_back("--allow-overlap");
  const CliRun flagged = Idvo(args);
  ASSERT_EQ(flagged.code, 0) << flagged.err;
  EXPECT_NE(flagged.out.find("**Leakage flagged:"), std::string::npos);
  const nlohmann::json j = ReadJson(dir.File("out.json"));
  EXPECT_NE(j["settings"]["leakage"].get<std::string>().find("odometry sequence 09"),
            std::string::npos);
  // Another sequence name (10: another drive) passes.
  const std::string ten = dir.Write("10.txt", testing::KittiText(gt));
  const CliRun other = Idvo(
      {"evaluate", "pose", "--gt", ten, "--pred", ten, "--train-store", store, "--splits", splits});
  EXPECT_EQ(other.code, 0) << other.err;
}

TEST(LeakageGuardCli, RefusesDepthEvaluationOnADriveOfTheStore) {
  TempDir dir;
  ASSERT_EQ(Idvo({"-q", "synth", "--out", dir.File("raw"), "--drives", "1", "--test-drives", "1",
                  "--frames", "8", "--width", "310", "--height", "94", "--sensors",
                  "cam2,velodyne,depth", "--test-frames", "4"})
                .code,
            0);
  // The drive of the first listed test image.
  const std::string list = testing::ReadAll(dir.File("raw/test_files_eigen.txt"));
  const std::string first = list.substr(0, list.find('\n'));
  const size_t slash = first.find('/');
  const std::string drive = first.substr(slash + 1, first.find('/', slash + 1) - slash - 1);
  const std::string store = WriteStore(dir, drive, 0, 3);
  const CliRun r = Idvo({"evaluate", "depth", "--data", dir.File("raw"), "--pred",
                         dir.File("unused.npy"), "--train-store", store});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("Eigen test drive"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("4 frames"), std::string::npos) << r.err;
  const CliRun alone =
      Idvo({"evaluate", "pose", "--gt", dir.File("x"), "--pred", dir.File("x"), "--allow-overlap"});
  EXPECT_EQ(alone.code, 1);
  EXPECT_NE(alone.err.find("need --train-store"), std::string::npos) << alone.err;
}

}  // namespace
}  // namespace idvo::cli
