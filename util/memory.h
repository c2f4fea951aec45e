// Memory sizes: the memory this process may use (physical memory or the container's
// limit), sizes as users write them ("8G", "50%") and as aplod prints them ("1.38 GiB").
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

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

}  // namespace aplod
