// Dual-quaternion skinning: one bone is followed exactly, blends of rotations about a shared joint
// stay rigid (no collapse towards the joint, as linear blending would give), and blends take the
// short way round when the two quaternions lie in opposite hemispheres.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "engine/geometry/skinning.hpp"

namespace uvdose::geometry {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

RigidTransform rotation_about(Vec3 pivot, const Mat3& r) { return {r, pivot - r * pivot}; }

SkinWeights one_vertex(std::uint16_t b0, float w0, std::uint16_t b1, float w1) {
  SkinWeights w;
  w.bone = {{b0, b1, 0, 0}};
  w.weight = {{w0, w1, 0, 0}};
  return w;
}

TEST(Skinning, ASingleBoneIsFollowedExactly) {
  const std::vector<RigidTransform> bones = {{}, {Mat3::rotation(0, 40 * kDeg) * Mat3::rotation(2, -75 * kDeg), {0.3, -1.2, 0.8}}};
  const auto t = blended_transform(one_vertex(1, 1.0f, 0, 0.0f), 0, bones);
  const Vec3 p{0.1, 0.2, 1.4};
  const Vec3 expected = bones[1].apply(p), got = t.apply(p);
  EXPECT_NEAR(length(got - expected), 0.0, 1e-12);
}

TEST(Skinning, HalfwayBetweenTwoRotationsAboutAJointIsTheHalfRotationWithoutShrinking) {
  const Vec3 joint{0, 0, 1};
  const std::vector<RigidTransform> bones = {{}, rotation_about(joint, Mat3::rotation(0, 120 * kDeg))};
  const auto t = blended_transform(one_vertex(0, 0.5f, 1, 0.5f), 0, bones);
  const Vec3 p = joint + Vec3{0, 0, -0.3};  // 0.3 m down the limb
  const Vec3 expected = joint + Mat3::rotation(0, 60 * kDeg) * Vec3{0, 0, -0.3};
  EXPECT_NEAR(length(t.apply(p) - expected), 0.0, 1e-9);
  // Linear blending would put it at 0.3 cos(60 deg) = 0.15 m from the joint.
  EXPECT_NEAR(length(t.apply(p) - joint), 0.3, 1e-9);
}

TEST(Skinning, BlendsTakeTheShortWayRound) {
  // +170 and -170 degrees about z: the halfway rotation is 180 degrees, not 0.
  const std::vector<RigidTransform> bones = {{Mat3::rotation(2, 170 * kDeg), {}}, {Mat3::rotation(2, -170 * kDeg), {}}};
  const auto t = blended_transform(one_vertex(0, 0.5f, 1, 0.5f), 0, bones);
  const Vec3 got = t.apply({1, 0, 0});
  EXPECT_NEAR(got.x, -1.0, 1e-9);
  EXPECT_NEAR(got.y, 0.0, 1e-9);
}

TEST(Skinning, IdentityBonesLeavePositionsBitForBit) {
  SkinWeights w = one_vertex(0, 0.3f, 1, 0.7f);
  w.bone.push_back({1, 2, 0, 0});
  w.weight.push_back({0.1f, 0.2f, 0.7f, 0.0f});
  const std::vector<Vec3f> rest = {{0.123456f, -1.5f, 0.75f}, {3.3f, 0.0001f, -2.0f}};
  const std::vector<RigidTransform> identity(3);
  EXPECT_TRUE(skin_positions(rest, w, identity) == rest);
}

}  // namespace
}  // namespace uvdose::geometry
