#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace idvo {

// Reads a whole file. Throws InputError `path: cannot open (reason)` when it is missing,
// a directory or unreadable.
std::string ReadTextFile(const std::string& path);

// Throws InputError when `path` exists and `force` is false: user data is never overwritten
// without --force. Call it for every output before any work starts, so a run that would
// fail at the end fails at the start.
void CheckOutputPath(const std::string& path, bool force);
// As CheckOutputPath for an output file: a folder at `path` is refused even with --force.
void CheckFileOutputPath(const std::string& path, bool force);

// Writes `content` to `path` through a temporary file in the same directory, then renames
// it into place, so readers never see a half-written file. Creates missing parent folders.
void WriteFileAtomic(const std::string& path, std::string_view content);

// One output file that appears all at once: it is written under `temporary()`, a hidden sibling
// of `path`, and `Commit()` renames it into place. If Commit() is never reached, the
// destructor removes the temporary file, so a failed run leaves nothing behind. Creates
// missing parent folders. For writers that need a path (HDF5) or stream large data.
class StagedFile {
 public:
  explicit StagedFile(std::string path);
  ~StagedFile();
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;

  const std::string& temporary() const { return temporary_; }
  void Commit();

 private:
  std::string path_;
  std::string temporary_;
  bool committed_ = false;
};

// A directory of outputs that appears all at once: files are written into a hidden
// temporary sibling and `Commit()` renames it to `path` (replacing an old `path` only when
// `force` was given). If Commit() is never reached, the destructor removes the temporary
// folder, so an interrupted or failed run leaves nothing that looks complete.
class StagedDirectory {
 public:
  StagedDirectory(std::string path, bool force);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  // Writes one file into the staged directory; `name` may contain folders ("a/b.txt").
  void Write(const std::string& name, std::string_view content);
  void Commit();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string staging_;
  bool force_ = false;
  bool committed_ = false;
};

// `target` as recorded in a file written at `file` (empty: the current folder): relative to
// that file's folder, so the two can be moved together. Empty when `target` is.
std::string PathRelativeToFile(const std::string& target, const std::string& file);

// A unique temporary path next to `path` (same file system, so rename is atomic).
std::string TemporarySibling(const std::string& path);

}  // namespace idvo
