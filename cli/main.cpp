#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <new>

#include <tbb/global_control.h>

#include "cli/cli.h"
#include "util/image_io.h"
#include "util/temporaries.h"

namespace {

int runCommand(int argc, char** argv) {
  using namespace aplod::cli;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) return usageError(nullptr, "no command given");
  const std::string& first = args[0];
  if (first == "--version") {
    std::cout << "aplod " << version() << "\n";
    return kExitOk;
  }
  if (first == "help" || first == "--help" || first == "-h") {
    if (args.size() == 1) {
      printOverview(std::cout);
      return kExitOk;
    }
    const CommandSpec* command = findCommand(args[1]);
    if (!command || args.size() > 2) return usageError(nullptr, "unknown command '" + args[1] + "'");
    printCommandHelp(*command, std::cout);
    return kExitOk;
  }
  const CommandSpec* command = findCommand(first);
  if (!command) return usageError(nullptr, "unknown command '" + first + "'");
  if (!command->run) {
    std::vector<std::string> rest(args.begin() + 1, args.end());
    if (rest.size() == 1 && (rest[0] == "--help" || rest[0] == "-h")) {
      printCommandHelp(*command, std::cout);
      return kExitOk;
    }
    std::cerr << "aplod " << command->name << ": not available yet in aplod " << version() << "; it arrives with "
              << command->arrives << "\n";
    return kExitFailure;
  }
  ParsedArgs parsed;
  if (const int rc = parseArgs(*command, std::vector<std::string>(args.begin() + 1, args.end()), parsed); rc != kExitOk)
    return rc;
  if (parsed.given("help")) {
    printCommandHelp(*command, std::cout);
    return kExitOk;
  }
  // Every library's parallel work runs in TBB (Embree included) or OpenImageIO's pool.
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(parsed.threads));
  aplod::setImageThreads(parsed.threads);
  try {
    return command->run(parsed);
  } catch (const std::bad_alloc&) {
    std::cerr << "aplod " << command->name << ": out of memory\n";
  } catch (const std::exception& e) {
    std::cerr << "aplod " << command->name << ": internal error: " << e.what() << "\n";
  }
  return kExitFailure;
}

}  // namespace

int main(int argc, char** argv) {
  // First, before any thread: the temporaries of a run stopped by a signal are removed.
  aplod::removeTemporariesOnSignals();
  const int rc = runCommand(argc, argv);
  // Output that could not be written (standard output on a full disk) is a failure, not a
  // silent exit 0.
  errno = 0;
  std::cout.flush();
  const bool failed = !std::cout || std::fflush(stdout) != 0 || std::ferror(stdout);
  const int error = errno;
  if (failed) {
    std::cerr << "aplod: cannot write to standard output" << (error ? std::string(": ") + std::strerror(error) : "")
              << "\n";
    return rc == aplod::cli::kExitOk ? aplod::cli::kExitFailure : rc;
  }
  return rc;
}
