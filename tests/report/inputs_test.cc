// What the report reads, and the one-line messages for inputs it cannot use.
#include "report/inputs.h"

#include "evaluate/pose_report.h"
#include "report/report.h"
#include "tests/report/report_fixtures.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <sstream>

namespace fs = std::filesystem;

namespace idvo::report {
namespace {

using testing::ExpectInputError;
using testing::TempDir;

TEST(CsvTable, ReadsColumnsAndEmptyFieldsAsNaN) {
  const CsvTable t = CsvTable::Parse("a,b,name\n1,,x\n2.5,3,y\n", "t.csv");
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.Numbers("a"), (std::vector<double>{1, 2.5}));
  EXPECT_TRUE(std::isnan(t.Numbers("b")[0]));
  EXPECT_EQ(t.Strings("name"), (std::vector<std::string>{"x", "y"}));
}

TEST(CsvTable, NamesTheFileAndLineOfBadRows) {
  ExpectInputError([] { CsvTable::Parse("a,b\n1,2\n3\n", "t.csv"); },
                   "t.csv:3:", "has 1 fields but the header names 2 columns");
  ExpectInputError([] { CsvTable::Parse("a,b\n1,2\nx,2\n", "t.csv").Numbers("a"); },
                   "t.csv:3:", "column a: expected a number");
  ExpectInputError([] { CsvTable::Parse("a,b\n", "t.csv").Numbers("c"); },
                   "t.csv:1:", "has no column \"c\"");
  ExpectInputError([] { CsvTable::Parse("", "t.csv"); }, "t.csv:", "is empty");
}

class PoseInputFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    gt_ = testing::CarTrajectory(300, 7);
    json_ = testing::WritePoseEvaluation(dir_, "a", gt_, gt_, "05");
    original_ = Doc();
  }
  nlohmann::json Doc() const { return nlohmann::json::parse(testing::ReadAll(json_)); }
  void Rewrite(const nlohmann::json& doc) const { dir_.Write("a.json", doc.dump(2)); }

  TempDir dir_;
  std::vector<Pose> gt_;
  std::string json_;
  nlohmann::json original_;
};

TEST_F(PoseInputFiles, LoadsTheJsonAndEveryCsvItNames) {
  const PoseInput in = LoadPoseInput("ORB=" + json_);
  EXPECT_EQ(in.name, "ORB");
  EXPECT_EQ(in.csv.size(), 4u);
  EXPECT_EQ(in.csv.at("05_frames.csv").rows(), 300u);
  EXPECT_EQ(LoadPoseInput(json_).name, "a");  // the file stem by default
  // The pair can move: the CSV folder is recorded relative to the JSON.
  fs::create_directories(dir_.File("moved"));
  fs::rename(json_, dir_.File("moved/a.json"));
  fs::rename(dir_.File("a_csv"), dir_.File("moved/a_csv"));
  EXPECT_EQ(LoadPoseInput(dir_.File("moved/a.json")).csv.size(), 4u);
}

TEST_F(PoseInputFiles, MissingOrBrokenFilesAreNamed) {
  ExpectInputError([&] { LoadPoseInput(dir_.File("none.json")); }, dir_.File("none.json") + ":",
                   "cannot open");
  dir_.Write("broken.json", "{\n  \"schema\": \n");
  ExpectInputError([&] { LoadPoseInput(dir_.File("broken.json")); }, dir_.File("broken.json") + ":",
                   "is not valid JSON");
  fs::remove(dir_.File("a_csv/05_frames.csv"));
  ExpectInputError([&] { LoadPoseInput(json_); }, dir_.File("a_csv/05_frames.csv") + ":",
                   "is missing (" + json_ + " names it for sequence 05)");
  fs::remove_all(dir_.File("a_csv"));
  ExpectInputError([&] { LoadPoseInput(json_); }, json_ + ":", "but it is not there");
}

TEST_F(PoseInputFiles, OlderSchemasAndOtherDocumentsAreRefused) {
  nlohmann::json doc = Doc();
  doc["schema_version"] = 1;
  Rewrite(doc);
  ExpectInputError([&] { LoadPoseInput(json_); }, json_ + ":",
                   "was written by an older idvo (schema_version 1; this idvo reads " +
                       std::to_string(evaluate::kPoseMetricsSchemaVersion) +
                       "): run idvo "
                       "evaluate pose again");
  doc = original_;
  doc["schema"] = "idvo.depth_metrics";
  Rewrite(doc);
  ExpectInputError([&] { LoadPoseInput(json_); }, json_ + ":", "pass it with --depth");
  doc = original_;
  doc["schema_version"] = "2";
  Rewrite(doc);
  ExpectInputError([&] { LoadPoseInput(json_); }, json_ + ":", "has no integer \"schema_version\"");
  ExpectInputError([&] { LoadDepthInput(dir_.File("a_csv/05_frames.csv")); },
                   dir_.File("a_csv/05_frames.csv") + ":", "is not valid JSON");
}

TEST_F(PoseInputFiles, ASchemaViolationIsNamed) {
  nlohmann::json doc = Doc();
  doc["sequences"][0]["ape"]["translation_m"]["rmse"] = "large";
  Rewrite(doc);
  ExpectInputError([&] { LoadPoseInput(json_); }, json_ + ":",
                   "does not follow its schema: /sequences/0/ape/translation_m/rmse");
}

TEST_F(PoseInputFiles, NoCsvFolderOrCsvFromAnotherEvaluation) {
  nlohmann::json doc = original_;
  doc.erase("csv_dir");
  Rewrite(doc);
  ExpectInputError([&] { LoadPoseInput(json_); }, json_ + ":",
                   "run idvo evaluate pose with --csv-dir");
  Rewrite(original_);
  // Frames of a shorter evaluation in the folder.
  const std::string other = testing::WritePoseEvaluation(dir_, "b", testing::CarTrajectory(200, 7),
                                                         testing::CarTrajectory(200, 7), "05");
  fs::copy_file(dir_.File("b_csv/05_frames.csv"), dir_.File("a_csv/05_frames.csv"),
                fs::copy_options::overwrite_existing);
  ExpectInputError([&] { LoadPoseInput(json_); }, dir_.File("a_csv/05_frames.csv") + ":",
                   "has 200 rows but " + json_ +
                       " counts 300 pairs of sequence 05: the CSV files are from another "
                       "evaluation");
  // A CSV of an older layout (no positions).
  dir_.Write("a_csv/05_frames.csv", "frame,time_s\n0,0\n");
  ExpectInputError([&] { LoadPoseInput(json_); },
                   dir_.File("a_csv/05_frames.csv") + ":1:", "has no column");
}

TEST_F(PoseInputFiles, MethodsOnDifferentGroundTruthOrWithOneNameAreRefused) {
  const std::string other = testing::WritePoseEvaluation(dir_, "b", testing::CarTrajectory(250, 7),
                                                         testing::CarTrajectory(250, 7), "05");
  const std::vector<PoseInput> inputs = {LoadPoseInput(json_), LoadPoseInput(other)};
  ExpectInputError([&] { CheckConsistent(inputs, {}, {}); }, other + ":",
                   "disagree on the ground truth of sequence 05 (250 vs 300 poses)");
  // The same number of poses, another trajectory: the files' fingerprints differ.
  auto other_gt = testing::CarTrajectory(300, 8);
  const std::string third = testing::WritePoseEvaluation(dir_, "c", other_gt, other_gt, "05");
  const std::vector<PoseInput> same_count = {LoadPoseInput(json_), LoadPoseInput(third)};
  ExpectInputError([&] { CheckConsistent(same_count, {}, {}); }, third + ":",
                   "disagree on the ground truth of sequence 05 (the files");
  // The same file evaluated twice is consistent.
  const std::string again = testing::WritePoseEvaluation(dir_, "d", gt_, gt_, "05");
  EXPECT_NO_THROW(CheckConsistent({LoadPoseInput(json_), LoadPoseInput(again)}, {}, {}));
  const std::vector<PoseInput> same = {LoadPoseInput("x=" + json_), LoadPoseInput("x=" + json_)};
  ExpectInputError([&] { CheckConsistent(same, {}, {}); }, "two --pose inputs are named \"x\"",
                   "NAME=PATH");
}

TEST_F(PoseInputFiles, AFailedReportWritesNothing) {
  ReportOptions o;
  o.pose = {json_, dir_.File("none.json")};
  o.output = dir_.File("out/report.html");
  o.png_dir = dir_.File("out/png");
  std::ostringstream out;
  ExpectInputError([&] { RunReport(o, out); }, dir_.File("none.json") + ":", "cannot open");
  EXPECT_FALSE(fs::exists(dir_.File("out/report.html")));
  EXPECT_FALSE(fs::exists(dir_.File("out/png")));
  // An existing page is kept without --force.
  o.pose = {json_};
  dir_.Write("out/report.html", "mine");
  ExpectInputError([&] { RunReport(o, out); }, dir_.File("out/report.html"), "--force");
  EXPECT_EQ(testing::ReadAll(dir_.File("out/report.html")), "mine");
  o.force = true;
  EXPECT_EQ(RunReport(o, out), 0);
  EXPECT_NE(testing::ReadAll(dir_.File("out/report.html")).find("<!DOCTYPE html>"),
            std::string::npos);
  EXPECT_TRUE(fs::is_regular_file(dir_.File("out/png/trajectory_05.png")));
}

TEST_F(PoseInputFiles, ThePngFolderNeverSwallowsThePageOrAForeignFolder) {
  ReportOptions o;
  o.pose = {json_};
  o.output = dir_.File("png/report.html");
  o.png_dir = dir_.File("png");
  std::ostringstream out;
  ExpectInputError([&] { RunReport(o, out); }, o.output + ":", "is inside --png-dir");
  // A folder that idvo report did not write is not replaced, even with --force.
  o.output = dir_.File("report.html");
  o.png_dir = dir_.File("a_csv");
  o.force = true;
  ExpectInputError([&] { RunReport(o, out); }, dir_.File("a_csv") + ":",
                   "was not written by idvo report");
  EXPECT_TRUE(fs::exists(dir_.File("a_csv/05_frames.csv")));
  // Its own folder is replaced with --force.
  o.png_dir = dir_.File("png");
  ASSERT_EQ(RunReport(o, out), 0);
  ASSERT_EQ(RunReport(o, out), 0);
  EXPECT_TRUE(fs::exists(dir_.File("png/trajectory_05.png")));
  EXPECT_TRUE(fs::exists(dir_.File("report.html")));
  // A folder where the page should go is refused before any work.
  fs::create_directories(dir_.File("folder.html"));
  o.output = dir_.File("folder.html");
  ExpectInputError([&] { RunReport(o, out); }, o.output + ":", "is a folder");
}

TEST(SplitNamedPath, ANameHasNoSlash) {
  EXPECT_EQ(SplitNamedPath("ORB=a/b.json"),
            std::make_pair(std::string("ORB"), std::string("a/b.json")));
  EXPECT_EQ(SplitNamedPath("/data/a=b/m.json"),
            std::make_pair(std::string("m"), std::string("/data/a=b/m.json")));
  EXPECT_EQ(SplitNamedPath("runs/x/"), std::make_pair(std::string("x"), std::string("runs/x/")));
}

TEST(RunInputs, NeedTheTrainingLog) {
  TempDir dir;
  fs::create_directories(dir.File("run"));
  ExpectInputError([&] { LoadRunInput(dir.File("run")); }, dir.File("run/log.csv") + ":",
                   "--run expects the folder of idvo train --out");
  dir.Write("run/log.csv", "step,loss\n1,2\n");
  ExpectInputError([&] { LoadRunInput(dir.File("run")); },
                   dir.File("run/log.csv") + ":1:", "has no column \"iteration\"");
}

}  // namespace
}  // namespace idvo::report
