#include "util/child_process.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <tuple>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/select.h>
#include <sys/wait.h>
#include <unistd.h>

namespace aplod {

namespace {

// Waits for child `pid`, started at `start`, and fills in how it ended.
void waitForChild(pid_t pid, std::chrono::steady_clock::time_point start, ChildRun& r) {
  int status = 0;
  struct rusage usage {};
  pid_t waited;
  do waited = ::wait4(pid, &status, 0, &usage);
  while (waited < 0 && errno == EINTR);
  if (waited != pid) return;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.peak_bytes = static_cast<size_t>(usage.ru_maxrss) * 1024;
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  r.started = r.exit_code != 127;
  r.ok = r.exit_code == 0;
}

}  // namespace

ChildRun runChild(const std::string& program, const std::vector<std::string>& args, const std::string& log) {
  ChildRun r;
  // Everything the child needs is made before the fork: between fork and exec a child of a
  // threaded process may only make async-signal-safe calls.
  std::vector<std::string> copy = args;
  std::string self = program;
  std::vector<char*> argv = {self.data()};
  for (std::string& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  if (fd >= 0) ::close(fd);
  if (pid < 0) return r;
  waitForChild(pid, start, r);
  return r;
}

std::string commandOutput(const std::vector<std::string>& argv, ChildRun& run, std::string* stderr_text) {
  run = ChildRun{};
  if (argv.empty()) return {};
  std::vector<std::string> copy = argv;
  std::vector<char*> args;
  for (std::string& a : copy) args.push_back(a.data());
  args.push_back(nullptr);
  int out[2], err[2];
  if (::pipe2(out, O_CLOEXEC) != 0) return {};
  if (::pipe2(err, O_CLOEXEC) != 0) {
    ::close(out[0]), ::close(out[1]);
    return {};
  }
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(out[1], 1);
    ::dup2(err[1], 2);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  ::close(out[1]), ::close(err[1]);
  std::string text, errors;
  if (pid > 0) {
    // Both pipes drained together, so that a child filling one while the other is read
    // cannot stall.
    bool out_open = true, err_open = true;
    char buffer[4096];
    while (out_open || err_open) {
      fd_set fds;
      FD_ZERO(&fds);
      if (out_open) FD_SET(out[0], &fds);
      if (err_open) FD_SET(err[0], &fds);
      if (::select(std::max(out[0], err[0]) + 1, &fds, nullptr, nullptr, nullptr) < 0) {
        if (errno == EINTR) continue;
        break;
      }
      for (auto [fd, open, into] : {std::tuple{out[0], &out_open, &text}, std::tuple{err[0], &err_open, &errors}}) {
        if (!*open || !FD_ISSET(fd, &fds)) continue;
        const ssize_t n = ::read(fd, buffer, sizeof buffer);
        if (n > 0)
          into->append(buffer, static_cast<size_t>(n));
        else if (n == 0 || errno != EINTR)
          *open = false;
      }
    }
  }
  ::close(out[0]), ::close(err[0]);
  if (pid < 0) return {};
  waitForChild(pid, start, run);
  if (stderr_text) *stderr_text = errors;
  return text;
}

std::string describeChildEnd(const ChildRun& run) {
  if (!run.started) return "could not be started";
  if (run.signal != 0) return "killed by signal " + std::to_string(run.signal) + " (" + ::strsignal(run.signal) + ")";
  return "exit status " + std::to_string(run.exit_code);
}

}  // namespace aplod
