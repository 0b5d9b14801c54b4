#include "common/file_io.h"

#include "common/error.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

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

// A FIFO would block the reader forever and /dev/zero would be read until memory runs out:
// both are refused by name before anything is read.
TEST(ReadTextFile, RefusesFifosAndDevices) {
  testing::TempDir dir;
  const std::string fifo = dir.File("pred.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  testing::ExpectInputError([&] { ReadTextFile(fifo); }, fifo + ":",
                            "is not a regular file (a FIFO)");
  testing::ExpectInputError([&] { ReadTextFile("/dev/zero"); },
                            "/dev/zero:", "is not a regular file (a character device)");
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
  WriteFileAtomic(path, "data", Replace::kNever);
  EXPECT_EQ(ReadTextFile(path), "data");
  WriteFileAtomic(path, "new", Replace::kForced);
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
    StagedFile staged(path, Replace::kNever);
    WriteFileAtomic(staged.temporary(), "x", Replace::kNever);
    EXPECT_FALSE(fs::exists(path));
    staged.Commit();
  }
  EXPECT_EQ(ReadTextFile(path), "x");
  try {
    StagedFile staged(dir.File("sub/other.h5"), Replace::kNever);
    WriteFileAtomic(staged.temporary(), "y", Replace::kNever);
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

// Another run wrote the output after this one checked it at the start: without --force this
// run's result is refused at commit time, and the other's file is left as it was.
TEST(StagedFile, RefusesAFileThatAppearedWhileItWorked) {
  testing::TempDir dir;
  const std::string path = dir.File("out.json");
  CheckOutputPath(path, false);
  StagedFile staged(path, Replace::kNever);
  WriteFileAtomic(staged.temporary(), "mine", Replace::kNever);
  dir.Write("out.json", "theirs");
  testing::ExpectInputError([&] { staged.Commit(); }, path, "was written by another run");
  EXPECT_EQ(ReadTextFile(path), "theirs");
}

TEST(StagedDirectory, RefusesAFolderThatAppearedWhileItWorked) {
  testing::TempDir dir;
  const std::string path = dir.File("csv");
  StagedDirectory staged(path, false);
  staged.Write("a.csv", "mine");
  dir.Write("csv/b.csv", "theirs");
  testing::ExpectInputError([&] { staged.Commit(); }, path, "was written by another run");
  EXPECT_FALSE(fs::exists(path + "/a.csv"));
  EXPECT_EQ(ReadTextFile(path + "/b.csv"), "theirs");
}

TEST(InputScope, AnOutputNeverReplacesAnInputEvenWithForce) {
  testing::TempDir dir;
  const std::string gt = dir.Write("gt.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n");
  const InputScope scope;
  ReadTextFile(gt);
  testing::ExpectInputError([&] { CheckOutputPath(gt, true); }, gt,
                            "is one of this command's inputs");
  testing::ExpectInputError([&] { WriteFileAtomic(gt, "x", Replace::kForced); }, gt,
                            "is one of this command's inputs");
  // The same file through another name: a symbolic link, a hard link, a path with "..".
  fs::create_symlink(gt, dir.File("link.txt"));
  fs::create_hard_link(gt, dir.File("hard.txt"));
  fs::create_directory(dir.File("sub"));
  for (const std::string& alias :
       {dir.File("link.txt"), dir.File("hard.txt"), dir.File("sub/../gt.txt")}) {
    testing::ExpectInputError([&] { WriteFileAtomic(alias, "x", Replace::kForced); }, alias,
                              "is one of this command's inputs");
  }
  // A folder that holds an input is not replaced either.
  testing::ExpectInputError([&] { StagedDirectory(dir.path(), true); }, dir.path(),
                            "one of this command's inputs");
  EXPECT_EQ(ReadTextFile(gt), "1 0 0 0 0 1 0 0 0 0 1 0\n");
  // Any other file may be replaced with --force, and the command's own state always.
  const std::string other = dir.Write("other.txt", "old");
  WriteFileAtomic(other, "new", Replace::kForced);
  EXPECT_EQ(ReadTextFile(dir.File("other.txt")), "new");
  WriteFileAtomic(gt, "state", Replace::kOwnState);
  EXPECT_EQ(ReadTextFile(gt), "state");
}

TEST(InputScope, OutsideAScopeNothingIsNoted) {
  testing::TempDir dir;
  const std::string path = dir.Write("a.txt", "old");
  ReadTextFile(path);
  WriteFileAtomic(path, "new", Replace::kForced);
  EXPECT_EQ(ReadTextFile(path), "new");
  {
    const InputScope scope;
    ReadTextFile(path);
  }
  const InputScope next;  // a new command starts with no inputs
  EXPECT_NO_THROW(CheckOutputPath(path, true));
}

// The temporary file of a killed run (its process no longer exists) is removed by the next
// writer of the same path; a running process's, another host's and other names are kept.
TEST(RemoveStaleTemporaries, RemovesOnlyThoseOfDeadProcessesOfThisHost) {
  testing::TempDir dir;
  const std::string path = dir.File("store.h5");
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  const std::string mine = TemporarySibling(path);
  const std::string host = mine.substr(mine.rfind('@'));
  const std::string dead = dir.Write(".store.h5.tmp-" + std::to_string(child) + "-0-1" + host, "x");
  fs::create_directory(dir.File(".store.h5.tmp-" + std::to_string(child) + "-1-1" + host));
  const std::string alive =
      dir.Write(".store.h5.tmp-" + std::to_string(::getppid()) + "-0-1" + host, "x");
  const std::string elsewhere =
      dir.Write(".store.h5.tmp-" + std::to_string(child) + "-0-1@far", "x");
  const std::string other =
      dir.Write(".other.h5.tmp-" + std::to_string(child) + "-0-1" + host, "x");
  EXPECT_EQ(RemoveStaleTemporaries(path), 2);
  EXPECT_FALSE(fs::exists(dead));
  for (const std::string& kept : {alive, elsewhere, other}) EXPECT_TRUE(fs::exists(kept)) << kept;
  // A staged writer does it on its own.
  const std::string again =
      dir.Write(".store.h5.tmp-" + std::to_string(child) + "-2-1" + host, "x");
  StagedFile staged(path, Replace::kNever);
  EXPECT_FALSE(fs::exists(again));
}

}  // namespace
}  // namespace idvo
