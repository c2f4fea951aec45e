#include "asset/asset_dir.h"

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "util/file_io.h"
#include "util/format.h"
#include "util/sha256.h"

namespace aplod {

namespace {

std::string procPrefix(int fd) { return "/proc/self/fd/" + std::to_string(fd) + "/"; }

}  // namespace

Result<std::shared_ptr<const AssetDir>> AssetDir::open(const std::string& folder) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    return fileError(folder, e == ENOENT    ? std::string("no such asset folder")
                             : e == ENOTDIR ? std::string("not a folder (an asset is a folder NAME.aplod)")
                                            : std::string("cannot open the asset folder: ") + std::strerror(e));
  }
  // /proc/self/fd/FD names the opened folder itself, wherever its name now points.
  struct stat by_fd {};
  struct stat by_proc {};
  const bool proc = ::fstat(fd, &by_fd) == 0 && ::stat(procPrefix(fd).c_str(), &by_proc) == 0 &&
                    by_fd.st_dev == by_proc.st_dev && by_fd.st_ino == by_proc.st_ino;
  return std::shared_ptr<const AssetDir>(new AssetDir(folder, fd, proc));
}

AssetDir::~AssetDir() {
  if (fd_ >= 0) ::close(fd_);
}

std::string AssetDir::shown(const std::string& name) const {
  return (std::filesystem::path(folder_) / validUtf8(name)).string();
}

std::string AssetDir::path(const std::string& name) const {
  return proc_ ? procPrefix(fd_) + name : (std::filesystem::path(folder_) / name).string();
}

Error AssetDir::shownError(Error error) const {
  if (!proc_) return error;
  const std::string prefix = procPrefix(fd_), folder = folder_ + (folder_.ends_with('/') ? "" : "/");
  for (size_t at = error.message.find(prefix); at != std::string::npos;
       at = error.message.find(prefix, at + folder.size()))
    error.message.replace(at, prefix.size(), folder);
  return error;
}

Result<void> AssetDir::check(const std::string& name) const {
  if (!isPlainFileName(name))
    return fileError(folder_, "names the file '" + validUtf8(name) +
                                  "', which is not a plain file name inside the asset folder; refusing to read it");
  struct stat s {};
  if (::fstatat(fd_, name.c_str(), &s, AT_SYMLINK_NOFOLLOW) != 0)
    return fileError(shown(name), errno == ENOENT ? std::string("no such file (the asset is incomplete, or was "
                                                                "replaced while it was read)")
                                                  : std::string("cannot read: ") + std::strerror(errno));
  if (S_ISLNK(s.st_mode))
    return fileError(shown(name), "is a symbolic link; an asset's files must be regular files inside its folder");
  if (!S_ISREG(s.st_mode)) return fileError(shown(name), "not a regular file");
  return {};
}

Result<int> AssetDir::openFile(const std::string& name) const {
  if (auto ok = check(name); !ok) return ok.error();
  // O_NONBLOCK: a FIFO put there after the check does not block the open.
  const int fd = ::openat(fd_, name.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return fileError(shown(name), std::string("cannot open: ") + std::strerror(errno));
  struct stat s {};
  if (::fstat(fd, &s) != 0 || !S_ISREG(s.st_mode)) {
    ::close(fd);
    return fileError(shown(name), "not a regular file");
  }
  return fd;
}

Result<std::string> AssetDir::read(const std::string& name) const {
  auto fd = openFile(name);
  if (!fd) return fd.error();
  std::string bytes;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd.value(), buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd.value());
      return fileError(shown(name), std::string("read failed: ") + std::strerror(e));
    }
    if (n == 0) break;
    bytes.append(buffer, static_cast<size_t>(n));
  }
  ::close(fd.value());
  return bytes;
}

Result<void> AssetDir::verify(const std::string& name, const std::string& content, uint64_t bytes,
                              const std::string& sha256) const {
  if (content.size() != bytes)
    return fileError(shown(name), "has " + std::to_string(content.size()) + " bytes, the manifest records " +
                                      std::to_string(bytes) +
                                      " (the asset was changed, or replaced while it was read)");
  if (sha256Hex(content) != sha256)
    return fileError(shown(name),
                     "does not match the manifest's SHA-256 of it (the asset was changed, or replaced while it "
                     "was read)");
  return {};
}

}  // namespace aplod
