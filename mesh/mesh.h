// The one in-memory mesh every module uses: an indexed triangle mesh with optional
// per-vertex normals and colours, optional per-corner UVs with a diffuse texture, and the
// material it is shaded with.
//
// Attribute seams (a crease, a colour edge) are vertices that share a position but not
// their attributes, as in glTF; UV seams need no split because UVs live on the corners.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "prefilter/material.h"

namespace aplod {

// A diffuse texture in linear RGB, decoded from the file's sRGB (8/16-bit) or linear
// (float) encoding. Row 0 is the top of the image, so UV (0, 0) is the bottom-left texel.
struct Texture {
  std::string path;
  // Whether the file at `path` decodes to `texels`; false where they came from inside
  // another file or were tinted (glTF's base colour factor): the asset then writes them out.
  bool file_holds_texels = true;
  int width = 0;
  int height = 0;
  std::vector<glm::vec3> texels;  // width * height, row-major

  // Bilinear lookup with repeat wrapping; texel centres sit at ((i + 0.5) / width, ...).
  glm::vec3 sample(glm::vec2 uv) const;
};

// A tangent-space normal map (glTF's normalTexture, MTL's norm): texels hold the decoded
// vectors 2 c - 1 (OpenGL's convention: x along +u, y along +v, z out of the surface), and
// `scale` multiplies their x and y before normalizing, as glTF's normalTexture.scale does.
struct NormalMap {
  std::shared_ptr<const Texture> texture;  // null: none
  float scale = 1.0f;
  explicit operator bool() const { return texture != nullptr; }
};

// Textures of a material's roughness and metalness (glTF's metallicRoughnessTexture: G
// and B of one linear image; MTL's map_Pr and map_Pm: two grey ones), each multiplying the
// material's factor, as glTF's factors do.
struct MaterialMaps {
  std::shared_ptr<const Texture> roughness, metallic;  // linear texels; either may be null
  int roughness_channel = 1, metallic_channel = 2;
  bool any() const { return roughness || metallic; }
};

// One of the materials of a mesh whose faces have several (a multi-material OBJ or glTF).
struct SurfaceMaterial {
  std::string name;
  Material material;                       // base_color is used where there is no texture
  std::shared_ptr<const Texture> texture;  // base colour texture, or null
  NormalMap normal_map;                    // tangent-space fine detail, or none
  MaterialMaps maps;                       // roughness and metalness textures, or none
};

struct Mesh {
  std::vector<glm::vec3> positions;   // #V
  std::vector<glm::uvec3> triangles;  // #F, counter-clockwise seen from the front
  std::vector<glm::vec3> normals;     // empty or #V, unit length
  std::vector<glm::vec3> colors;      // empty or #V, linear RGB in [0, 1]
  std::vector<glm::vec2> corner_uvs;  // empty or 3 * #F: corner k of triangle f is 3 f + k
  // The main material: the one most faces have, what single-material consumers (a coarse
  // LOD's own shading, the viewer's and the glTF export's full mesh) shade with.
  std::shared_ptr<const Texture> texture;  // null, or sampled at corner_uvs
  NormalMap normal_map;                    // none, or sampled at corner_uvs (only full meshes)
  MaterialMaps material_maps;              // none, or sampled at corner_uvs (only full meshes)
  Material material;
  // Faces with their own materials: face f has materials[face_materials[f]]; both empty when
  // every face has the main material. The main one is among them, equal to the fields above.
  // Only full meshes have them: a coarse LOD's maps merge them (the bake samples each hit's).
  std::vector<SurfaceMaterial> materials;
  std::vector<uint32_t> face_materials;  // empty or #F, each < #materials
  std::string source;                    // the file it came from, for messages; may be empty

  size_t vertexCount() const { return positions.size(); }
  size_t triangleCount() const { return triangles.size(); }
  bool hasNormals() const { return !normals.empty(); }
  bool hasColors() const { return !colors.empty(); }
  bool hasUvs() const { return !corner_uvs.empty(); }
  bool hasFaceMaterials() const { return !face_materials.empty(); }
  // Face f's material and base colour texture (null without one, or without UVs).
  const Material& faceMaterial(size_t f) const {
    return face_materials.empty() ? material : materials[face_materials[f]].material;
  }
  const Texture* faceTexture(size_t f) const {
    return face_materials.empty() ? texture.get() : materials[face_materials[f]].texture.get();
  }
  // Face f's normal map (none without one, or without UVs).
  const NormalMap& faceNormalMap(size_t f) const {
    return face_materials.empty() ? normal_map : materials[face_materials[f]].normal_map;
  }
  // Whether any face has a normal map.
  bool hasNormalMaps() const;
  // Face f's roughness and metalness textures (none without them).
  const MaterialMaps& faceMaterialMaps(size_t f) const {
    return face_materials.empty() ? material_maps : materials[face_materials[f]].maps;
  }
};

// The invariants every stage relies on, as CHECKs (util/check.h): triangle indices below
// the vertex count, finite positions, each attribute array empty or of its documented size.
// Every mesh that came through loadMesh, the cleaner or a simplifier has them; a failure
// here is a bug, never bad input.
void checkMesh(const Mesh& mesh);

struct Bounds {
  glm::vec3 min{0.0f};
  glm::vec3 max{0.0f};
  glm::vec3 center() const { return 0.5f * (min + max); }
  float diagonal() const;
};

// Bounds of the referenced and unreferenced positions alike; zero bounds for no positions.
Bounds computeBounds(const std::vector<glm::vec3>& positions);

// The sphere about the bounding box's centre through the farthest vertex: what switch sizes
// (asset/lod_selection.h) and the sweep's camera measure an object by.
struct BoundingSphere {
  glm::dvec3 center{0.0};  // the centre of the bounding box
  double radius = 0;       // the largest distance of a vertex from it
};
BoundingSphere boundingSphere(const Mesh& mesh);
// "centre (x, y, z), radius r", for messages.
std::string describeSphere(const BoundingSphere& sphere);

// Unnormalized face normal (its length is twice the area), computed in double.
glm::dvec3 faceNormalTimes2Area(const Mesh& mesh, size_t face);
// The unit world-space direction of increasing u of a face's corner UVs (dP/du, from
// [dp1 dp2] = [dP/du dP/dv] [duv1 duv2]); zero without UVs or where they have no area.
glm::dvec3 faceUvTangent(const Mesh& mesh, size_t face);
// The material at barycentrics (u, v) of a face: its own where the faces have several, else
// `base`; its roughness and metalness times its textures' at the interpolated UV (the
// roughness at least Material::kMinRoughness).
Material materialAt(const Mesh& mesh, uint32_t face, glm::vec2 uv, const Material& base);

// Per-corner tangent frames for normal maps, as MikkTSpace builds them in spirit: each
// face's dP/du, weighted by the corner's angle, summed over the corners that share a
// vertex, a UV and a handedness, then made orthogonal to the vertex normal (the face
// normal without normals). xyz is the unit tangent, w the handedness: the bitangent is
// w cross(n, t), along +v. Zero where the UVs have no area. Empty without UVs.
std::vector<glm::vec4> cornerTangents(const Mesh& mesh);
// The unit normal n at barycentrics (u, v) of a face, turned by the face's normal map (if
// any): normalize(s x t + s y b + z n), (x, y, z) the map's vector at the interpolated
// UV, s its scale, t the interpolated corner tangent made orthogonal to n, b = w cross(n, t).
// n itself where the face has no map, its UVs no frame, or `corner_tangents` is empty.
// (The test for no tangents is inline: most meshes have none, and the bake and the
// renderer ask per sample.)
glm::dvec3 normalMappedBy(const Mesh& mesh, const std::vector<glm::vec4>& corner_tangents, uint32_t face, glm::vec2 uv,
                          glm::dvec3 n);
inline glm::dvec3 normalMapped(const Mesh& mesh, const std::vector<glm::vec4>& corner_tangents, uint32_t face,
                               glm::vec2 uv, glm::dvec3 n) {
  return corner_tangents.empty() ? n : normalMappedBy(mesh, corner_tangents, face, uv, n);
}
// The mean length of a mesh's triangle edges (each interior edge counted twice); 0 without
// triangles.
double meanEdgeLength(const Mesh& mesh);
// Vertex normals that keep hard edges: across an edge whose two faces' normals differ by
// more than `crease_deg`, its vertices are split, one copy per fan of faces joined by
// smoother edges (copies share the position, colour and every other vertex attribute), and
// each vertex's normal is the area-weighted normal of its fan. Returns the copies made.
size_t splitCreaseNormals(Mesh& mesh, double crease_deg);
// Area-weighted vertex normals from the faces; vertices without faces get +z.
std::vector<glm::vec3> computeVertexNormals(const std::vector<glm::vec3>& positions,
                                            const std::vector<glm::uvec3>& triangles);

}  // namespace aplod
