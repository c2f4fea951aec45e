// Reading whole files with errors that name the file, and crash-safe writing: output goes
// to a temporary file next to the target and is renamed over it only when complete, so a
// reader never sees half a file and a killed process leaves the previous file intact.
#pragma once

#include <fstream>
#include <string>

#include "lod/result.h"

namespace aplod {

// The whole file; errors for a missing file, a directory, an unreadable or an empty file.
Result<std::string> readFileBytes(const std::string& path);
// Size in bytes of a regular file; errors as above, except that an empty file is fine.
Result<size_t> regularFileSize(const std::string& path);

class AtomicFile {
 public:
  // Opens "<path>.tmp-<pid>-<n>" for binary writing.
  explicit AtomicFile(std::string path);
  ~AtomicFile();  // removes the temporary file unless commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  bool isOpen() const { return out_.is_open(); }
  std::ofstream& stream() { return out_; }
  // Flushes, syncs to disk and renames onto the target path.
  Result<void> commit();

 private:
  std::string path_;
  std::string temp_path_;
  std::ofstream out_;
  bool committed_ = false;
};

// Writes `bytes` to `path` through an AtomicFile.
Result<void> writeFileAtomic(const std::string& path, const std::string& bytes);

}  // namespace aplod
