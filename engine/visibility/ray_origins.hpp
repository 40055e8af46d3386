// Where each vertex's rays start: off the surface along the vertex normal by a few float ULPs of
// the vertex's own magnitude, after Waechter and Binder ("A Fast and Robust Method for Avoiding
// Self-Intersection", Ray Tracing Gems, ch. 6). The offset follows the float spacing where the
// vertex is, never the scene's size or its distance from the world origin (meshes far away are
// recentred first: Mesh::frame_origin_m), so a groove, a fold or a lap keeps its rays inside.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/geometry/mesh.hpp"

namespace uvdose::visibility {

// Float spacings (ULPs) of the vertex magnitude each origin lies off its vertex. Embree's
// ray-triangle test rounds at a few ULPs of the vertex coordinates relative to the ray origin; 32
// keeps every convex oracle free of self-occlusion (tests/engine/visibility) while a 1 mm gap at
// 1 m from the frame origin is still 250 offsets wide.
inline constexpr int kRayOriginUlps = 32;
// Part of the view-factor cache key: bumped whenever the origins a mesh gets change.
inline constexpr std::uint32_t kRayOriginVersion = 2;

// The offset distance of vertex i: kRayOriginUlps x the float spacing at max(|x|, |y|, |z|, longest
// incident edge). The edge term covers a vertex near the frame origin whose triangles reach far out.
std::vector<double> ray_offsets_m(const geometry::Mesh& mesh);

// One origin per vertex in the mesh's local frame (float, as Embree takes it), each at least half
// its offset above the vertex along the normal after rounding to float.
std::vector<geometry::Vec3f> ray_origins(const geometry::Mesh& mesh);

}  // namespace uvdose::visibility
