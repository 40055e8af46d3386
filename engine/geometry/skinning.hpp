// Skinning: poses a rest-pose mesh by rigid bone transforms, each vertex bound to a few bones with
// weights, blended as dual quaternions (see skinning.cpp for why not linear blend skinning).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/geometry/mesh.hpp"
#include "engine/geometry/vec3.hpp"

namespace uvdose::geometry {

// p' = rotation * p + translation_m (rotation proper and orthonormal).
struct RigidTransform {
  Mat3 rotation;
  Vec3 translation_m;
  Vec3 apply(Vec3 p) const { return rotation * p + translation_m; }
};

// Up to kInfluences bones per vertex; unused slots carry weight 0. Weights of a vertex sum to 1.
struct SkinWeights {
  static constexpr int kInfluences = 4;
  std::vector<std::array<std::uint16_t, kInfluences>> bone;
  std::vector<std::array<float, kInfluences>> weight;

  std::size_t vertex_count() const { return bone.size(); }
};

// The rigid transform that vertex `vertex` follows: its bones' transforms blended as dual
// quaternions. Identity transforms give exactly the identity.
RigidTransform blended_transform(const SkinWeights& weights, std::size_t vertex, std::span<const RigidTransform> bones);

// Every rest position moved by its blended transform.
std::vector<Vec3f> skin_positions(std::span<const Vec3f> rest_positions_m, const SkinWeights& weights,
                                  std::span<const RigidTransform> bones);

}  // namespace uvdose::geometry
