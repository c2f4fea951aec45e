// Procedural test surfaces (DESIGN section 9): each isolates one effect that a coarse LOD
// loses, with statistics known in closed form or fixed by construction, so that the bake
// and the sweep can be checked against them.
//
// Conventions the tests and sweeps rely on: planar surfaces lie in the xy-plane, +z up,
// centred at the origin, 1 unit across (x and y in [-0.5, 0.5]); the sphere is centred at
// the origin with mean radius 1. Normals are the analytic normals of the continuous
// surface wherever it has one; creases (v-groove ridges, valleys between micro-cylinders,
// the foot of a bump) and colour edges are attribute seams: split vertices at one position.
// Colours are linear RGB. Every surface is a function of its resolution and seed only.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "mesh/mesh.h"
#include "util/progress.h"

namespace aplod {

enum class SurfaceKind { BumpySphere, VGrooves, TwoToneBumps, Terrain, Brushed, Plane };

struct SurfaceInfo {
  SurfaceKind kind;
  std::string_view name;     // as on the command line: "bumpy-sphere"
  std::string_view purpose;  // one line: what it exists to test
  bool closed;               // watertight (else a disk, watertight up to its border)
  bool uses_seed;
};

const std::vector<SurfaceInfo>& surfaceKinds();
std::optional<SurfaceKind> parseSurfaceKind(std::string_view name);
const SurfaceInfo& surfaceInfo(SurfaceKind kind);

struct GenOptions {
  int resolution = 256;  // cells across the object: 2 resolution^2 triangles for a plane
  uint64_t seed = 1;
  ProgressFn progress;
};

inline constexpr int kMinResolution = 16;
inline constexpr int kMaxResolution = 4096;

Mesh generateSurface(SurfaceKind kind, const GenOptions& options);

// The constants that define the surfaces (see gen_surfaces.cpp for their statistics).
namespace surface {
inline constexpr double kGroovePeriods = 512;  // v-grooves across x: finer than a 2,000-triangle LOD can keep
inline constexpr double kCylinders = 64;       // brushed: micro-cylinders across x
inline constexpr double kCylinderHalfAngle = 0.785398163397448309616;  // pi/4: arcs span +-45 deg
inline constexpr int kBumpCells = 16;                                  // two-tone: bumps per side
inline constexpr double kBumpJitter = 0.08;                            // two-tone: centre jitter, in cells
inline constexpr double kDarkAlbedo = 0.1, kBrightAlbedo = 0.9;
inline constexpr double kSphereWaveNumber = 24;   // bumpy-sphere: sin(24 q) per axis
inline constexpr double kSphereMaxSlopeDeg = 30;  // bumpy-sphere: steepest bump flank
inline constexpr double kTerrainRelief = 0.1;     // terrain: peak-to-peak height
inline constexpr double kGreyAlbedo = 0.8;        // plane, v-grooves, brushed, bumpy-sphere
}  // namespace surface

}  // namespace aplod
