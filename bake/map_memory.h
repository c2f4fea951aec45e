// What a coarse LOD's maps cost in memory while they are baked and written: every kept
// map's level 0 in floats at once (164 bytes per texel measured for the 41 channels of all
// four maps), plus the MIP levels (a third) of the map being written. The bake refuses an
// LOD whose kept maps would exceed BakeOptions::map_memory (pipeline/memory_model.h gives
// the rest of the build's model).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "atlas/atlas.h"
#include "prefilter/texel_moments.h"
#include "util/result.h"

namespace aplod {

inline constexpr uint64_t kBytesPerChannelTexel = 4;

// The channel count of each map of `kept` in kMapKinds order (0 for those not in it).
std::array<int, kMapKindCount> keptChannels(const MapSet& kept, int azimuths);

// What baking one LOD's maps adds: `channels[k]` channels of map k (0: not kept) at
// width x height texels, plus the MIP chain of the largest while it is written.
uint64_t estimateMapMemory(int width, int height, const std::array<int, kMapKindCount>& channels);

// What the maps `kept` of a width x height atlas take on a GPU: every MIP level, each map at
// its stored precision (prefilter/storage.h). The bake holds each LOD to
// BakeOptions::max_map_bytes by this figure; AssetLod::mapGpuBytes reports the same from
// the manifest.
uint64_t mapGpuBytes(int width, int height, const MapSet& kept, int azimuths);

// The refusal of LOD `lod` of `source` (may be empty) whose maps `kept` need `bytes` on top
// of `held`, over the build's `max_memory`.
Error mapMemoryError(const std::string& source, int lod, const AtlasStats& atlas, const MapSet& kept, uint64_t bytes,
                     uint64_t held, uint64_t max_memory);

}  // namespace aplod
