// Mesh files: PLY (ASCII and binary) and OBJ read through assimp into the engine frame (metres,
// Z up), with zones from OBJ groups or materials or a sidecar CSV; PLY written with colours and zones.
// Coordinates are read in double and a mesh far from the origin is recentred (Mesh::frame_origin_m)
// before float, so survey coordinates keep millimetres; a float loss that remains is an error.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "engine/geometry/mesh.hpp"

namespace uvdose::geometry {

enum class LengthUnit { m, dm, cm, mm };
enum class UpAxis { z, y };  // y: Y up and facing +Z (MakeHuman, glTF); mapped to Z up facing +y

Result<LengthUnit> parse_length_unit(const std::string& text);
Result<UpAxis> parse_up_axis(const std::string& text);
double metres_per(LengthUnit unit);

enum class ZoneSource {
  none,       // every vertex in zone "skin"
  groups,     // OBJ groups / objects (assimp node names)
  materials,  // OBJ materials
};

struct MeshLoadOptions {
  LengthUnit unit = LengthUnit::m;
  UpAxis up = UpAxis::z;
  ZoneSource zones = ZoneSource::groups;
  std::string zone_csv_path;              // sidecar `vertex_index,zone` (PLY only: its vertex order)
  std::vector<std::string> keep_groups;   // non-empty: keep only these groups (or materials)
  bool place_on_ground = false;           // translate so that the lowest vertex is at z = 0
  // false: closed components are wound outwards by signed volume (and said so in the log); open ones
  // whose neighbouring triangles disagree are warned about. true: the file's winding reversed, as is.
  bool flip_normals = false;
};

// Reads `path`; errors name the file (and the line of the sidecar CSV).
Result<Mesh> load_mesh(const std::string& path, const MeshLoadOptions& options = {});

struct PlyWriteOptions {
  std::span<const std::array<std::uint8_t, 3>> vertex_rgb;  // empty: no colour properties
  std::span<const double> vertex_quality;                   // empty: none (MeshLab's "quality")
  bool binary = true;
};

// Writes x y z nx ny nz [red green blue] [quality] zone; zone names go in `comment zone <i> <name>`.
// Positions are world coordinates: float, or double for a mesh with a frame origin (so they keep
// the precision load_mesh gave them).
Status write_ply(const Mesh& mesh, const std::string& path, const PlyWriteOptions& options = {});
// The same bytes into a stream (e.g. a std::ostringstream for an HTTP response).
Status write_ply(const Mesh& mesh, std::ostream& out, const PlyWriteOptions& options = {});

// Writes the sidecar `vertex_index,zone` CSV that load_mesh reads back.
Status write_zone_csv(const Mesh& mesh, const std::string& path);

}  // namespace uvdose::geometry
