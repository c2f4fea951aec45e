// Reading whole files with errors that name the file, and crash-safe writing: output goes
// to a temporary file next to the target and is renamed over it only when complete, so a
// reader never sees half a file and a killed process leaves the previous file intact.
#pragma once

#include <fstream>
#include <functional>
#include <string>
#include <string_view>

#include "util/result.h"

namespace aplod {

// The whole file; errors for a missing file, a directory, an unreadable or an empty file.
Result<std::string> readFileBytes(const std::string& path);
// Size in bytes of a regular file; errors as above, except that an empty file is fine.
Result<size_t> regularFileSize(const std::string& path);

// A file name with no folder part: not empty, not "." or "..", no '/' or NUL.
bool isPlainFileName(const std::string& name);

// Whether a write may replace `path`: only a missing path or a regular file is ever
// replaced. Anything else (a device such as /dev/null, a FIFO, a socket, a directory or a
// symbolic link) is refused, since renaming a temporary over it would destroy it. Every
// write below checks it before it starts and again just before its rename.
Result<void> checkReplaceable(const std::string& path);

// The temporary a write of `path` goes through: "<dir>/.tmp-<pid>-<n>-<name>", in the
// target's folder (the rename stays on one filesystem) and ending in its extension
// (OpenImageIO picks its writer by the extension). Unique within the process; registered
// for removal on a signal (util/temporaries.h), and the folder's stale temporaries of
// killed runs are removed first.
std::string temporaryPath(const std::string& path);

// Writes `path` by calling `write` with a temporary path (temporaryPath); when it
// succeeds, syncs the temporary to disk and renames it onto `path`. The temporary is
// removed whenever anything fails. Every file aplod writes goes through this.
Result<void> writeThroughTemporary(const std::string& path,
                                   const std::function<Result<void>(const std::string& temp)>& write);

// A stream onto a temporary file that becomes `path` on commit().
class AtomicFile {
 public:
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
Result<void> writeFileAtomic(const std::string& path, std::string_view bytes);

}  // namespace aplod
