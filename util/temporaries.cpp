#include "util/temporaries.h"

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <set>
#include <thread>

namespace aplod {

namespace {

namespace fs = std::filesystem;

std::mutex& registryMutex() {
  static std::mutex m;
  return m;
}

std::set<std::string>& registry() {
  static std::set<std::string> paths;
  return paths;
}

sigset_t handledSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  return set;
}

}  // namespace

void removeTemporariesOnSignals() {
  static std::once_flag once;
  std::call_once(once, [] {
    const sigset_t set = handledSignals();
    if (pthread_sigmask(SIG_BLOCK, &set, nullptr) != 0) return;
    std::thread([set] {
      int signal = 0;
      while (sigwait(&set, &signal) != 0) {
      }
      {
        std::lock_guard<std::mutex> lock(registryMutex());
        std::error_code ec;
        for (const std::string& path : registry()) fs::remove_all(path, ec);
        registry().clear();
      }
      // The signal's own course: this thread unblocks it and takes it (the process ends as
      // killed by it, for the parent shell to see).
      ::signal(signal, SIG_DFL);
      sigset_t one;
      sigemptyset(&one);
      sigaddset(&one, signal);
      pthread_sigmask(SIG_UNBLOCK, &one, nullptr);
      ::raise(signal);
      std::_Exit(128 + signal);  // not reached
    }).detach();
  });
}

void registerTemporary(const std::string& path) {
  std::lock_guard<std::mutex> lock(registryMutex());
  registry().insert(path);
}

void unregisterTemporary(const std::string& path) {
  std::lock_guard<std::mutex> lock(registryMutex());
  registry().erase(path);
}

void removeStaleTemporaries(const std::string& folder, const std::string& prefix) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder.empty() ? "." : folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    char* end = nullptr;
    const long pid = std::strtol(name.c_str() + prefix.size(), &end, 10);
    if (pid <= 0 || (*end != '-' && *end != '\0') || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::error_code remove_ec;
      fs::remove_all(entry.path(), remove_ec);
    }
  }
}

std::string temporaryStem(const std::string& name) { return name.substr(0, kTemporaryStemBytes); }

}  // namespace aplod
