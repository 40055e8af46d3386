// Triangle mesh of a body or an occluder in the engine's frame: metres, Z up, x east, y north.
// A body mesh stands on z = 0 and faces +y (north) at bearing 0; per-vertex data carry zones.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace uvdose::geometry {

using Vec3f = std::array<float, 3>;

struct Mesh {
  std::vector<Vec3f> positions_m;                  // one per vertex
  std::vector<Vec3f> normals;                      // unit, area-weighted, one per vertex
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<double> vertex_area_m2;              // a third of each adjacent triangle
  std::vector<std::uint16_t> vertex_zone;          // index into zone_names, one per vertex
  std::vector<std::string> zone_names;             // anatomical zones ("forehead", "nose", ...)

  std::size_t vertex_count() const { return positions_m.size(); }
};

}  // namespace uvdose::geometry
