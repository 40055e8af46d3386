// Turns raw triangles (from a file, the mannequin or an occluder generator) into a finished Mesh:
// duplicate vertices merged, zero-area triangles dropped, unused vertices removed, angle-weighted
// normals and per-vertex areas computed. Also the double-to-float step that recentres a mesh far
// from the world origin, and small whole-mesh transforms and queries.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "engine/geometry/mesh.hpp"
#include "engine/geometry/vec3.hpp"

namespace uvdose::geometry {

struct RawMesh {
  std::vector<Vec3f> positions_m;                 // relative to frame_origin_m (see Mesh)
  std::array<double, 3> frame_origin_m{0, 0, 0};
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

// Stores world positions (double) in `raw` as float. A mesh farther from the world origin than its
// own size is first recentred on its bounding-box centre (kept in frame_origin_m, in double), so that
// float keeps the precision of the mesh's size rather than of its distance from the origin; a mesh
// within its own size of the origin keeps frame origin 0 (recentring would gain at most a factor 2).
// Set `raw.triangles` first: a triangle of non-zero area in double that collapses at float precision
// is an error naming `source` and the count (the mesh spans too many orders of magnitude for float).
Status set_world_positions(RawMesh& raw, std::span<const Vec3> world_m, const std::string& source);

// World position of vertex i (frame origin + local position, in double).
inline Vec3 world_position(const Mesh& mesh, std::size_t i) {
  return Vec3{mesh.frame_origin_m[0], mesh.frame_origin_m[1], mesh.frame_origin_m[2]} + Vec3(mesh.positions_m[i]);
}
inline Vec3 frame_origin(const Mesh& mesh) {
  return {mesh.frame_origin_m[0], mesh.frame_origin_m[1], mesh.frame_origin_m[2]};
}

// Recomputes normals and vertex areas from positions and triangles (after a transform). Normals are
// angle-weighted (Thuerrner and Wuethrich 1998): each triangle's unit normal counts by its corner angle
// at the vertex, so the normal does not depend on how a face is split into triangles (area weights
// made equivalent cube corners differ). A vertex whose weighted normals cancel (a sheet folded back
// on itself, a fin on a non-manifold edge) takes the normal of its largest-angle incident triangle.
void recompute_normals_and_areas(Mesh& mesh);

double total_area_m2(const Mesh& mesh);

// What orient_outward found and did, per connected component (triangles joined by shared edges).
struct OrientReport {
  std::size_t components = 0;
  std::size_t closed_components = 0;    // every edge shared by exactly two triangles, consistently wound
  std::size_t flipped_components = 0;   // closed with a negative signed volume: wound inwards, now flipped
  std::size_t open_components = 0;      // with a boundary, a non-manifold edge or inconsistent winding
  std::size_t inconsistent_edges = 0;   // edges two triangles traverse in the same direction
};

// Winds every closed component so that its signed volume is positive (normals point out: a body
// wound clockwise otherwise sees neither sky nor ground) and recomputes normals if it flipped any.
// Open components cannot be oriented by volume: they are counted, with the edges where neighbouring
// triangles disagree, for the caller to warn about.
OrientReport orient_outward(Mesh& mesh);

// Reverses the winding of every triangle (and so every normal).
void flip_winding(Mesh& mesh);

// Bounds in the mesh's local frame (add frame_origin for world bounds).
struct Bounds {
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  void add(Vec3 p);
  double diagonal() const { return length(hi - lo); }
};
Bounds bounds_of(const Mesh& mesh);

// Applies p' = rotation * p + offset to world positions and rotation to normals (rotation must be
// proper). A mesh with a frame origin moves its origin (rotated and offset, in double) and only
// rotates its local positions, so a translation never costs float precision.
void transform(Mesh& mesh, const Mat3& rotation, Vec3 offset);

// Appends `other`'s vertices and triangles to `into` (zones are merged by name); `other`'s positions
// are re-expressed in `into`'s frame.
void append(Mesh& into, const Mesh& other);

}  // namespace uvdose::geometry
