// Memory sizes: the memory this process may use (physical memory or the container's
// limit), sizes as users write them ("8G", "50%") and as aplod prints them ("1.38 GiB").
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "util/result.h"

namespace aplod {

inline constexpr uint64_t kMiB = uint64_t{1} << 20;
inline constexpr uint64_t kGiB = uint64_t{1} << 30;

// The default --max-memory: this percentage of the memory the process may use.
inline constexpr int kDefaultMemoryPercent = 75;

// The memory this process may use: physical memory, or the cgroup's limit where it is
// lower (containers). 0 where neither can be read.
uint64_t availableMemory();
// kDefaultMemoryPercent of availableMemory() (0: no limit, where it is unknown).
uint64_t defaultMaxMemory();

// "6G", "512M", "1.5GiB", "300000000" (bytes) or "50%" (of availableMemory()); suffixes
// K, M, G, T with or without "iB"/"B" are binary (1024-based). Errors say what was wrong.
Result<uint64_t> parseMemorySize(std::string_view text);
// "1.38 GiB", "512 MiB", "900 KiB", "12 bytes".
std::string memoryText(uint64_t bytes);
// "--max-memory 6 GiB", with "(the default: 75% of 8 GiB)" when it is the default.
std::string memoryLimitText(uint64_t limit);

// This process's peak resident set so far (Linux's VmHWM, what getrusage reports as
// ru_maxrss) and its resident set now; 0 where they cannot be read.
uint64_t peakMemory();
uint64_t residentMemory();
// Gives the memory freed so far back to the system where the allocator holds it (glibc's
// malloc_trim: every arena's free pages). After a phase of many small allocations in many
// threads (the bake's map selection), whose pages the large allocations that follow (maps:
// mapped on their own) would never reuse.
void releaseFreedMemory();

// Asks the kernel to back [data, data + bytes) with transparent huge pages where it
// offers them (Linux's madvise mode): a first touch of 4 KiB pages costs about 2.5 ms per
// MiB on the virtual machines aplod is measured on, of 2 MiB pages a thirtieth of that.
// Only whole 2 MiB pages inside the range are advised; call it before the first touch.
void adviseHugePages(void* data, size_t bytes);
// Faults in the pages wholly inside [data, data + bytes) for writing now (Linux 5.14's
// MADV_POPULATE_WRITE), so that the first touch of fresh memory can be spread over threads
// by the caller; false where the kernel refuses (nothing is done then).
bool prefaultPages(void* data, size_t bytes);

// The wall time and peak memory of each stage of a run, stage by stage: lap() ends the
// current stage (begun at construction or the last lap) under `name`. A stage that raised
// the process's peak has that peak; one that did not has the largest resident set a thread
// sampled every 5 ms during it (the process's own peak is never reset: getrusage and
// /usr/bin/time still see it).
class StageClock {
 public:
  struct Stage {
    std::string name;
    double seconds = 0;
    uint64_t peak_bytes = 0;
  };
  StageClock();
  ~StageClock();
  StageClock(const StageClock&) = delete;
  StageClock& operator=(const StageClock&) = delete;
  void lap(std::string name);
  const std::vector<Stage>& stages() const { return stages_; }

 private:
  double start_;
  uint64_t peak_at_start_ = 0;
  std::vector<Stage> stages_;
  std::atomic<uint64_t> sampled_{0};  // the largest resident set sampled in this stage
  std::atomic<bool> stop_{false};
  std::thread sampler_;
};
// "stage,seconds,peak_bytes" and a row per stage.
std::string stagesCsv(const std::vector<StageClock::Stage>& stages);

}  // namespace aplod
