#include "common/file_io.h"

#include "common/error.h"
#include "common/log.h"

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sys/stat.h>
#include <system_error>
#include <unistd.h>

namespace fs = std::filesystem;

namespace idvo {

namespace {

// The inputs noted so far: their resolved paths (ordered, so that the inputs inside a folder are
// one range) and, for the same file under another name (a hard link), their device and inode.
// Sets, not lists: prepare notes every image of a dataset, and a list's duplicate check would be
// quadratic in their number.
struct NotedInputs {
  std::set<std::string> paths;
  std::set<std::pair<dev_t, ino_t>> files;
};

std::mutex g_inputs_mutex;
NotedInputs& Noted() {
  static NotedInputs inputs;
  return inputs;
}

std::string Resolved(const std::string& path) {
  std::error_code ec;
  fs::path resolved = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) resolved = fs::absolute(path, ec).lexically_normal();
  return resolved.string();
}

int g_input_scopes = 0;  // guarded by g_inputs_mutex

}  // namespace

InputScope::InputScope() {
  const std::lock_guard<std::mutex> lock(g_inputs_mutex);
  if (g_input_scopes++ == 0) Noted() = NotedInputs();
}

InputScope::~InputScope() {
  const std::lock_guard<std::mutex> lock(g_inputs_mutex);
  if (--g_input_scopes == 0) Noted() = NotedInputs();
}

void NoteInput(const std::string& path) {
  {
    const std::lock_guard<std::mutex> lock(g_inputs_mutex);
    if (g_input_scopes == 0) return;
  }
  std::string resolved = Resolved(path);
  struct stat info {};
  const bool exists = ::stat(path.c_str(), &info) == 0;
  const std::lock_guard<std::mutex> lock(g_inputs_mutex);
  Noted().paths.insert(std::move(resolved));
  if (exists) Noted().files.emplace(info.st_dev, info.st_ino);
}

void CheckNotAnInput(const std::string& path) {
  const std::string resolved = Resolved(path);
  struct stat info {};
  const bool exists = ::stat(path.c_str(), &info) == 0;
  const std::lock_guard<std::mutex> lock(g_inputs_mutex);
  const NotedInputs& noted = Noted();
  if (noted.paths.count(resolved) != 0 ||
      (exists && noted.files.count({info.st_dev, info.st_ino}) != 0)) {
    throw InputError(path, 0,
                     "is one of this command's inputs; an output never replaces an input, "
                     "even with --force (choose another output path)");
  }
  // The first noted path after `resolved/` in order is inside the folder if any is.
  const std::string folder = resolved.back() == '/' ? resolved : resolved + "/";
  const auto inside = noted.paths.lower_bound(folder);
  if (inside != noted.paths.end() && inside->compare(0, folder.size(), folder) == 0) {
    throw InputError(path, 0,
                     "holds " + *inside +
                         ", one of this command's inputs; an output never replaces an input, "
                         "even with --force (choose another output path)");
  }
}

void CheckRegularFile(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status) || fs::is_regular_file(status)) return;
  if (fs::is_directory(status)) throw InputError(path, 0, "is a directory, expected a file");
  throw InputError(path, 0,
                   std::string("is not a regular file (") +
                       (fs::is_fifo(status)             ? "a FIFO"
                        : fs::is_character_file(status) ? "a character device"
                        : fs::is_block_file(status)     ? "a block device"
                        : fs::is_socket(status)         ? "a socket"
                                                        : "not a plain file") +
                       "), expected a file");
}

std::string ReadTextFile(const std::string& path) {
  std::error_code ec;
  CheckRegularFile(path);
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) {
    throw InputError(path, 0, std::string("cannot open (") + std::strerror(errno) + ")");
  }
  NoteInput(path);
  std::string content;
  // Straight into a string of the file's size (appending chunk by chunk would copy big files
  // many times); then whatever a growing file has beyond it.
  const auto size = fs::file_size(path, ec);
  if (!ec) content.resize(static_cast<size_t>(size));
  size_t filled = content.empty() ? 0 : std::fread(content.data(), 1, content.size(), file);
  content.resize(filled);
  char buffer[1 << 16];
  size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof(buffer), file)) > 0) content.append(buffer, n);
  const bool failed = std::ferror(file) != 0;
  std::fclose(file);
  if (failed) throw InputError(path, 0, "read error");
  return content;
}

void ReadFileLines(const std::string& path, const std::function<void(const TextLine&)>& on_line,
                   const std::function<void(std::string_view)>& on_bytes) {
  CheckRegularFile(path);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                       &std::fclose);
  if (file == nullptr) {
    throw InputError(path, 0, std::string("cannot open (") + std::strerror(errno) + ")");
  }
  NoteInput(path);
  std::vector<char> chunk(size_t{1} << 16);
  std::string pending;  // the start of a line the chunk cut
  int number = 0;
  const auto emit = [&](std::string_view text) {
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    on_line(TextLine{++number, text});
  };
  size_t n = 0;
  while ((n = std::fread(chunk.data(), 1, chunk.size(), file.get())) > 0) {
    const std::string_view data(chunk.data(), n);
    if (on_bytes) on_bytes(data);
    size_t start = 0;
    for (size_t end = data.find('\n'); end != std::string_view::npos;
         start = end + 1, end = data.find('\n', start)) {
      if (pending.empty()) {
        emit(data.substr(start, end - start));
      } else {
        pending.append(data.substr(start, end - start));
        emit(pending);
        pending.clear();
      }
    }
    pending.append(data.substr(start));
  }
  if (std::ferror(file.get()) != 0) throw InputError(path, 0, "read error");
  if (!pending.empty()) emit(pending);
}

std::string ReadTextPrefix(const std::string& path, size_t max_bytes) {
  CheckRegularFile(path);
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) {
    throw InputError(path, 0, std::string("cannot open (") + std::strerror(errno) + ")");
  }
  NoteInput(path);
  std::string content(max_bytes, '\0');
  content.resize(std::fread(content.data(), 1, max_bytes, file));
  const bool failed = std::ferror(file) != 0;
  std::fclose(file);
  if (failed) throw InputError(path, 0, "read error");
  return content;
}

void CheckOutputPath(const std::string& path, bool force) {
  std::error_code ec;
  if (fs::exists(path, ec) && !force) {
    throw InputError(path, 0, "already exists; pass --force to overwrite it");
  }
  CheckNotAnInput(path);
}

std::string PathRelativeToFile(const std::string& target, const std::string& file) {
  if (target.empty()) return "";
  const fs::path dir = fs::absolute(file.empty() ? "." : file).parent_path().lexically_normal();
  const std::string relative =
      fs::absolute(target).lexically_normal().lexically_relative(dir).string();
  return relative.empty() ? fs::absolute(target).string() : relative;
}

void CheckFileOutputPath(const std::string& path, bool force) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    throw InputError(path, 0, "is a folder; expected the name of a file to write");
  }
  CheckOutputPath(path, force);
}

namespace {

std::string HostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof(name) - 1) != 0 || name[0] == '\0') return "host";
  std::string host(name);
  for (char& c : host)
    if (c == '/' || c == '@') c = '_';
  return host;
}

// `.NAME.tmp-` : the start of every temporary sibling of a file called NAME.
std::string TemporaryPrefix(const fs::path& p) { return "." + p.filename().string() + ".tmp-"; }

}  // namespace

// `.NAME.tmp-PID-COUNTER-TICKS@HOST`
std::string TemporarySibling(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  static const std::string host = HostName();
  const fs::path p(path);
  const auto ticks = std::chrono::steady_clock::now().time_since_epoch().count();
  std::string name = TemporaryPrefix(p) + std::to_string(::getpid()) + "-" +
                     std::to_string(counter++) + "-" + std::to_string(ticks % 1000000) + "@" + host;
  return (p.parent_path() / name).string();
}

int RemoveStaleTemporaries(const std::string& path) {
  static const std::string host = HostName();
  const fs::path p(path);
  const fs::path parent = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  const std::string prefix = TemporaryPrefix(p);
  std::error_code ec;
  fs::directory_iterator it(parent, ec);
  if (ec) return 0;
  int removed = 0;
  for (const fs::directory_entry& entry : it) {
    const std::string name = entry.path().filename().string();
    const size_t at = name.rfind('@');
    if (name.compare(0, prefix.size(), prefix) != 0 || at == std::string::npos ||
        name.substr(at + 1) != host)
      continue;
    const std::string rest = name.substr(prefix.size());
    const size_t dash = rest.find('-');
    if (dash == 0 || dash == std::string::npos || rest.find_first_not_of("0123456789") != dash ||
        dash > 9)
      continue;
    const pid_t pid = static_cast<pid_t>(std::stol(rest.substr(0, dash)));
    if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;
    std::error_code remove_ec;
    fs::remove_all(entry.path(), remove_ec);
    if (remove_ec) continue;
    LogInfo("removed " + entry.path().string() + ", the unfinished output of an earlier run " +
            "(process " + std::to_string(pid) + ") that was killed");
    ++removed;
  }
  return removed;
}

namespace {

void EnsureParent(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw InputError(parent.string(), 0, "cannot create folder (" + ec.message() + ")");
}

// Writes `path`; errors name `shown`, the path the user asked for (not its temporary).
void WritePlain(const std::string& path, std::string_view content, const std::string& shown) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) {
    throw InputError(shown, 0, std::string("cannot write (") + std::strerror(errno) + ")");
  }
  const size_t written = std::fwrite(content.data(), 1, content.size(), file);
  bool ok = written == content.size() && std::fflush(file) == 0;
  int error = ok ? 0 : errno;
  if (std::fclose(file) != 0 && ok) {
    ok = false;
    error = errno;
  }
  if (!ok) {
    std::remove(path.c_str());
    throw InputError(shown, 0,
                     std::string("write failed (") + std::strerror(error != 0 ? error : EIO) + ")");
  }
}

// Flushes a finished file (or a folder's entries) to the disk, so that a crash of the machine
// after the rename cannot leave an empty or partial file under the final name.
void SyncToDisk(const std::string& path, const std::string& what_path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  const int rc = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (rc != 0 && error != EINVAL && error != EROFS) {
    throw InputError(what_path, 0,
                     std::string("cannot flush to disk (") + std::strerror(error) + ")");
  }
}

void SyncParent(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  const int fd = ::open(parent.empty() ? "." : parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);  // best effort: the rename itself is already atomic
  ::close(fd);
}

// Renames `from` to `to` only if nothing is at `to`: false when something is (another run's
// output that appeared after the start). Atomic on Linux (renameat2 RENAME_NOREPLACE); where a
// file system lacks it, a hard link gives the same guarantee for files.
bool RenameNoReplace(const std::string& from, const std::string& to, std::error_code* ec) {
#ifdef RENAME_NOREPLACE
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return true;
  if (errno == EEXIST) return false;
  if (errno != EINVAL && errno != ENOSYS) {
    *ec = std::error_code(errno, std::generic_category());
    return false;
  }
#endif
  if (fs::is_directory(from)) {
    if (fs::exists(to)) return false;
    fs::rename(from, to, *ec);
    return true;
  }
  if (::link(from.c_str(), to.c_str()) != 0) {
    if (errno == EEXIST) return false;
    *ec = std::error_code(errno, std::generic_category());
    return false;
  }
  ::unlink(from.c_str());
  return true;
}

[[noreturn]] void ThrowAppeared(const std::string& path) {
  throw InputError(path, 0,
                   "was written by another run while this one worked; this run's output was "
                   "dropped (pass --force to overwrite)");
}

}  // namespace

StagedFile::StagedFile(std::string path, Replace replace)
    : path_(std::move(path)), replace_(replace) {
  EnsureParent(path_);
  RemoveStaleTemporaries(path_);
  temporary_ = TemporarySibling(path_);
}

StagedFile::~StagedFile() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temporary_, ec);
  }
}

void StagedFile::Commit() {
  SyncToDisk(temporary_, path_);
  std::error_code ec;
  if (replace_ == Replace::kNever) {
    if (!RenameNoReplace(temporary_, path_, &ec) && !ec) ThrowAppeared(path_);
  } else {
    if (replace_ == Replace::kForced) CheckNotAnInput(path_);
    fs::rename(temporary_, path_, ec);
  }
  if (ec)
    throw InputError(path_, 0, "cannot move the finished file into place (" + ec.message() + ")");
  committed_ = true;
  SyncParent(path_);
}

void StagedFile::Write(std::string_view content) { WritePlain(temporary_, content, path_); }

namespace {

std::string ReplaceAll(std::string text, const std::string& from, const std::string& to) {
  for (size_t at = 0; (at = text.find(from, at)) != std::string::npos; at += to.size())
    text.replace(at, from.size(), to);
  return text;
}

}  // namespace

std::string StagedFile::Shown(std::string message) const {
  return ReplaceAll(std::move(message), temporary_, path_);
}

std::string StagedDirectory::Shown(std::string message) const {
  return ReplaceAll(std::move(message), staging_, path_);
}

void WriteFileAtomic(const std::string& path, std::string_view content, Replace replace) {
  StagedFile file(path, replace);
  file.Write(content);
  file.Commit();
}

void OutputSet::AddFile(const std::string& path, std::string_view content) {
  if (path.empty()) return;
  files_.push_back(std::make_unique<StagedFile>(path, ReplaceIf(force_)));
  files_.back()->Write(content);
  order_.emplace_back(false, files_.size() - 1);
}

StagedDirectory& OutputSet::AddDirectory(const std::string& path) {
  directories_.push_back(std::make_unique<StagedDirectory>(path, force_));
  order_.emplace_back(true, directories_.size() - 1);
  return *directories_.back();
}

void OutputSet::Commit() {
  for (const auto& [folder, index] : order_) {
    if (folder) {
      directories_[index]->Commit();
    } else {
      files_[index]->Commit();
    }
  }
}

StagedDirectory::StagedDirectory(std::string path, bool force)
    : path_(std::move(path)), force_(force) {
  CheckOutputPath(path_, force_);
  EnsureParent(path_);
  RemoveStaleTemporaries(path_);
  staging_ = TemporarySibling(path_);
  std::error_code ec;
  fs::create_directory(staging_, ec);
  if (ec) throw InputError(path_, 0, "cannot create folder (" + ec.message() + ")");
}

StagedDirectory::~StagedDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void StagedDirectory::Write(const std::string& name, std::string_view content) {
  const fs::path target = fs::path(staging_) / name;
  if (target.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(target.parent_path(), ec);
    if (ec)
      throw InputError(target.parent_path().string(), 0,
                       "cannot create folder (" + ec.message() + ")");
  }
  WritePlain(target.string(), content, (fs::path(path_) / name).string());
}

void StagedDirectory::Commit() {
  std::error_code ec;
  if (!force_) {
    if (!RenameNoReplace(staging_, path_, &ec) && !ec) ThrowAppeared(path_);
    if (ec) throw InputError(path_, 0, "cannot move the finished folder into place");
    committed_ = true;
    SyncParent(path_);
    return;
  }
  CheckNotAnInput(path_);
  if (fs::exists(path_, ec)) {
    // Move the old folder aside first so that a failure leaves either the old or the new one.
    const std::string old = TemporarySibling(path_);
    fs::rename(path_, old, ec);
    if (ec) throw InputError(path_, 0, "cannot replace (" + ec.message() + ")");
    fs::rename(staging_, path_, ec);
    if (ec) {
      fs::rename(old, path_, ec);
      throw InputError(path_, 0, "cannot move the finished folder into place");
    }
    fs::remove_all(old, ec);
  } else {
    fs::rename(staging_, path_, ec);
    if (ec) throw InputError(path_, 0, "cannot move the finished folder into place");
  }
  committed_ = true;
  SyncParent(path_);
}

}  // namespace idvo
