// Whole runs of a program (aplod itself: builds, sweeps, generators) in a child process of
// their own, timed, with their peak memory: what `aplod bench` reports for whole builds and
// what `aplod batch` runs each asset's build in, so that one build's crash or kill is a
// failed row instead of the batch's end.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace aplod {

struct ChildRun {
  bool started = false;   // fork and exec succeeded
  bool ok = false;        // started and exited with status 0
  int exit_code = -1;     // where it exited; 127: the program could not be run
  int signal = 0;         // where a signal ended it (9: killed)
  double seconds = 0;     // wall time
  size_t peak_bytes = 0;  // the child's peak resident set
};

// Runs `program` with `args`, its stdout and stderr appended to `log` (created if needed),
// and waits for it. Safe to call from several threads at once (each waits for its own child).
ChildRun runChild(const std::string& program, const std::vector<std::string>& args, const std::string& log);

// Runs `argv` (argv[0] found on PATH) and returns what it wrote to stdout, with its end in
// `run`; its stderr goes to `stderr_text` when given, else is dropped. For short commands
// whose output is small (a scheduler's sbatch, squeue, scontrol).
std::string commandOutput(const std::vector<std::string>& argv, ChildRun& run, std::string* stderr_text = nullptr);

// "exit status 3", "killed by signal 9 (Killed)", "could not be started".
std::string describeChildEnd(const ChildRun& run);

}  // namespace aplod
