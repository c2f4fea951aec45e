// A LOD as glTF draws it: one attribute set per vertex, so a mesh vertex is split wherever
// its corners' UVs or tangent handedness differ, with the tangent frame the textures are
// encoded in (glTF 2.0 specification, 3.7.2.1: bitangent = cross(normal, tangent.xyz) w).
// Axes and units: aplod's meshes are Z-up in the source's units; glTF is +Y up in metres,
// so positions and directions are turned by -90 degrees about x, (x, y, z) -> (x, z, -y),
// a rotation (handedness and orientation stay), and a unit is taken as a metre.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "mesh/mesh.h"

namespace aplod {

inline glm::vec3 zUpToYUp(glm::vec3 p) { return {p.x, p.z, -p.y}; }
inline glm::dvec3 zUpToYUp(glm::dvec3 p) { return {p.x, p.z, -p.y}; }

struct GltfMesh {
  // In aplod's frame (convert with zUpToYUp when writing).
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;   // unit
  std::vector<glm::vec4> tangents;  // xyz unit and orthogonal to the normal, w = +-1; empty without UVs
  std::vector<glm::vec2> uvs;       // glTF's convention, origin at the image's top left: (u, 1 - v); empty without UVs
  std::vector<glm::vec3> colors;    // linear RGB; empty unless the mesh has vertex colours
  std::vector<uint32_t> indices;    // 3 per triangle, in the mesh's triangle order
  std::vector<uint32_t> source_vertex;  // per vertex: the mesh vertex it was split from
};

// Splits `mesh` for glTF. Normals are the mesh's (its area-weighted face normals where it
// has none). With corner UVs, each vertex's tangent is its corners' (cornerTangents: the
// angle-weighted dP/du of its faces) made orthogonal to its normal, and w says whether
// dP/dv (v up, aplod's convention) runs along cross(n, t) (+1) or against it (-1); corners
// whose face maps mirrored get their own vertex. The bake's fine shading normal under an
// input normal map uses the same frame (bake/fine_surface.h).
GltfMesh toGltfMesh(const Mesh& mesh);

}  // namespace aplod
