// Geometry of the occluders a profile names (exposure::Occluder): a cap or wide-brimmed hat fitted
// to the head found from the body's zones, a parasol, a wall, or any mesh file.
#pragma once

#include <vector>

#include "engine/common/result.hpp"
#include "engine/exposure/posed_body.hpp"
#include "engine/geometry/mesh.hpp"
#include "engine/geometry/vec3.hpp"

namespace uvdose::visibility {

// Where the head is: from the head zones (head_top, forehead, nose, ...) when the mesh has them,
// else the top eighth of the body, upright and facing +y.
struct HeadFrame {
  geometry::Vec3 centre, up, forward;
  double radius_m = 0;  // horizontal half-width of the skull
  double top_m = 0;     // from the centre to the crown along `up`
};
HeadFrame find_head(const geometry::Mesh& body);

inline bool is_world_fixed(exposure::Occluder::Kind k) {
  return k == exposure::Occluder::Kind::parasol || k == exposure::Occluder::Kind::wall ||
         k == exposure::Occluder::Kind::mesh_file;
}

// The occluder as a mesh: hats in the body frame (fitted to `head`), the others in the world frame.
Result<geometry::Mesh> occluder_mesh(const exposure::Occluder& occluder, const HeadFrame& head);

}  // namespace uvdose::visibility
