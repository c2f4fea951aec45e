// Validation and cleaning: RawMesh (what the file says) -> Mesh (what aplod works on).
// Every repair is counted in CleanStats, so that `aplod info` can say what was done.
//
// In order: non-finite coordinates, UVs or colours are errors; polygons are triangulated
// by ear clipping in their best-fit plane; vertices whose corners carry different normals
// (OBJ hard edges) are split; vertices equal in position and every attribute are merged;
// degenerate faces (a repeated vertex or zero area) and duplicate faces (the same three
// vertices) are removed; non-manifold edges and vertices are cut apart so that every edge
// has at most two faces and every vertex one fan; faces are oriented consistently per
// component (agreeing with the vertex normals where the file has them, else outward for
// closed components, else with the majority); unreferenced vertices are dropped; missing
// or zero normals are replaced by area-weighted face normals.
#pragma once

#include <cstddef>
#include <string>

#include "mesh/mesh.h"
#include "mesh/raw_mesh.h"
#include "util/result.h"

namespace aplod {

struct CleanStats {
  size_t file_vertices = 0;
  size_t file_polygons = 0;
  size_t file_triangles = 0;            // after triangulation, before any removal
  size_t polygons_triangulated = 0;     // polygons with more than three corners
  size_t normal_seam_splits = 0;        // vertex copies made for corners with other normals
  size_t duplicate_vertices = 0;        // merged: same position and attributes as another
  size_t degenerate_faces = 0;          // removed
  size_t duplicate_faces = 0;           // removed
  size_t nonmanifold_edges = 0;         // edges with more than two faces, cut apart
  size_t nonmanifold_vertices = 0;      // vertex copies made to give every vertex one fan
  size_t faces_flipped = 0;             // to make the orientation consistent
  size_t nonorientable_components = 0;  // components no flipping can orient consistently
  size_t unreferenced_vertices = 0;     // removed
  size_t normals_repaired = 0;          // zero or non-finite normals replaced
};

// `path` names the file in error messages.
Result<Mesh> cleanMesh(RawMesh raw, const std::string& path, CleanStats* stats = nullptr);

// Removes the faces cleanMesh would remove as degenerate (a repeated vertex, or exactly zero
// area) or duplicate (the same three vertices as an earlier face), with their corner UVs,
// so that what aplod writes reads back with the same faces. Returns how many went.
size_t removeDegenerateFaces(Mesh& mesh);

// Triangulates one polygon (corner positions in order) by ear clipping in the plane of its
// Newell normal; returns 3 (n - 2) local corner indices. Falls back to a fan where the
// polygon is degenerate or self-intersecting.
std::vector<uint32_t> triangulatePolygon(const std::vector<glm::vec3>& polygon);

}  // namespace aplod
