// Whole runs of a program (aplod itself: builds and generators) in a child process of their
// own, timed, with their peak memory: what `aplod bench` reports for whole builds.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace aplod {

struct ChildRun {
  bool ok = false;        // started and exited with status 0
  double seconds = 0;     // wall time
  size_t peak_bytes = 0;  // the child's peak resident set
};

// Runs `program` with `args`, its stdout and stderr appended to `log`.
ChildRun runChild(const std::string& program, const std::vector<std::string>& args, const std::string& log);

}  // namespace aplod
