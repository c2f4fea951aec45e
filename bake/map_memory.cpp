#include "bake/map_memory.h"

#include <algorithm>

#include "asset/map_file.h"
#include "prefilter/storage.h"
#include "util/memory.h"

namespace aplod {

std::array<int, kMapKindCount> keptChannels(const MapSet& kept, int azimuths) {
  std::array<int, kMapKindCount> channels{};
  for (size_t i = 0; i < kMapKinds.size(); ++i)
    if (kept.has(kMapKinds[i])) channels[i] = channelCount(kMapKinds[i], azimuths);
  return channels;
}

uint64_t estimateMapMemory(int width, int height, const std::array<int, kMapKindCount>& channels) {
  int sum = 0, largest = 0;
  for (int c : channels) sum += c, largest = std::max(largest, c);
  const uint64_t texels = uint64_t(std::max(width, 0)) * uint64_t(std::max(height, 0));
  return kBytesPerChannelTexel * texels * (3 * uint64_t(sum) + uint64_t(largest)) / 3;
}

uint64_t mapGpuBytes(int width, int height, const MapSet& kept, int azimuths) {
  uint64_t per_texel = 0;
  for (MapKind kind : kMapKinds)
    if (kept.has(kind)) per_texel += uint64_t(storedBytesPerTexel(kind, azimuths));
  return per_texel * mipChainTexels(width, height);
}

Error mapMemoryError(const std::string& source, int lod, const AtlasStats& atlas, const MapSet& kept, uint64_t bytes,
                     uint64_t held, uint64_t max_memory) {
  std::string names;
  for (MapKind kind : kMapKinds)
    if (kept.has(kind)) names += (names.empty() ? "" : ", ") + std::string(mapName(kind));
  return Error{(source.empty() ? "" : source + ": ") + "lod " + std::to_string(lod) + ": its maps (" + names + ", " +
               std::to_string(atlas.width) + "x" + std::to_string(atlas.height) + " texels) need an estimated " +
               memoryText(bytes) + " on top of the " + memoryText(held) + " the build holds, over " +
               memoryLimitText(max_memory) + "; lower --max-atlas, keep fewer maps (--maps) or raise --max-memory"};
}

}  // namespace aplod
