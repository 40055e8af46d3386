// Dual-quaternion skinning (Kavan et al. 2008) of a rest-pose mesh (see skinning.hpp).
//
// Why dual quaternions rather than linear blend skinning: the mannequin's joints turn far from the
// rest pose (the shoulder by about 160 degrees when the arms are raised, hips and knees by 90 when
// sitting or kneeling). Linear blending averages rotation matrices, and the average of two rotations
// that far apart is close to singular: the skin of the blend zone collapses towards the joint axis
// and folds (the "candy wrapper" and collapsed elbow). Blending on the unit quaternions keeps every
// vertex rigidly rotated by an intermediate rotation, so the blend zone keeps its thickness; the
// price is a mild bulge on the inner side of a flexed joint, which lies in the contact region anyway.
#include "engine/geometry/skinning.hpp"

#include <cmath>

namespace uvdose::geometry {
namespace {

struct Quat {
  double w = 1, x = 0, y = 0, z = 0;
};
Quat operator*(const Quat& a, const Quat& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
Quat conj(const Quat& q) { return {q.w, -q.x, -q.y, -q.z}; }
double dot(const Quat& a, const Quat& b) { return a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z; }

// Shepperd's method: take the largest of the four squared components for numerical stability.
Quat quat_of(const Mat3& r) {
  const auto& m = r.m;
  const double tr = m[0][0] + m[1][1] + m[2][2];
  Quat q;
  if (tr >= m[0][0] && tr >= m[1][1] && tr >= m[2][2]) {
    const double s = 2 * std::sqrt(1 + tr);
    q = {0.25 * s, (m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s};
  } else if (m[0][0] >= m[1][1] && m[0][0] >= m[2][2]) {
    const double s = 2 * std::sqrt(1 + m[0][0] - m[1][1] - m[2][2]);
    q = {(m[2][1] - m[1][2]) / s, 0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s};
  } else if (m[1][1] >= m[2][2]) {
    const double s = 2 * std::sqrt(1 + m[1][1] - m[0][0] - m[2][2]);
    q = {(m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s};
  } else {
    const double s = 2 * std::sqrt(1 + m[2][2] - m[0][0] - m[1][1]);
    q = {(m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s};
  }
  return q;
}

// Rotation matrix of a unit quaternion, written so that (w, 0, 0, 0) gives exactly the identity
// whatever w's rounding: the rest pose must come back bit for bit.
Mat3 matrix_of(const Quat& q) {
  Mat3 r;
  const double xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
  const double xy = q.x * q.y, xz = q.x * q.z, yz = q.y * q.z, wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
  r.m[0][0] = 1 - 2 * (yy + zz);
  r.m[0][1] = 2 * (xy - wz);
  r.m[0][2] = 2 * (xz + wy);
  r.m[1][0] = 2 * (xy + wz);
  r.m[1][1] = 1 - 2 * (xx + zz);
  r.m[1][2] = 2 * (yz - wx);
  r.m[2][0] = 2 * (xz - wy);
  r.m[2][1] = 2 * (yz + wx);
  r.m[2][2] = 1 - 2 * (xx + yy);
  return r;
}

struct DualQuat {
  Quat real, dual;
};
DualQuat dual_quat_of(const RigidTransform& t) {
  const Quat real = quat_of(t.rotation);
  const Quat tq{0, t.translation_m.x, t.translation_m.y, t.translation_m.z};
  Quat dual = tq * real;
  dual = {0.5 * dual.w, 0.5 * dual.x, 0.5 * dual.y, 0.5 * dual.z};
  return {real, dual};
}

}  // namespace

RigidTransform blended_transform(const SkinWeights& weights, std::size_t vertex, std::span<const RigidTransform> bones) {
  const auto& bone = weights.bone[vertex];
  const auto& w = weights.weight[vertex];
  // The strongest influence fixes the hemisphere: q and -q are the same rotation, and blending
  // across hemispheres would take the long way round.
  int pivot = 0;
  for (int k = 1; k < SkinWeights::kInfluences; ++k)
    if (w[k] > w[pivot]) pivot = k;
  const Quat pivot_real = quat_of(bones[bone[pivot]].rotation);
  Quat real{0, 0, 0, 0}, dual{0, 0, 0, 0};
  for (int k = 0; k < SkinWeights::kInfluences; ++k) {
    if (w[k] <= 0) continue;
    const DualQuat dq = dual_quat_of(bones[bone[k]]);
    const double s = dot(dq.real, pivot_real) < 0 ? -double(w[k]) : double(w[k]);
    real = {real.w + s * dq.real.w, real.x + s * dq.real.x, real.y + s * dq.real.y, real.z + s * dq.real.z};
    dual = {dual.w + s * dq.dual.w, dual.x + s * dq.dual.x, dual.y + s * dq.dual.y, dual.z + s * dq.dual.z};
  }
  const double norm = std::sqrt(dot(real, real));
  real = {real.w / norm, real.x / norm, real.y / norm, real.z / norm};
  dual = {dual.w / norm, dual.x / norm, dual.y / norm, dual.z / norm};
  // Translation: the vector part of 2 dual conj(real) (exact zero for a pure rotation blend about the origin).
  const Quat t = dual * conj(real);
  return {matrix_of(real), {2 * t.x, 2 * t.y, 2 * t.z}};
}

std::vector<Vec3f> skin_positions(std::span<const Vec3f> rest_positions_m, const SkinWeights& weights,
                                  std::span<const RigidTransform> bones) {
  std::vector<Vec3f> out(rest_positions_m.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = blended_transform(weights, i, bones).apply(Vec3(rest_positions_m[i])).to_float();
  return out;
}

}  // namespace uvdose::geometry
