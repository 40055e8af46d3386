// Triangle mesh of a body or an occluder in the engine's frame: metres, Z up, x east, y north.
// A body mesh stands on z = 0 and faces +y (north) at bearing 0; per-vertex data carry zones.
// Positions are float (what Embree takes) relative to a double-precision frame origin, so that a
// mesh far from the world origin (survey coordinates, a scene translated by kilometres) keeps the
// precision of its own size: world position = frame_origin_m + positions_m[i].
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace uvdose::geometry {

using Vec3f = std::array<float, 3>;

struct Mesh {
  std::vector<Vec3f> positions_m;                  // one per vertex, relative to frame_origin_m
  std::array<double, 3> frame_origin_m{0, 0, 0};   // world position of the local origin (0 for most meshes)
  std::vector<Vec3f> normals;                      // unit, angle-weighted, one per vertex
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<double> vertex_area_m2;              // a third of each adjacent triangle
  std::vector<std::uint16_t> vertex_zone;          // index into zone_names, one per vertex
  std::vector<std::string> zone_names;             // anatomical zones ("forehead", "nose", ...)

  std::size_t vertex_count() const { return positions_m.size(); }
};

}  // namespace uvdose::geometry
