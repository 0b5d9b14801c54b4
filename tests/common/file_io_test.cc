#include "common/file_io.h"

#include "common/error.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace fs = std::filesystem;

namespace idvo {
namespace {

TEST(ReadTextFile, ReadsContent) {
  testing::TempDir dir;
  const std::string path = dir.Write("a.txt", "hello\nworld\n");
  EXPECT_EQ(ReadTextFile(path), "hello\nworld\n");
}

TEST(ReadTextFile, MissingFileNamesThePath) {
  testing::TempDir dir;
  try {
    ReadTextFile(dir.File("missing.txt"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.txt: cannot open"), std::string::npos)
        << e.what();
  }
}

TEST(ReadTextFile, RejectsDirectory) {
  testing::TempDir dir;
  EXPECT_THROW(ReadTextFile(dir.path()), InputError);
}

TEST(CheckOutputPath, RefusesExistingWithoutForce) {
  testing::TempDir dir;
  const std::string path = dir.Write("out.json", "{}");
  EXPECT_THROW(CheckOutputPath(path, false), InputError);
  EXPECT_NO_THROW(CheckOutputPath(path, true));
  EXPECT_NO_THROW(CheckOutputPath(dir.File("new.json"), false));
}

TEST(CheckFileOutputPath, RefusesAFolderEvenWithForce) {
  testing::TempDir dir;
  EXPECT_THROW(CheckFileOutputPath(dir.path(), true), InputError);
  EXPECT_NO_THROW(CheckFileOutputPath(dir.File("page.html"), false));
}

TEST(PathRelativeToFile, IsRelativeToTheFilesFolder) {
  EXPECT_EQ(PathRelativeToFile("out/csv", "out/m.json"), "csv");
  EXPECT_EQ(PathRelativeToFile("a/csv", "b/m.json"), "../a/csv");
  EXPECT_EQ(PathRelativeToFile("csv", ""), "csv");
  EXPECT_EQ(PathRelativeToFile("", "m.json"), "");
}

TEST(WriteFileAtomic, WritesAndLeavesNoTemporary) {
  testing::TempDir dir;
  const std::string path = dir.File("sub/out.txt");
  WriteFileAtomic(path, "data");
  EXPECT_EQ(ReadTextFile(path), "data");
  WriteFileAtomic(path, "new");
  EXPECT_EQ(ReadTextFile(path), "new");
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir.File("sub"))) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1u);
}

TEST(StagedFile, AppearsOnlyOnCommitAndAnAbandonedOneLeavesNothing) {
  testing::TempDir dir;
  const std::string path = dir.File("sub/store.h5");
  {
    StagedFile staged(path);
    WriteFileAtomic(staged.temporary(), "x");
    EXPECT_FALSE(fs::exists(path));
    staged.Commit();
  }
  EXPECT_EQ(ReadTextFile(path), "x");
  try {
    StagedFile staged(dir.File("sub/other.h5"));
    WriteFileAtomic(staged.temporary(), "y");
    throw InputError("a writer failed");
  } catch (const InputError&) {
  }
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir.File("sub"))) {
    EXPECT_EQ(entry.path().filename(), "store.h5");
    ++files;
  }
  EXPECT_EQ(files, 1u);
}

TEST(StagedDirectory, AppearsOnlyOnCommit) {
  testing::TempDir dir;
  const std::string path = dir.File("csv");
  {
    StagedDirectory staged(path, false);
    staged.Write("a.csv", "1\n");
    EXPECT_FALSE(fs::exists(path));
    staged.Commit();
  }
  EXPECT_EQ(ReadTextFile(path + "/a.csv"), "1\n");
}

TEST(StagedDirectory, AbandonedStagingLeavesNothing) {
  testing::TempDir dir;
  {
    StagedDirectory staged(dir.File("csv"), false);
    staged.Write("a.csv", "1\n");
  }
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(StagedDirectory, ReplacesOnlyWithForce) {
  testing::TempDir dir;
  const std::string path = dir.File("csv");
  dir.Write("csv/old.csv", "old");
  EXPECT_THROW(StagedDirectory(path, false), InputError);
  StagedDirectory staged(path, true);
  staged.Write("new.csv", "new");
  staged.Commit();
  EXPECT_FALSE(fs::exists(path + "/old.csv"));
  EXPECT_EQ(ReadTextFile(path + "/new.csv"), "new");
}

}  // namespace
}  // namespace idvo
