// An asset folder opened once: every file of the asset is read relative to that open folder
// (openat), never by its path again, so a reader sees one folder from the manifest to the
// last map even while a rebuild exchanges the asset under its name (asset_folder.h's
// transaction): the old folder whole, the new one whole, or, where the old one is gone
// before the last read, an error. Names are plain file names inside the folder: no folder
// part, no "..", no symbolic link followed. Where the manifest records a file's size and
// SHA-256 (assets from this version on), the file is checked against them, so a torn or
// tampered asset is an error naming the file.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "util/result.h"

namespace aplod {

class AssetDir {
 public:
  static Result<std::shared_ptr<const AssetDir>> open(const std::string& folder);
  ~AssetDir();
  AssetDir(const AssetDir&) = delete;
  AssetDir& operator=(const AssetDir&) = delete;

  const std::string& folder() const { return folder_; }
  // "FOLDER/NAME": how messages name the file.
  std::string shown(const std::string& name) const;
  // A path that opens NAME inside the opened folder, for readers that take paths
  // (OpenImageIO): /proc/self/fd/FD/NAME where /proc is there, else FOLDER/NAME.
  std::string path(const std::string& name) const;
  // The error with path(NAME) prefixes written as shown(NAME).
  Error shownError(Error error) const;

  // Whether NAME may be read: a plain name, a regular file (not a link, a FIFO, a device).
  Result<void> check(const std::string& name) const;
  // The whole file.
  Result<std::string> read(const std::string& name) const;
  // NAME's content, as read(), against the manifest's record of its size and SHA-256.
  Result<void> verify(const std::string& name, const std::string& content, uint64_t bytes,
                      const std::string& sha256) const;

 private:
  AssetDir(std::string folder, int fd, bool proc) : folder_(std::move(folder)), fd_(fd), proc_(proc) {}
  Result<int> openFile(const std::string& name) const;
  std::string folder_;
  int fd_ = -1;
  bool proc_ = false;
};

}  // namespace aplod
