// Geometry of the occluders a profile names (visibility::Occluder): a cap or wide-brimmed hat fitted
// to the head found from the body's zones, a parasol, a wall, or any mesh file.
#pragma once

#include <vector>

#include "common/result.hpp"
#include "engine/visibility/occluder.hpp"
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

// The occluder as a mesh: hats in the body frame (fitted to `head`), the others in the world frame.
Result<geometry::Mesh> occluder_mesh(const visibility::Occluder& occluder, const HeadFrame& head);

}  // namespace uvdose::visibility
