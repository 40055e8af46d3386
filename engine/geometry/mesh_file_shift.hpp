// Double-precision pass over a mesh file before assimp reads it: assimp stores coordinates in float,
// so survey coordinates (Swiss LV95: 2.6e6 m, where float resolves 0.25 m) would be rounded before
// any recentring could help. This pass reads the vertex coordinates of OBJ and PLY (ASCII, binary
// little-endian double) in double and writes them back minus their bounding-box centre.
#pragma once

#include <array>
#include <string>

#include "common/result.hpp"

namespace uvdose::geometry {

struct ShiftedMeshFile {
  std::string bytes;                     // the file as assimp should read it
  std::array<double, 3> centre{0, 0, 0}; // subtracted from every vertex (file units and axes)
  // true: assimp's float values lose nothing the file holds (shifted here, or already float in a
  // binary PLY). false: a variant this pass does not rewrite, read by assimp as it is.
  bool exact_in_float = false;
};

// Reads `path`; shifts only when the vertices lie farther from the origin than the mesh's own size
// (nearer, float already keeps the precision of the size). Errors name the file and line.
Result<ShiftedMeshFile> shift_mesh_file(const std::string& path);

}  // namespace uvdose::geometry
