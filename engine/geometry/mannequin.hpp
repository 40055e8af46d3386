// The built-in parametric adult: smooth parts (ellipsoids, round cones) on a skeleton, joined by a
// smooth union and meshed once, in a rest pose, as one closed surface (surface nets on a grid); the
// interiors of joined parts are not meshed. Every posture is that mesh skinned to the posture's
// joint angles, so all postures of one height, build and resolution share vertices, triangles and
// zones (dose is summed per vertex across posture changes). Stands on z = 0 facing +y; lying
// postures rest on z = 0, head to +y.
//
// Skin that a posture presses into another part (the back of the thigh against the calf when
// kneeling, the belly fold when bending, the inner arm against the flank) stays in the mesh, inside
// the posed body: ray-traced visibility gives it about zero view factor and no direct light, which
// is right for skin in contact. The tests bound that buried fraction per posture.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"
#include "engine/geometry/mesh.hpp"
#include "engine/geometry/skinning.hpp"
#include "engine/geometry/vec3.hpp"

namespace uvdose::geometry {

enum class Posture { standing, walking, sitting, kneeling, bending, lying_supine, lying_prone, arms_raised };

Result<Posture> parse_posture(const std::string& name);
std::string_view to_string(Posture posture);
std::span<const Posture> all_postures();

// Named resolutions (target vertex counts) or a plain count: coarse 2000, medium 8000,
// standard 20000, fine 60000.
Result<int> parse_resolution(const std::string& text);

// The anatomical zones the mannequin labels, in the order of their indices in Mesh::zone_names.
std::span<const std::string> mannequin_zone_names();

struct MannequinOptions {
  Posture posture = Posture::standing;
  double height_m = 1.75;
  double build = 1.0;               // girth factor: 0.7 slim .. 1.5 heavy (radii and torso widths)
  int target_vertices = 20000;      // the mesh lands within about 15 % of it
  double seat_height_m = 0.45;      // sitting: top of the seat above the ground
  double trunk_flexion_deg = 75.0;  // bending: trunk angle from vertical (60-90 as in gardening)
  int threads = 0;                  // grid evaluation threads; 0: all
  bool rest_pose = false;           // the unposed rest mesh itself (arms abducted 30 deg); ignores posture
};

class Mannequin {
 public:
  // The rest mesh and skin weights are cached in-process per (height_m, build, target_vertices):
  // the postures of one body cost one meshing and a skinning pass each.
  static Result<Mannequin> build(const MannequinOptions& options);

  const Mesh& mesh() const& { return mesh_; }
  Mesh&& take_mesh() && { return std::move(mesh_); }
  // Signed distance (approximate away from the surface) of the smooth union of the posed parts: < 0 inside.
  double signed_distance_m(Vec3 p) const;
  double grid_spacing_m() const { return grid_spacing_m_; }

  // The skinning behind mesh(): the shared rest-pose mesh, its weights and this posture's bone
  // transforms (ground offset included), so mesh() positions == skin_positions(rest, weights, transforms).
  const Mesh& rest_mesh() const;
  const SkinWeights& skin_weights() const;
  std::span<const RigidTransform> bone_transforms() const { return bone_transforms_; }

 private:
  struct Model;
  struct Rig;
  static Result<std::shared_ptr<const Rig>> rig_for(const MannequinOptions& options);
  std::shared_ptr<const Model> model_;
  std::shared_ptr<const Rig> rig_;
  Mesh mesh_;
  std::vector<RigidTransform> bone_transforms_;
  double grid_spacing_m_ = 0;
};

// Shorthand: the mesh of Mannequin::build.
Result<Mesh> make_mannequin(const MannequinOptions& options);

}  // namespace uvdose::geometry
