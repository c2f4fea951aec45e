#include "util/memory.h"

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace aplod {

namespace {

// A cgroup limit file's number; 0 for "max", a missing file or anything else.
uint64_t cgroupLimit(const char* path) {
  std::ifstream in(path);
  std::string text;
  if (!(in >> text)) return 0;
  uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  return ec == std::errc() && end == text.data() + text.size() ? v : 0;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

uint64_t availableMemory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  uint64_t bytes = pages > 0 && page > 0 ? uint64_t(pages) * uint64_t(page) : 0;
  for (const char* path : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    const uint64_t limit = cgroupLimit(path);
    if (limit > 0 && (bytes == 0 || limit < bytes)) bytes = limit;
  }
  return bytes;
}

uint64_t defaultMaxMemory() { return static_cast<uint64_t>(kDefaultMemoryPercent / 100.0 * double(availableMemory())); }

Result<uint64_t> parseMemorySize(std::string_view text) {
  const std::string t = lower(text);
  if (t == "none") return uint64_t{0};
  double value = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
  if (ec != std::errc() || end == t.data())
    return Error{"'" + std::string(text) + "' is not a size (e.g. 8G, 512M, 50%, none)"};
  const std::string unit(end, t.data() + t.size()), given(text.substr(static_cast<size_t>(end - t.data())));
  double scale = 0;
  if (unit == "%") {
    if (value > 100) return Error{"'" + std::string(text) + "': more than 100% of memory"};
    scale = double(availableMemory()) / 100;
    if (scale == 0)
      return Error{"'" + std::string(text) + "': this system does not say how much memory it has; give a size"};
  } else {
    static constexpr std::pair<const char*, double> kUnits[] = {
        {"", 1},         {"b", 1},       {"k", 0x1p10},   {"kb", 0x1p10}, {"kib", 0x1p10},
        {"m", 0x1p20},   {"mb", 0x1p20}, {"mib", 0x1p20}, {"g", 0x1p30},  {"gb", 0x1p30},
        {"gib", 0x1p30}, {"t", 0x1p40},  {"tb", 0x1p40},  {"tib", 0x1p40}};
    for (const auto& [name, s] : kUnits)
      if (unit == name) scale = s;
    if (scale == 0) return Error{"'" + std::string(text) + "': unknown unit '" + given + "' (K, M, G, T or %)"};
  }
  const double bytes = value * scale;
  if (!(bytes >= 1) || !std::isfinite(bytes) || bytes > 0x1p62)
    return Error{"'" + std::string(text) + "' is not a usable size"};
  return static_cast<uint64_t>(bytes);
}

std::string memoryText(uint64_t bytes) {
  char text[32];
  if (bytes >= kGiB) {
    std::snprintf(text, sizeof text, "%.3g GiB", double(bytes) / double(kGiB));
  } else if (bytes >= kMiB) {
    std::snprintf(text, sizeof text, "%.3g MiB", double(bytes) / double(kMiB));
  } else if (bytes >= 1024) {
    std::snprintf(text, sizeof text, "%.3g KiB", double(bytes) / 1024);
  } else {
    std::snprintf(text, sizeof text, "%llu bytes", static_cast<unsigned long long>(bytes));
  }
  return text;
}

std::string memoryLimitText(uint64_t limit) {
  std::string text = "--max-memory " + memoryText(limit);
  if (limit == defaultMaxMemory())
    text += " (the default: " + std::to_string(kDefaultMemoryPercent) + "% of " + memoryText(availableMemory()) + ")";
  return text;
}

uint64_t peakMemory() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) {
      uint64_t kib = 0;
      std::sscanf(line.c_str() + 6, "%lu", &kib);
      return kib * 1024;
    }
  return 0;
}

void adviseHugePages(void* data, size_t bytes) {
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice: may be refused
}

bool prefaultPages(void* data, size_t bytes) {
#ifdef MADV_POPULATE_WRITE
  const uintptr_t page = static_cast<uintptr_t>(sysconf(_SC_PAGESIZE));
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + page - 1) & ~(page - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(page - 1);
  return end <= begin || madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE) == 0;
#else
  (void)data, (void)bytes;
  return false;
#endif
}

uint64_t residentMemory() {
  std::ifstream in("/proc/self/statm");
  uint64_t pages = 0, resident = 0;
  if (!(in >> pages >> resident)) return 0;
  return resident * static_cast<uint64_t>(sysconf(_SC_PAGESIZE));
}

namespace {

double secondsNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

StageClock::StageClock() : start_(secondsNow()), peak_at_start_(peakMemory()) {
  sampler_ = std::thread([this] {
    while (!stop_.load(std::memory_order_relaxed)) {
      const uint64_t now = residentMemory();
      uint64_t seen = sampled_.load(std::memory_order_relaxed);
      while (now > seen && !sampled_.compare_exchange_weak(seen, now, std::memory_order_relaxed)) {
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
}

StageClock::~StageClock() {
  stop_ = true;
  sampler_.join();
}

void releaseFreedMemory() {
#ifdef __GLIBC__
  malloc_trim(0);
#endif
}

void StageClock::lap(std::string name) {
  const double now = secondsNow();
  const uint64_t peak = peakMemory(), resident = residentMemory();
  const uint64_t sampled = std::max(sampled_.exchange(resident), resident);
  stages_.push_back({std::move(name), now - start_, peak > peak_at_start_ ? peak : sampled});
  start_ = now;
  peak_at_start_ = peak;
}

std::string stagesCsv(const std::vector<StageClock::Stage>& stages) {
  std::string out = "stage,seconds,peak_bytes\n";
  char line[256];
  for (const StageClock::Stage& s : stages) {
    std::snprintf(line, sizeof line, ",%.6g,%llu\n", s.seconds, static_cast<unsigned long long>(s.peak_bytes));
    out += s.name + line;
  }
  return out;
}

}  // namespace aplod
