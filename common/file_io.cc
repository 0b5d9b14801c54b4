#include "common/file_io.h"

#include "common/error.h"

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <unistd.h>

namespace fs = std::filesystem;

namespace idvo {

std::string ReadTextFile(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path, 0, "is a directory, expected a file");
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) {
    throw InputError(path, 0, std::string("cannot open (") + std::strerror(errno) + ")");
  }
  std::string content;
  // Reserve the whole file first: appending chunk by chunk would copy big files many times.
  const auto size = fs::file_size(path, ec);
  if (!ec) content.reserve(static_cast<size_t>(size));
  char buffer[1 << 16];
  size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof(buffer), file)) > 0) content.append(buffer, n);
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

std::string TemporarySibling(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  const fs::path p(path);
  const auto ticks = std::chrono::steady_clock::now().time_since_epoch().count();
  std::string name = "." + p.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                     std::to_string(counter++) + "-" + std::to_string(ticks % 1000000);
  return (p.parent_path() / name).string();
}

namespace {

void EnsureParent(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw InputError(parent.string(), 0, "cannot create folder (" + ec.message() + ")");
}

void WritePlain(const std::string& path, std::string_view content) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) {
    throw InputError(path, 0, std::string("cannot write (") + std::strerror(errno) + ")");
  }
  const size_t written = std::fwrite(content.data(), 1, content.size(), file);
  const bool ok = written == content.size() && std::fflush(file) == 0;
  std::fclose(file);
  if (!ok) {
    std::remove(path.c_str());
    throw InputError(path, 0, "write failed (disk full?)");
  }
}

}  // namespace

StagedFile::StagedFile(std::string path) : path_(std::move(path)) {
  EnsureParent(path_);
  temporary_ = TemporarySibling(path_);
}

StagedFile::~StagedFile() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temporary_, ec);
  }
}

void StagedFile::Commit() {
  std::error_code ec;
  fs::rename(temporary_, path_, ec);
  if (ec)
    throw InputError(path_, 0, "cannot move the finished file into place (" + ec.message() + ")");
  committed_ = true;
}

void WriteFileAtomic(const std::string& path, std::string_view content) {
  StagedFile file(path);
  WritePlain(file.temporary(), content);
  file.Commit();
}

StagedDirectory::StagedDirectory(std::string path, bool force)
    : path_(std::move(path)), force_(force) {
  CheckOutputPath(path_, force_);
  EnsureParent(path_);
  staging_ = TemporarySibling(path_);
  std::error_code ec;
  fs::create_directory(staging_, ec);
  if (ec) throw InputError(staging_, 0, "cannot create folder (" + ec.message() + ")");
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
  WritePlain(target.string(), content);
}

void StagedDirectory::Commit() {
  std::error_code ec;
  if (fs::exists(path_, ec)) {
    if (!force_) throw InputError(path_, 0, "already exists; pass --force to overwrite it");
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
}

}  // namespace idvo
