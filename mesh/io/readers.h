// The mesh file readers: each parses its format into a RawMesh, checking every count
// against the bytes present and naming the file and line of every problem. `path` names
// the file in messages; `bytes` is its whole content.
#pragma once

#include <string>
#include <string_view>

#include "mesh/raw_mesh.h"
#include "mesh/texture.h"
#include "util/progress.h"
#include "util/result.h"

namespace aplod {

Result<RawMesh> readObj(const std::string& path, std::string_view bytes, const ProgressFn& progress);
Result<RawMesh> readPly(const std::string& path, std::string_view bytes, const ProgressFn& progress);
Result<RawMesh> readOff(const std::string& path, std::string_view bytes, const ProgressFn& progress);
Result<RawMesh> readStl(const std::string& path, std::string_view bytes, const ProgressFn& progress);
// .gltf (buffers and images resolved against its folder) or .glb: the default scene's
// triangles under their nodes' transforms, in the file's frame (+Y up; loadMesh turns it).
// `budget`, where given, counts each image before it is decoded (mesh/texture.h).
Result<RawMesh> readGltf(const std::string& path, std::string_view bytes, const ProgressFn& progress,
                         TextureBudget* budget = nullptr);

// Vertex indices are 32-bit; a file that declares more vertices or corners is refused.
inline constexpr size_t kMaxElements = 0xFFFFFFF0u;

}  // namespace aplod
