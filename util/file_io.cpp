#include "util/file_io.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <set>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

#include "util/temporaries.h"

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

bool isPlainFileName(const std::string& name) {
  return !name.empty() && name != "." && name != ".." && name.find('/') == std::string::npos &&
         name.find('\0') == std::string::npos;
}

Result<void> checkReplaceable(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(path, ec);
  if (ec || status.type() == fs::file_type::not_found) return {};
  switch (status.type()) {
    case fs::file_type::regular:
      return {};
    case fs::file_type::directory:
      return fileError(path, "is a directory; refusing to replace it with a file");
    case fs::file_type::symlink:
      return fileError(path, "is a symbolic link; refusing to replace it (write to its target's path instead)");
    case fs::file_type::character:
    case fs::file_type::block:
      return fileError(path, "is a device; refusing to replace it with a file");
    case fs::file_type::fifo:
      return fileError(path, "is a FIFO; refusing to replace it with a file");
    case fs::file_type::socket:
      return fileError(path, "is a socket; refusing to replace it with a file");
    default:
      return fileError(path, "is not a regular file; refusing to replace it");
  }
}

namespace {

std::atomic<unsigned> temp_counter{0};

// fsync before rename, so that after a crash the name points at complete data. The
// destination is checked again here: it may have become something else while we wrote.
Result<void> syncAndRename(const std::string& temp, const std::string& path) {
  if (auto ok = checkReplaceable(path); !ok) return ok;
  const int fd = ::open(temp.c_str(), O_RDONLY);
  if (fd >= 0) {
    const bool synced = ::fsync(fd) == 0;
    const int e = errno;
    ::close(fd);
    if (!synced) return fileError(path, std::string("cannot write it to disk: ") + std::strerror(e));
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0)
    return fileError(path, std::string("cannot rename into place: ") + std::strerror(errno));
  return {};
}

}  // namespace

std::string temporaryPath(const std::string& path) {
  const fs::path target(path);
  // A killed run's temporaries in the same folder go first: once a folder per process (a
  // sweep writes hundreds of files into one).
  {
    static std::mutex mutex;
    static std::set<std::string> scanned;
    std::lock_guard<std::mutex> lock(mutex);
    if (scanned.insert(target.parent_path().string()).second)
      removeStaleTemporaries(target.parent_path().string(), ".tmp-");
  }
  const std::string name = ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(temp_counter++) + "-" +
                           temporaryStem(target.filename().string());
  const std::string temp = (target.parent_path() / name).string();
  registerTemporary(temp);
  return temp;
}

Result<void> writeThroughTemporary(const std::string& path,
                                   const std::function<Result<void>(const std::string& temp)>& write) {
  if (auto ok = checkReplaceable(path); !ok) return ok;
  const std::string temp = temporaryPath(path);
  Result<void> done = write(temp);
  if (done) done = syncAndRename(temp, path);
  if (!done) {
    std::error_code ec;
    fs::remove(temp, ec);
  }
  unregisterTemporary(temp);
  return done;
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), temp_path_(temporaryPath(path_)) {
  out_.open(temp_path_, std::ios::binary | std::ios::trunc);
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    if (out_.is_open()) out_.close();
    std::error_code ec;
    fs::remove(temp_path_, ec);
  }
  unregisterTemporary(temp_path_);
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

Result<void> writeFileAtomic(const std::string& path, std::string_view bytes) {
  if (auto ok = checkReplaceable(path); !ok) return ok;
  AtomicFile file(path);
  if (!file.isOpen()) return fileError(path, "cannot create the file");
  file.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return file.commit();
}

}  // namespace aplod
