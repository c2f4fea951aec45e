// Shared by the glTF tests: a footprint of two normals, the maps of one footprint, and
// running the npm tools.
#pragma once

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include <glm/vec3.hpp>

#include "asset/asset_folder.h"
#include "asset/map_file.h"
#include "prefilter/texel_moments.h"

namespace aplod::test {

// Coverage 1, the normals half tilted +theta and half -theta about `axis` from n0 (so E[n]
// is along n0 and the spread lies along `axis`), colour `color`.
inline TexelMoments twoNormalMoments(glm::dvec3 n0, glm::dvec3 axis, double theta, glm::dvec3 color) {
  const glm::dvec3 a = std::cos(theta) * n0 + std::sin(theta) * axis, b = std::cos(theta) * n0 - std::sin(theta) * axis;
  TexelMoments t;
  t.coverage = 1;
  t.n = 0.5 * (a + b);
  t.nn = Sym3::outer(a);
  t.nn += Sym3::outer(b);
  t.nn *= 0.5;
  t.k = color;
  return t;
}

// size x size texels of `t` in a normal-moments and a colour map, with their MIP levels.
inline LodMaps constantMaps(int size, const TexelMoments& t) {
  LodMaps maps;
  for (const MapKind kind : {MapKind::NormalMoments, MapKind::Color}) {
    MapLevel level{size, size, channelCount(kind), {}};
    level.texels.resize(static_cast<size_t>(size) * size * level.channels);
    for (int i = 0; i < size * size; ++i) t.writeChannels(kind, level.texels.data() + i * level.channels);
    maps.levels[static_cast<size_t>(kind)] = mipChain(std::move(level));
    maps.maps.set(kind, true);
  }
  return maps;
}

// Runs `command` in a shell; its stdout and stderr together, and its exit status in `status`.
inline std::string runCommand(const std::string& command, int& status) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  std::string out;
  if (!pipe) {
    status = -1;
    return out;
  }
  std::array<char, 4096> buffer;
  while (size_t n = fread(buffer.data(), 1, buffer.size(), pipe)) out.append(buffer.data(), n);
  status = pclose(pipe);
  return out;
}

}  // namespace aplod::test
