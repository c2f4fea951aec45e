// aplod build's memory: the budget (--max-memory) and estimates of what each stage will
// hold, made before the stage allocates, so that a mesh too big for the machine is refused
// with a clear error instead of being killed by the system halfway.
//
// The estimates are a linear model of the peak resident set, measured with `/usr/bin/time
// -f %M` on bumpy spheres of 110k and 442k triangles and on the shared scans (Release):
//   kBaseBytes      the process before any work (Embree, OpenImageIO, CGAL, TBB: 134 MiB),
//                   with room;
//   per triangle    of the cleaned full mesh, through simplification, Hausdorff, atlases and
//                   the bake's Embree scene: 695 bytes measured, 720 used;
//   per Hausdorff sample  64 bytes (65 measured from 0.1M to 3M samples);
//   per map channel and level-0 texel  4 bytes: every kept map's level 0 in floats at once
//                   (164 bytes per texel measured for the 41 channels of all four maps),
//                   plus the MIP levels (1/3) of the map being written.
// tests/lod/memory_budget_test.cpp checks the estimates against the measured peak of real
// builds.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "lod/mesh.h"
#include "lod/result.h"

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

namespace memory_model {
inline constexpr uint64_t kBaseBytes = 160 * kMiB;
inline constexpr uint64_t kBytesPerTriangle = 720;
inline constexpr uint64_t kBytesPerHausdorffSample = 64;
inline constexpr uint64_t kBytesPerChannelTexel = 4;
}  // namespace memory_model

// Loading a mesh file of `file_bytes`: its bytes and at least as much parsed (a lower
// bound: the load is refused only when even that does not fit).
uint64_t estimateLoadMemory(uint64_t file_bytes);
// What the bake holds throughout, for the cleaned full mesh: the process, the LOD chain
// and the fine surface's Embree scene, the texture.
uint64_t estimateHeldMemory(const Mesh& full);
// The peak from simplification to the bake's fine scene (the held memory and the Hausdorff
// samples), before any map.
uint64_t estimateMeshMemory(const Mesh& full, size_t hausdorff_samples);
// What baking one LOD's maps adds: `channels[k]` channels of map k (0: not kept) at
// width x height texels, plus the MIP chain of the largest while it is written.
uint64_t estimateMapMemory(int width, int height, const std::array<int, 4>& channels);

}  // namespace aplod
