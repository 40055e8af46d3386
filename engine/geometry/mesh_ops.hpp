// Turns raw triangles (from a file, the mannequin or an occluder generator) into a finished Mesh:
// duplicate vertices merged, zero-area triangles dropped, unused vertices removed, area-weighted
// normals and per-vertex areas computed. Also small whole-mesh transforms and queries.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "engine/geometry/mesh.hpp"
#include "engine/geometry/vec3.hpp"

namespace uvdose::geometry {

struct RawMesh {
  std::vector<Vec3f> positions_m;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<std::uint16_t> vertex_zone;  // empty, or one per position
  std::vector<std::string> zone_names;
};

struct FinishReport {
  std::size_t merged_vertices = 0;        // duplicates folded into an earlier vertex
  std::size_t dropped_triangles = 0;      // zero-area or degenerate
  std::size_t unreferenced_vertices = 0;  // removed because no triangle uses them
};

// Validates (finite coordinates, indices in range, at least one triangle of non-zero area) and
// finishes `raw`. `source` names the input in error messages (a file path or "mannequin").
// Merged vertices keep the zone of their first occurrence.
Result<Mesh> finish_mesh(RawMesh raw, const std::string& source, FinishReport* report = nullptr);

// Recomputes normals and vertex areas from positions and triangles (after a transform).
void recompute_normals_and_areas(Mesh& mesh);

double total_area_m2(const Mesh& mesh);

struct Bounds {
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  void add(Vec3 p);
  double diagonal() const { return length(hi - lo); }
};
Bounds bounds_of(const Mesh& mesh);

// Applies p' = rotation * p + offset to positions and rotation to normals (rotation must be proper).
void transform(Mesh& mesh, const Mat3& rotation, Vec3 offset);

// Appends `other`'s vertices and triangles to `into` (zones are merged by name).
void append(Mesh& into, const Mesh& other);

}  // namespace uvdose::geometry
