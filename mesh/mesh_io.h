// Loading meshes (OBJ with MTL and texture, PLY, OFF, STL) into a validated, cleaned Mesh,
// and writing meshes as binary PLY.
//
// aplod parses these formats itself rather than through OpenMesh's readers: those read
// only one face of a PLY with per-corner texcoord lists, fail on OFF files with comments
// after values, and cannot be told to stop on a truncated file, so a partial mesh would
// flow on silently. Our readers check every count against the bytes present and name the
// file and line of every problem. OpenMesh is the independent oracle in the tests.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mesh/material_file.h"
#include "mesh/mesh.h"
#include "mesh/mesh_clean.h"
#include "util/progress.h"

namespace aplod {

// The axis a file's models stand on. aplod works +Z up: a +Y-up file is turned as it loads,
// (x, y, z) -> (x, -z, y), the inverse of the glTF export's turn (gltf/gltf_mesh.h).
enum class UpAxis { Y, Z };
std::string_view upAxisName(UpAxis up);  // "y", "z"
// The convention of the format: +Y for glTF (its specification) and OBJ (most tools write
// it so: Blender, Maya, 3ds Max's exporters); +Z for PLY, OFF and STL (scanners, CAD).
UpAxis defaultUpAxis(const std::string& path);

struct LoadOptions {
  // A texture to use instead of the one the file names (e.g. for an OBJ without an MTL).
  std::string texture;
  // Material fields given by the user; they replace what the file says (an OBJ's Kd).
  MaterialOverrides material;
  // The file's up axis (none: the format's, defaultUpAxis) and a uniform scale applied to
  // its positions (units to the user's: 0.01 for centimetres to metres).
  std::optional<UpAxis> up;
  double scale = 1.0;
  // Whether to take the SHA-256 of the file's bytes as they are read (LoadReport::sha256).
  bool hash = false;
  // --max-memory (bytes; 0: no limit): a texture that would not fit beside the file and the
  // textures before it is refused from its header, before it is decoded.
  uint64_t max_memory = 0;
  ProgressFn progress;
};

struct LoadReport {
  std::string format;  // e.g. "PLY binary little-endian"
  size_t file_bytes = 0;
  std::string sha256;     // of the file, with LoadOptions::hash
  UpAxis up = UpAxis::Z;  // the file's, as given or by its format
  bool up_given = false;  // whether LoadOptions::up set it
  CleanStats clean;
  std::vector<std::string> warnings;  // each a sentence; the path is not repeated in them
};

// The format comes from the extension (.obj .ply .off .stl, any case), else from the
// first bytes. Every error message starts with the path.
Result<Mesh> loadMesh(const std::string& path, const LoadOptions& options = {}, LoadReport* report = nullptr);

// Binary little-endian PLY: float x y z, nx ny nz and sRGB-encoded float red green blue
// per vertex (where the mesh has them), int vertex_indices and a float texcoord list per
// face (where it has UVs), and a "comment TextureFile" naming the texture. Written to a
// temporary file and renamed: never half a file.
Result<void> writePly(const Mesh& mesh, const std::string& path);

}  // namespace aplod
