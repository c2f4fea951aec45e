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
#include "gen/surfaces.h"
#include "mesh/mesh.h"
#include "prefilter/texel_moments.h"
#include "tests/test_support.h"
#include "util/file_io.h"
#include "util/image_io.h"

namespace aplod::test {

// `mesh`'s positions and triangles as an OBJ with two materials: faces whose centroid has
// x < 0 a rough metal ("metal": Kd, Pr 0.7, Pm 1), the others a glossy dielectric with a
// 2 x 2 texture ("paint": map_Kd, Pr 0.2) at UVs projected from x and y. Returns its path
// (empty where a file could not be written).
inline std::string writeTwoMaterialObj(const Mesh& mesh, const std::string& folder, const std::string& name) {
  std::string obj = "mtllib " + name + ".mtl\n";
  for (const glm::vec3& p : mesh.positions)
    obj += "v " + std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
  const Bounds b = computeBounds(mesh.positions);
  for (const glm::uvec3& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 p = (mesh.positions[t[k]] - b.min) / glm::max(b.max - b.min, glm::vec3(1e-6f));
      obj += "vt " + std::to_string(p.x) + " " + std::to_string(p.y) + "\n";
    }
  for (int pass = 0; pass < 2; ++pass) {
    obj += pass == 0 ? "usemtl metal\n" : "usemtl paint\n";
    for (size_t f = 0; f < mesh.triangleCount(); ++f) {
      const glm::uvec3 t = mesh.triangles[f];
      const float x = mesh.positions[t.x].x + mesh.positions[t.y].x + mesh.positions[t.z].x;
      if ((x < 0) != (pass == 0)) continue;
      obj += "f";
      for (int k = 0; k < 3; ++k) obj += " " + std::to_string(t[k] + 1) + "/" + std::to_string(3 * f + k + 1);
      obj += "\n";
    }
  }
  const std::string base = folder + "/" + name;
  const bool written =
      writeFileAtomic(base + ".mtl",
                      "newmtl metal\nKd 0.9 0.6 0.2\nPr 0.7\nPm 1\nnewmtl paint\nmap_Kd " + name + ".png\nPr 0.2\n") &&
      writePng(base + ".png", 2, 2, {1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1}) && writeFileAtomic(base + ".obj", obj);
  if (!written) return "";  // the caller's load then fails, naming no file
  return base + ".obj";
}

// The procedural surface `kind` at `resolution` as writeTwoMaterialObj's OBJ in `dir`.
inline std::string writeTwoMaterialSurface(const TempDir& dir, SurfaceKind kind, int resolution) {
  GenOptions g;
  g.resolution = resolution;
  return writeTwoMaterialObj(generateSurface(kind, g), dir.path().string(), "two");
}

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
