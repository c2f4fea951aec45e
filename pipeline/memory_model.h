// aplod build's memory model: estimates of what each stage will hold, made before the stage
// allocates, so that a mesh too big for the machine is refused with a clear error instead
// of being killed by the system halfway (--max-memory; util/memory.h parses and prints it).
//
// The estimates are a linear model of the peak resident set, measured with `/usr/bin/time
// -f %M` on bumpy spheres of 110k and 442k triangles and on the shared scans (Release):
//   kBaseBytes      the process before any work (Embree, OpenImageIO, CGAL, TBB: 134 MiB),
//                   with room;
//   per triangle    of the cleaned full mesh, through simplification, Hausdorff, atlases and
//                   the bake's Embree scene: 695 bytes measured, 720 used;
//   per Hausdorff sample  64 bytes (65 measured from 0.1M to 3M samples);
//   the maps        bake/map_memory.h: 4 bytes per map channel and level-0 texel, plus the
//                   MIP levels of the map being written.
// tests/pipeline/memory_model_test.cpp checks the closed forms; tests/cli checks the
// estimates against the measured peak of real builds.
#pragma once

#include <cstddef>
#include <cstdint>

#include "mesh/mesh.h"
#include "util/memory.h"

namespace aplod {

namespace memory_model {
inline constexpr uint64_t kBaseBytes = 160 * kMiB;
inline constexpr uint64_t kBytesPerTriangle = 720;
inline constexpr uint64_t kBytesPerHausdorffSample = 64;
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

}  // namespace aplod
