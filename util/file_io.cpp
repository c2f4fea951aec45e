#include "util/file_io.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

namespace aplod {

namespace fs = std::filesystem;

Result<size_t> regularFileSize(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) return fileError(path, "no such file");
  if (fs::is_directory(status)) return fileError(path, "is a directory, not a file");
  if (!fs::is_regular_file(status)) return fileError(path, "not a regular file");
  const auto size = fs::file_size(path, ec);
  if (ec) return fileError(path, "cannot read its size: " + ec.message());
  return static_cast<size_t>(size);
}

Result<std::string> readFileBytes(const std::string& path) {
  auto size = regularFileSize(path);
  if (!size) return size.error();
  if (size.value() == 0) return fileError(path, "empty file (0 bytes)");
  std::ifstream in(path, std::ios::binary);
  if (!in) return fileError(path, std::string("cannot open: ") + std::strerror(errno));
  std::string bytes(size.value(), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (static_cast<size_t>(in.gcount()) != bytes.size()) return fileError(path, "read failed");
  return bytes;
}

namespace {

std::atomic<unsigned> temp_counter{0};

// fsync before rename, so that after a crash the name points at complete data.
Result<void> syncAndRename(const std::string& temp, const std::string& path) {
  const int fd = ::open(temp.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0)
    return fileError(path, std::string("cannot rename into place: ") + std::strerror(errno));
  return {};
}

}  // namespace

std::string temporaryPath(const std::string& path) {
  const fs::path target(path);
  const std::string name =
      ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(temp_counter++) + "-" + target.filename().string();
  return (target.parent_path() / name).string();
}

Result<void> writeThroughTemporary(const std::string& path,
                                   const std::function<Result<void>(const std::string& temp)>& write) {
  const std::string temp = temporaryPath(path);
  Result<void> done = write(temp);
  if (done) done = syncAndRename(temp, path);
  if (!done) {
    std::error_code ec;
    fs::remove(temp, ec);
  }
  return done;
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), temp_path_(temporaryPath(path_)) {
  out_.open(temp_path_, std::ios::binary | std::ios::trunc);
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  if (out_.is_open()) out_.close();
  std::error_code ec;
  fs::remove(temp_path_, ec);
}

Result<void> AtomicFile::commit() {
  if (!out_.is_open()) return fileError(path_, "cannot create the file");
  out_.flush();
  const bool written = static_cast<bool>(out_);
  out_.close();
  if (!written) return fileError(path_, "write failed (disk full?)");
  if (auto renamed = syncAndRename(temp_path_, path_); !renamed) return renamed;
  committed_ = true;
  return {};
}

Result<void> writeFileAtomic(const std::string& path, const std::string& bytes) {
  AtomicFile file(path);
  if (!file.isOpen()) return fileError(path, "cannot create the file");
  file.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return file.commit();
}

}  // namespace aplod
