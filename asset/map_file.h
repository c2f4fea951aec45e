// Map files (DESIGN 4.2, 5): one multi-channel, tiled, MIP-mapped OpenEXR file per map and
// LOD, written with OpenImageIO. Every channel is premultiplied by the coverage (channel 0),
// so a MIP level is the plain 2x2 average of the level above and empty texels (coverage 0,
// every channel 0) are already the right gutter fill: a filter that mixes them in lowers the
// coverage and the premultiplied sums alike, and dividing by the coverage afterwards gives
// the moments of the covered part only, at every level.
#pragma once

#include <string>
#include <vector>

#include "util/result.h"

namespace aplod {

// One level: width x height texels of `channels` floats, row 0 at the top.
struct MapLevel {
  int width = 0, height = 0, channels = 0;
  std::vector<float> texels;
  const float* texel(int x, int y) const { return texels.data() + (static_cast<size_t>(y) * width + x) * channels; }
};

// The next level: (width / 2) x (height / 2) rounded down, at least 1 x 1, as OpenGL and
// OpenEXR size them; each texel the area average of the level above over the part of it
// that the texel covers (texel x of a side n reduced to m covers [x n / m, (x + 1) n / m]):
// the 2 x 2 texels above it where n is even, parts of 3 where it is odd, so that every level
// keeps level 0's mean. Summed in double.
MapLevel reduceLevel(const MapLevel& level);
// The texels of the whole pyramid of a width x height level 0 (sides halved, rounded down,
// to 1 x 1).
uint64_t mipChainTexels(int width, int height);
// Its levels (level 0 included): what mipChain makes and a map file holds.
int mipLevelCount(int width, int height);
// The whole pyramid down to 1 x 1, level 0 first.
std::vector<MapLevel> mipChain(MapLevel level0);
// Replaces every texel of every level by `convert` of it (in and out: `channels` floats
// each, the levels' channel count), as the normal moments' storage encodes and decodes them.
using TexelConversion = void (*)(const float* in, float* out);
void convertTexels(std::vector<MapLevel>& levels, int channels, TexelConversion convert);

// Writes every level (level 0 first) as `path`: tiled 64 x 64 (levels smaller than a tile in one tile), zip-compressed,
// channels named `names`, each half where `half` says so (one per channel), else float. Through a temporary file and
// a rename, like every output.
Result<void> writeMapFile(const std::string& path, const std::vector<MapLevel>& levels,
                          const std::vector<std::string>& names, const std::vector<bool>& half);
inline Result<void> writeMapFile(const std::string& path, const std::vector<MapLevel>& levels,
                                 const std::vector<std::string>& names, bool half) {
  return writeMapFile(path, levels, names, std::vector<bool>(names.size(), half));
}

struct MapFile {
  std::vector<std::string> channels;
  std::vector<MapLevel> levels;  // every MIP level in the file, as floats
  std::vector<bool> half;        // per channel, in `channels` order: stored as half (else float)
};
// Reads a map file with its channels in the order of `channels` (OpenEXR keeps channels
// sorted by name, whatever order they were written in); the file must hold exactly
// these. Errors name the file and what is wrong.
Result<MapFile> readMapFile(const std::string& path, const std::vector<std::string>& channels);

}  // namespace aplod
