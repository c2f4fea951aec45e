// Running the aplod binary from a test, as a user runs it.
#pragma once

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/test_support.h"

extern char** environ;

namespace aplod {

struct CliRun {
  int code = -1;
  std::string out, err;
};

// Runs `aplod ARGS` in `dir` with stdout and stderr captured.
inline CliRun aplod(const std::string& args, const test::TempDir& dir, const std::string& environment = "") {
  const std::string out = dir.file(".stdout"), err = dir.file(".stderr");
  const std::string command = "cd '" + dir.path().string() + "' && " + environment + "'" + std::string(APLOD_BINARY) +
                              "' " + args + " >'" + out + "' 2>'" + err + "' </dev/null";
  const int status = std::system(command.c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = test::readAll(out);
  r.err = test::readAll(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

// Starts `aplod ARGS` (each a whole argument, paths absolute) without waiting for it; its
// stdout goes to /dev/null and its stderr to `stderr_path` ("": inherited). 0 if it could
// not start.
inline pid_t spawnAplod(const std::vector<std::string>& args, const std::string& stderr_path = "") {
  std::vector<std::string> argv_s = {APLOD_BINARY};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 1, "/dev/null", O_WRONLY, 0);
  if (!stderr_path.empty())
    posix_spawn_file_actions_addopen(&files, 2, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, APLOD_BINARY, &files, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  return spawned == 0 ? pid : 0;
}

}  // namespace aplod
