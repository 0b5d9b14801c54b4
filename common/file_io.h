#pragma once

#include "common/text_parse.h"

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace idvo {

// Reads a whole file. Throws InputError `path: cannot open (reason)` when it is missing,
// a directory, not a regular file (CheckRegularFile) or unreadable.
std::string ReadTextFile(const std::string& path);
// Calls `on_line` for every line of the file at `path` as LineReader numbers and cuts them,
// reading 64 KiB at a time so that the file is never held whole (its pages would be faulted in
// only to be parsed once), and `on_bytes` with every byte read, in order. ReadTextFile's
// checks and errors.
void ReadFileLines(const std::string& path, const std::function<void(const TextLine&)>& on_line,
                   const std::function<void(std::string_view)>& on_bytes = {});

// The first `max_bytes` bytes of a file (all of it when shorter), with ReadTextFile's checks.
std::string ReadTextPrefix(const std::string& path, size_t max_bytes);
// Throws InputError when something exists at `path` that is not a regular file: a folder, a
// FIFO (reading it would wait forever), a device such as /dev/zero (endless). A missing path
// is left to the caller's "cannot open".
void CheckRegularFile(const std::string& path);

// Records that the running command reads `path` as an input. No output may then replace it, or
// a folder that holds it, even with --force (CheckNotAnInput). The readers of every format call
// it (ReadTextFile, the HDF5, .npy and checkpoint readers), so commands need not list their
// inputs. Inputs are noted only while an InputScope is open (the CLI opens one per command);
// a library caller outside any scope is not restricted.
void NoteInput(const std::string& path);

// One command's inputs: the outermost scope starts with none and forgets them when it closes.
class InputScope {
 public:
  InputScope();
  ~InputScope();
  InputScope(const InputScope&) = delete;
  InputScope& operator=(const InputScope&) = delete;
};
// Throws InputError when `path` is an input noted so far (the same file, through any link) or
// a folder that holds one.
void CheckNotAnInput(const std::string& path);

// Throws InputError when `path` exists and `force` is false: user data is never overwritten
// without --force; nor may it be an input read so far. Call it for every output before any
// work starts, so a run that would fail at the end fails at the start. The staged writers
// below check again when they commit: another run may have written `path` in between.
void CheckOutputPath(const std::string& path, bool force);
// As CheckOutputPath for an output file: a folder at `path` is refused even with --force.
void CheckFileOutputPath(const std::string& path, bool force);

// What a staged output may do, when it commits, to a file or folder already at its path.
enum class Replace {
  kNever,     // refuse: without --force (another run may have written it since the start)
  kForced,    // replace it (the user passed --force), unless it is one of the inputs
  kOwnState,  // replace it: the command's own state (a run folder's checkpoints and logs)
};
inline Replace ReplaceIf(bool force) { return force ? Replace::kForced : Replace::kNever; }

// Writes `content` to `path` through a temporary file in the same directory, then renames
// it into place, so readers never see a half-written file. Creates missing parent folders.
void WriteFileAtomic(const std::string& path, std::string_view content, Replace replace);

// One output file that appears all at once: it is written under `temporary()`, a hidden sibling
// of `path`, and `Commit()` flushes it to the disk and renames it into place, as `replace`
// allows. If Commit() is never reached, the destructor removes the temporary file, so a failed
// run leaves nothing behind; the temporary of a killed run is removed by the next writer of the
// same path (the name records the process). Creates missing parent folders. For writers that
// need a path (HDF5) or stream large data.
class StagedFile {
 public:
  StagedFile(std::string path, Replace replace);
  ~StagedFile();
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;

  const std::string& temporary() const { return temporary_; }
  // Writes `content` to the temporary file (errors name `path`).
  void Write(std::string_view content);
  // `message` with the temporary's name replaced by the output's: for errors of other writers
  // (HDF5, LibTorch), which name the file they were given.
  std::string Shown(std::string message) const;
  void Commit();

 private:
  std::string path_;
  std::string temporary_;
  Replace replace_ = Replace::kNever;
  bool committed_ = false;
};

// A directory of outputs that appears all at once: files are written into a hidden
// temporary sibling and `Commit()` renames it to `path` (replacing an old `path` only when
// `force` was given, and never one that holds an input). If Commit() is never reached, the
// destructor removes the temporary folder, so an interrupted or failed run leaves nothing that
// looks complete; a killed run's is removed by the next writer of the same path.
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
  // The hidden folder the files are written into until Commit(), for writers that need paths.
  const std::string& staging() const { return staging_; }
  // `message` with the staging folder's name replaced by the output's (as StagedFile::Shown).
  std::string Shown(std::string message) const;

 private:
  std::string path_;
  std::string staging_;
  bool force_ = false;
  bool committed_ = false;
};

// The outputs of one command, which appear together: each is written to its temporary when it
// is added, and Commit() moves them all into place in the order added. A failure while writing
// any of them (a full disk) leaves none of them. Empty paths are skipped.
class OutputSet {
 public:
  explicit OutputSet(bool force) : force_(force) {}
  void AddFile(const std::string& path, std::string_view content);
  // A folder to fill with Write() before Commit().
  StagedDirectory& AddDirectory(const std::string& path);
  void Commit();

 private:
  bool force_ = false;
  std::vector<std::unique_ptr<StagedFile>> files_;
  std::vector<std::unique_ptr<StagedDirectory>> directories_;
  std::vector<std::pair<bool, size_t>> order_;  // (is a folder, index)
};

// `target` as recorded in a file written at `file` (empty: the current folder): relative to
// that file's folder, so the two can be moved together. Empty when `target` is.
std::string PathRelativeToFile(const std::string& target, const std::string& file);

// A unique temporary path next to `path` (same file system, so rename is atomic): hidden, named
// after `path`, this process and this host.
std::string TemporarySibling(const std::string& path);
// Removes the temporary siblings of `path` (TemporarySibling) left by processes of this host
// that no longer run (a killed or crashed run), saying so; returns how many.
int RemoveStaleTemporaries(const std::string& path);

}  // namespace idvo
