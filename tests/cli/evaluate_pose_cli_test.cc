#include "cli/cli.h"
#include "common/json_schema.h"
#include "schemas/schemas.h"
#include "tests/cli_run.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <sstream>

namespace fs = std::filesystem;

namespace idvo::cli {
namespace {

using testing::TempDir;

using testing::CliRun;
using testing::Idvo;

// One line on stderr, starting with "idvo: error: <location>" and mentioning `part`.
void ExpectOneLineError(const CliRun& r, const std::string& location, const std::string& part) {
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("idvo: error: " + location, 0), 0u) << r.err;
  EXPECT_NE(r.err.find(part), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

class EvaluatePoseCli : public ::testing::Test {
 protected:
  void SetUp() override {
    gt_ = dir_.Write("gt.txt", testing::KittiText(testing::CarTrajectory(200, 1)));
    auto pred = testing::CarTrajectory(200, 1);
    for (size_t i = 0; i < pred.size(); ++i)
      pred[i](0, 3) += 0.01 * std::sin(0.3 * static_cast<double>(i));
    pred_ = dir_.Write("pred.txt", testing::KittiText(pred));
  }
  // Asserts that no output of a failed run exists, not even a temporary file.
  void ExpectNoOutputs() {
    EXPECT_FALSE(fs::exists(dir_.File("out.json")));
    EXPECT_FALSE(fs::exists(dir_.File("csv")));
    for (const auto& entry : fs::directory_iterator(dir_.path())) {
      EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
    }
  }
  CliRun Evaluate(const std::string& pred) {
    return Idvo({"evaluate", "pose", "--gt", gt_, "--pred", pred, "--json", dir_.File("out.json"),
                 "--csv-dir", dir_.File("csv")});
  }
  TempDir dir_;
  std::string gt_;
  std::string pred_;
};

TEST_F(EvaluatePoseCli, PrintsTablesAndWritesValidJsonAndCsv) {
  const CliRun r = Evaluate(pred_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("## 5-frame snippet ATE"), std::string::npos);
  EXPECT_NE(r.out.find("## KITTI odometry t_rel / r_rel"), std::string::npos);
  const auto doc = nlohmann::json::parse(testing::ReadAll(dir_.File("out.json")));
  const JsonSchema schema(nlohmann::json::parse(schemas::kPoseMetrics));
  const auto errors = schema.Validate(doc);
  EXPECT_TRUE(errors.empty()) << errors.front();
  EXPECT_TRUE(fs::exists(dir_.File("csv/gt_frames.csv")));
  EXPECT_TRUE(fs::exists(dir_.File("csv/gt_segments.csv")));
}

TEST_F(EvaluatePoseCli, NeverOverwritesWithoutForce) {
  ASSERT_EQ(Evaluate(pred_).code, 0);
  const std::string before = testing::ReadAll(dir_.File("out.json"));
  const CliRun again = Evaluate(pred_);
  ExpectOneLineError(again, dir_.File("out.json"), "already exists; pass --force");
  EXPECT_EQ(testing::ReadAll(dir_.File("out.json")), before);
  const CliRun forced =
      Idvo({"evaluate", "pose", "--gt", gt_, "--pred", pred_, "--json", dir_.File("out.json"),
            "--csv-dir", dir_.File("csv"), "--force", "--align", "se3"});
  EXPECT_EQ(forced.code, 0) << forced.err;
  EXPECT_NE(testing::ReadAll(dir_.File("out.json")), before);
}

// Even with --force, no output replaces one of the command's inputs (the ground truth, the
// prediction, the config file) or a folder that holds one; the inputs stay as they were.
TEST_F(EvaluatePoseCli, AnOutputNeverReplacesAnInput) {
  const std::string gt_before = testing::ReadAll(gt_);
  const std::string config = dir_.Write("eval.toml", "[evaluate.pose]\nalign = \"none\"\n");
  const auto run = [&](const std::string& flag, const std::string& path) {
    return Idvo({"--config", config, "evaluate", "pose", "--gt", gt_, "--pred", pred_, flag, path,
                 "--force"});
  };
  ExpectOneLineError(run("--json", gt_), gt_, "is one of this command's inputs");
  ExpectOneLineError(run("--json", dir_.File("./sub/../pred.txt")), dir_.File("./sub/../pred.txt"),
                     "is one of this command's inputs");
  ExpectOneLineError(run("--json", config), config, "is one of this command's inputs");
  ExpectOneLineError(run("--csv-dir", dir_.path()), dir_.path(), "one of this command's inputs");
  EXPECT_EQ(testing::ReadAll(gt_), gt_before);
  EXPECT_TRUE(fs::exists(pred_));
  EXPECT_EQ(run("--json", dir_.File("out.json")).code, 0);
}

// A file name that is not UTF-8 (Latin-1 "pr\xe9d.txt") is read and recorded with U+FFFD in the
// JSON, not an error after all the work.
TEST_F(EvaluatePoseCli, AFileNameThatIsNotUtf8) {
  const std::string latin1 = dir_.Write(
      "pr\xe9"
      "d.txt",
      testing::ReadAll(pred_));
  const CliRun r = Evaluate(latin1);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(testing::ReadAll(dir_.File("out.json")));
  EXPECT_NE(doc.dump().find("pr\xef\xbf\xbd"
                            "d.txt"),
            std::string::npos)
      << doc.dump();
}

TEST_F(EvaluatePoseCli, MissingFile) {
  ExpectOneLineError(Evaluate(dir_.File("nope.txt")), dir_.File("nope.txt") + ": ", "cannot open");
  ExpectNoOutputs();
}

TEST_F(EvaluatePoseCli, EmptyFile) {
  ExpectOneLineError(Evaluate(dir_.Write("empty.txt", "")), dir_.File("empty.txt") + ": ",
                     "contains no poses");
  ExpectNoOutputs();
}

TEST_F(EvaluatePoseCli, WrongColumnCount) {
  std::string text = testing::ReadAll(pred_);
  const size_t second = text.find('\n') + 1;
  text.insert(text.find('\n', second), " 7");
  ExpectOneLineError(Evaluate(dir_.Write("bad.txt", text)),
                     dir_.File("bad.txt") + ":2: ", "found 13 fields");
  ExpectNoOutputs();
}

TEST_F(EvaluatePoseCli, NonNumericAndNonFiniteValues) {
  std::string text = testing::ReadAll(pred_);
  std::string nan_text = text;
  nan_text.replace(0, nan_text.find(' '), "NaN");
  ExpectOneLineError(Evaluate(dir_.Write("nan.txt", nan_text)),
                     dir_.File("nan.txt") + ":1: ", "finite number");
  std::string word = text;
  word.replace(0, word.find(' '), "one");
  ExpectOneLineError(Evaluate(dir_.Write("word.txt", word)),
                     dir_.File("word.txt") + ":1: ", "\"one\"");
  ExpectNoOutputs();
}

TEST_F(EvaluatePoseCli, RotationFarFromOrthonormal) {
  std::string text = testing::ReadAll(pred_);
  text.replace(0, text.find(' '), "1.5");
  ExpectOneLineError(Evaluate(dir_.Write("rot.txt", text)),
                     dir_.File("rot.txt") + ":1: ", "not orthonormal");
  ExpectNoOutputs();
}

TEST_F(EvaluatePoseCli, DifferentLengthsWhereTheProtocolNeedsEqual) {
  std::string text = testing::ReadAll(pred_);
  text.erase(text.rfind('\n', text.size() - 2) + 1);
  ExpectOneLineError(Evaluate(dir_.Write("short.txt", text)), dir_.File("short.txt") + ": ",
                     "has 199 poses but the ground truth");
  ExpectNoOutputs();
}

TEST_F(EvaluatePoseCli, TimestampsThatAssociateNothing) {
  const std::string gt = dir_.Write(
      "gt.tum", "1.0 0 0 0 0 0 0 1\n1.1 0 0 1 0 0 0 1\n1.2 0 0 2 0 0 0 1\n1.3 0 0 3 0 0 0 1\n");
  const std::string pred = dir_.Write("pred.tum", "5.0 0 0 0 0 0 0 1\n5.1 0 0 1 0 0 0 1\n");
  const CliRun r =
      Idvo({"evaluate", "pose", "--gt", gt, "--pred", pred, "--json", dir_.File("out.json")});
  ExpectOneLineError(r, pred + ": ", "no timestamp associates");
  ExpectNoOutputs();
}

TEST_F(EvaluatePoseCli, BadFlagsAreUsageErrors) {
  const CliRun r = Idvo({"evaluate", "pose", "--gt", gt_, "--pred", pred_, "--align", "affine"});
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(r.err.empty());
  const CliRun contradiction =
      Idvo({"evaluate", "pose", "--gt", gt_, "--pred", pred_, "--gt-dir", "x"});
  EXPECT_EQ(contradiction.code, 1);
  EXPECT_NE(contradiction.err.find("not both"), std::string::npos);
  EXPECT_EQ(Idvo({}).code, 2);
}

TEST_F(EvaluatePoseCli, ManySequencesWithTheDirectoryForm) {
  dir_.Write("gt_dir/09.txt", testing::ReadAll(gt_));
  dir_.Write("gt_dir/10.txt", testing::ReadAll(gt_));
  dir_.Write("pred_dir/09.txt", testing::ReadAll(pred_));
  dir_.Write("pred_dir/10.txt", testing::ReadAll(gt_));
  const CliRun r =
      Idvo({"evaluate", "pose", "--gt-dir", dir_.File("gt_dir"), "--pred-dir",
            dir_.File("pred_dir"), "--sequences", "09,10", "--delta", "5", "--delta-unit", "m"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| 09 |"), std::string::npos);
  EXPECT_NE(r.out.find("| 10 |"), std::string::npos);
  EXPECT_NE(r.out.find("| all |"), std::string::npos);
  EXPECT_NE(r.out.find("| all (pooled) |"), std::string::npos);
}

TEST_F(EvaluatePoseCli, ConfigFileSetsFlags) {
  const std::string config =
      dir_.Write("eval.toml", "[evaluate.pose]\nalign = \"none\"\nwindow = 3\n");
  const CliRun r = Idvo({"--config", config, "evaluate", "pose", "--gt", gt_, "--pred", pred_});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("## 3-frame snippet ATE"), std::string::npos);
  EXPECT_NE(r.out.find("## APE (alignment none)"), std::string::npos);
}

// A config key or section that no command knows is refused in one line naming the file, not
// silently the default; the sections of train and infer are left to idvo-model here.
TEST_F(EvaluatePoseCli, ConfigFileTyposAreRefused) {
  const auto run = [&](const std::string& name, const std::string& text) {
    const std::string config = dir_.Write(name, text);
    return std::make_pair(
        config, Idvo({"--config", config, "evaluate", "pose", "--gt", gt_, "--pred", pred_}));
  };
  const auto [key_file, key] = run("key.toml", "[evaluate.pose]\nalignn = \"none\"\n");
  EXPECT_EQ(key.code, 2);
  EXPECT_EQ(key.err, "idvo: error: " + key_file +
                         ": unknown key \"alignn\" in section [evaluate.pose] (the keys are the "
                         "flags of idvo evaluate pose without their dashes)\n");
  const auto [section_file, section] = run("section.toml", "[evaluat.pose]\nwindow = 3\n");
  EXPECT_EQ(section.code, 2);
  EXPECT_NE(section.err.find(section_file + ": unknown section [evaluat]"), std::string::npos)
      << section.err;
  const auto [top_file, top] = run("top.toml", "window = 3\n");
  EXPECT_EQ(top.code, 2);
  EXPECT_NE(top.err.find(top_file + ": the key \"window\" is outside any section"),
            std::string::npos)
      << top.err;
  // One file for several commands: train's section is idvo-model's to check.
  const auto [shared_file, shared] =
      run("shared.toml", "[train]\nlr = 0.001\n[evaluate.pose]\nwindow = 3\n");
  EXPECT_EQ(shared.code, 0) << shared.err;
  EXPECT_NE(shared.out.find("## 3-frame snippet ATE"), std::string::npos);
}

TEST(VersionCli, PrintsTheVersion) {
  const CliRun r = Idvo({"version"});
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out.rfind("idvo 0.", 0), 0u) << r.out;
}

}  // namespace
}  // namespace idvo::cli

namespace idvo::cli {
namespace {

// The data half end to end through the command line: synth -> prepare -> inspect.
TEST(PipelineCli, SynthPrepareInspect) {
  TempDir dir;
  const CliRun synth = Idvo({"-q", "synth", "--out", dir.File("raw"), "--drives", "2",
                             "--test-drives", "1", "--frames", "60", "--width", "310", "--height",
                             "94", "--sensors", "cam2,cam3", "--stop-interval", "3"});
  ASSERT_EQ(synth.code, 0) << synth.err;
  EXPECT_NE(synth.out.find("2011_09_26_drive_0002_sync | yes"), std::string::npos) << synth.out;
  const CliRun prepare =
      Idvo({"-q", "prepare", "--raw", dir.File("raw"), "--out", dir.File("store.h5"), "--width",
            "156", "--height", "48", "--static-truth", dir.File("raw/static_frames.txt")});
  ASSERT_EQ(prepare.code, 0) << prepare.err;
  EXPECT_NE(prepare.out.find("| 2 | 120 |"), std::string::npos)
      << prepare.out;  // 1 training drive x 2 cameras
  EXPECT_NE(prepare.out.find("precision"), std::string::npos);
  const CliRun inspect = Idvo({"inspect", dir.File("store.h5")});
  ASSERT_EQ(inspect.code, 0) << inspect.err;
  EXPECT_NE(inspect.out.find("Valid: follows schemas/snippet_store.schema.json"), std::string::npos)
      << inspect.out;
  EXPECT_NE(inspect.out.find("156x48 RGB, window 3"), std::string::npos) << inspect.out;
  const CliRun score = Idvo({"inspect", dir.File("store.h5.frames.csv"), "--static-truth",
                             dir.File("raw/static_frames.txt")});
  ASSERT_EQ(score.code, 0) << score.err;
  EXPECT_NE(score.out.find("precision"), std::string::npos);
  // Bad input: a store that is not one, a prepare into an existing store.
  const CliRun not_store = Idvo({"inspect", dir.File("raw/static_frames.txt")});
  EXPECT_EQ(not_store.code, 1);
  EXPECT_NE(not_store.err.find("is not an HDF5 file"), std::string::npos) << not_store.err;
  const CliRun again =
      Idvo({"-q", "prepare", "--raw", dir.File("raw"), "--out", dir.File("store.h5")});
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.err.find("already exists; pass --force"), std::string::npos) << again.err;
  // inspect --quick checks the layout only (no frame is decoded).
  const CliRun quick = Idvo({"inspect", "--quick", dir.File("store.h5")});
  ASSERT_EQ(quick.code, 0) << quick.err;
  EXPECT_NE(quick.out.find("(layout version 1).\n"), std::string::npos) << quick.out;
  EXPECT_NE(inspect.out.find("; every frame and depth map decodes."), std::string::npos);
  // A symbolic link loop in the dataset tree is one error line naming it, not an internal error.
  fs::create_symlink("loop", dir.File("raw/loop"));
  const CliRun loop =
      Idvo({"-q", "prepare", "--raw", dir.File("raw"), "--out", dir.File("loop.h5")});
  ExpectOneLineError(loop, dir.File("raw/loop"), "Too many levels of symbolic links");
  EXPECT_FALSE(fs::exists(dir.File("loop.h5")));
}

}  // namespace
}  // namespace idvo::cli

namespace idvo::cli {
namespace {

TEST(DepthCli, EvaluatesGeneratedTestDrivesAndRejectsAWrongCount) {
  TempDir dir;
  ASSERT_EQ(Idvo({"-q", "synth", "--out", dir.File("raw"), "--drives", "1", "--test-drives", "1",
                  "--frames", "8", "--width", "310", "--height", "94", "--sensors",
                  "cam2,velodyne,depth", "--test-frames", "4"})
                .code,
            0);
  // A constant-depth prediction for the 4 listed images (a baseline), written as .npy.
  const std::vector<float> values(4 * 32 * 104, 12.0f);
  std::string npy = "\x93NUMPY";
  npy += '\x01';
  npy += '\x00';
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (4, 32, 104), }";
  header.append((64 - (10 + header.size() + 1) % 64) % 64, ' ');
  header += '\n';
  npy += static_cast<char>(header.size());
  npy += '\x00';
  npy += header;
  npy.append(reinterpret_cast<const char*>(values.data()), values.size() * 4);
  const std::string pred = dir.Write("pred.npy", npy);
  const CliRun run = Idvo({"evaluate", "depth", "--data", dir.File("raw"), "--pred", pred, "--json",
                           dir.File("d.json")});
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("| images | abs_rel | sq_rel | rmse | rmse_log | a1 | a2 | a3 |"),
            std::string::npos);
  EXPECT_NE(run.out.find("| 4 |"), std::string::npos) << run.out;
  const auto doc = nlohmann::json::parse(testing::ReadAll(dir.File("d.json")));
  EXPECT_TRUE(JsonSchema(nlohmann::json::parse(schemas::kDepthMetrics)).Validate(doc).empty());
  // Three images listed in a list of four: one line, exit 1, no output.
  std::string content = testing::ReadAll(dir.File("raw/test_files_eigen.txt"));
  content =
      content.substr(0, content.find('\n', content.find('\n', content.find('\n') + 1) + 1) + 1);
  dir.Write("three.txt", content);
  const CliRun bad = Idvo({"evaluate", "depth", "--data", dir.File("raw"), "--files",
                           dir.File("three.txt"), "--pred", pred, "--json", dir.File("bad.json")});
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("holds 4 predictions but the file list has 3 images"), std::string::npos)
      << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir.File("bad.json")));

  // A preset equals its plain flags; the record names it.
  const CliRun preset = Idvo({"evaluate", "depth", "--data", dir.File("raw"), "--pred", pred,
                              "--preset", "eigen-garg-median-cap50", "--json", dir.File("p.json")});
  ASSERT_EQ(preset.code, 0) << preset.err;
  const CliRun plain = Idvo({"evaluate", "depth", "--data", dir.File("raw"), "--pred", pred,
                             "--max-depth", "50", "--json", dir.File("q.json")});
  ASSERT_EQ(plain.code, 0) << plain.err;
  auto p = nlohmann::json::parse(testing::ReadAll(dir.File("p.json")));
  auto q = nlohmann::json::parse(testing::ReadAll(dir.File("q.json")));
  EXPECT_EQ(p["settings"]["preset"], "eigen-garg-median-cap50");
  EXPECT_EQ(p["settings"]["max_depth_m"], 50.0);
  EXPECT_TRUE(JsonSchema(nlohmann::json::parse(schemas::kDepthMetrics)).Validate(p).empty());
  EXPECT_EQ(p["metrics"], q["metrics"]);
  EXPECT_NE(p["metrics"], doc["metrics"]);  // the 80 m cap of the default scores otherwise
  EXPECT_NE(preset.out.find("preset=eigen-garg-median-cap50"), std::string::npos);
  const CliRun mono = Idvo(
      {"evaluate", "depth", "--data", dir.File("raw"), "--pred", pred, "--preset", "monodepth2"});
  EXPECT_EQ(mono.code, 1);
  EXPECT_NE(mono.err.find("--preset monodepth2 resizes disparities"), std::string::npos)
      << mono.err;
}

}  // namespace
}  // namespace idvo::cli
