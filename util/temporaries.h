// The temporaries of aplod's writes (util/file_io.h's files, asset/asset_folder.h's folders)
// cleaned up however a run ends: on an error their owners remove them; on SIGINT, SIGTERM
// or SIGHUP a thread that waits for those signals removes every registered one before the
// signal takes its default course; after a SIGKILL or a crash the next aplod run that
// writes into the same folder removes those of processes that are gone.
#pragma once

#include <string>

namespace aplod {

// Starts the thread that removes the registered temporaries on SIGINT, SIGTERM and SIGHUP,
// with those signals blocked in the calling thread and so in every thread it starts later:
// call it first in main, before any other thread exists.
void removeTemporariesOnSignals();

// A temporary file or folder (removed recursively) from its creation until it is renamed
// into place or removed.
void registerTemporary(const std::string& path);
void unregisterTemporary(const std::string& path);

// Removes the entries of `folder` named `prefix` + PID, or `prefix` + PID + "-...", whose process PID is gone
// (a killed run's; not this process's, nor a live one's).
void removeStaleTemporaries(const std::string& folder, const std::string& prefix);

// `name` cut to at most kTemporaryStemBytes bytes, for the names of its temporaries
// (".tmp-PID-N-NAME", "NAME.tmp-PID-N", "NAME.old-PID"): those of a name near the
// filesystem's limit of 255 bytes would exceed it, and the write would fail.
inline constexpr size_t kTemporaryStemBytes = 255 - 40;  // room for ".tmp-", a PID, a counter
std::string temporaryStem(const std::string& name);

}  // namespace aplod
