// The hemisphere rays of the view factors: their starts, directions, sweep order and counts (see
// hemisphere_rays.hpp).
#include "engine/visibility/hemisphere_rays.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "engine/sky/sky_model.hpp"

namespace uvdose::visibility {

using geometry::Vec3;

void set_occlusion_ray(RTCRay& r, const Vec3& o, const Vec3& d, float tfar) {
  r.org_x = float(o.x);
  r.org_y = float(o.y);
  r.org_z = float(o.z);
  r.tnear = 0.0f;
  r.dir_x = float(d.x);
  r.dir_y = float(d.y);
  r.dir_z = float(d.z);
  r.time = 0.0f;
  r.tfar = tfar;
  r.mask = 0xffffffffu;
  r.id = 0;
  r.flags = 0;
}

RayStart ray_start(const geometry::Mesh& mesh, std::span<const geometry::Vec3f> origins, std::size_t v) {
  const double ground_z = -mesh.frame_origin_m[2];
  const Vec3 at(origins[v]);
  return {at, double(mesh.positions_m[v][2]) - ground_z, std::max(0.0, at.z - ground_z)};
}

float ground_distance(double height_m, const Vec3& d) {
  // The division is done for every ray and kept by a select: half the rays descend, at random, and
  // a branch on it is mispredicted half the time.
  const float down = float(height_m / -d.z);
  return d.z < 0 ? down : std::numeric_limits<float>::infinity();
}

HemisphereEstimate estimate_of(const HemisphereTally& t, const TangentFrame& frame, HorizonSplit split) {
  const std::uint32_t count = t.cast;
  if (split == HorizonSplit::exact) {
    // Post-stratification on the horizon: the cosine-weighted share of the directions that
    // rise is exactly (1 + n_z)/2 (the unobstructed tilted plane), so the rays only estimate
    // which fraction of each side is free. That takes the horizon's own sampling noise out
    // of every vertex (an unobstructed one becomes exact); a side that no ray sampled (its
    // share below about 1/N) is taken as free as the other.
    const double share_up = std::clamp((1.0 + frame.n.z) / 2.0, 0.0, 1.0);
    const std::uint32_t down = count - t.up;
    const double free_all = double(t.sky + t.ground) / count;
    const double free_up = t.up ? double(t.sky) / t.up : free_all, free_down = down ? double(t.ground) / down : free_all;
    HemisphereEstimate e;
    e.f_sky = float(share_up * free_up);
    // The exact sum is at most 1; rounding to float must not push it over.
    e.f_gnd = float(std::min((1.0 - share_up) * free_down, 1.0 - double(e.f_sky)));
    // The zenith moment the same way: the free plane's, times the cos(theta)-weighted free share of
    // the rising rays (an unobstructed vertex is exact). cos(theta) <= 1 makes M <= F_sky exactly;
    // the two ratio estimates may cross by noise, so M is held under F_sky (a0 + a1 M stays >= 0).
    const double moment_free = sky::free_plane_zenith_moment(frame.n.z);
    const double free_up_z = t.up_z > 0 ? t.sky_z / t.up_z : free_up;
    e.moment = std::min(float(moment_free * free_up_z), e.f_sky);
    return e;
  }
  return {float(double(t.sky) / count), float(double(t.ground) / count), float(t.sky_z / count)};
}

HemisphereVertex hemisphere_vertex(const geometry::Mesh& mesh, std::span<const geometry::Vec3f> origins, std::size_t v,
                                   std::uint32_t salt) {
  // XOR with the salt is a bijection of the vertex inputs: within a run every vertex keeps its own seeds.
  const std::uint32_t seed0 = hash32((std::uint32_t(v) * 2u + 0x9e3779b9u) ^ salt), seed1 = hash32(seed0 ^ 0x85ebca6bu);
  return {ray_start(mesh, origins, v), TangentFrame(Vec3(mesh.normals[v])), seed0, seed1};
}

SobolTable::SobolTable(std::uint32_t count) : reversed0(count), reversed1(count) {
  for (std::uint32_t i = 0; i < count; ++i) reversed0[i] = i, reversed1[i] = reverse_bits(sobol_dimension1(i));
}

std::uint32_t HemisphereRayWriter::write(const HemisphereVertex& vertex, std::uint32_t first, std::uint32_t m,
                                         RTCRay* rays, float* dir_z, HemisphereTally& tally, std::uint32_t ground_end) {
  // A counting sort by sweep cell; only counts are kept, so the order changes no count (and the
  // sums are taken in a fixed order: up_z in sequence order, sky_z in sweep order).
  std::fill(cell_count_.begin(), cell_count_.end(), 0u);
  const TangentFrame& frame = vertex.frame;
  std::uint32_t kept = 0;
  for (std::uint32_t j = 0; j < m; ++j) {
    const std::uint32_t i = first + j;
    float x, y, z;
    concentric_cosine_direction(to_unit_float(owen_scramble_reversed(sobol_.reversed0[i], vertex.seed0)),
                                to_unit_float(owen_scramble_reversed(sobol_.reversed1[i], vertex.seed1)), x, y, z);
    // The frame's tangent is horizontal (t.z = 0), so this is float(to_world(x, y, z).z) to the
    // bit: the side below is the one the tally counts. Written always, kept or not by the count
    // (no branch on a coin toss).
    const bool keep = i < ground_end || float(frame.b.z * y + frame.n.z * z) >= 0;
    local_[kept] = {x, y, z};
    const int cx = std::clamp(int((x + 1.0f) * (kSweep / 2.0f)), 0, kSweep - 1);
    const int cy = std::clamp(int((y + 1.0f) * (kSweep / 2.0f)), 0, kSweep - 1);
    cell_[kept] = std::uint16_t(cy * kSweep + (cy % 2 ? kSweep - 1 - cx : cx));
    cell_count_[cell_[kept]] += keep;
    kept += keep;
  }
  std::uint32_t start = 0;
  for (auto& c : cell_count_) start += std::exchange(c, start);
  for (std::uint32_t j = 0; j < kept; ++j) {
    const std::uint32_t k = cell_count_[cell_[j]]++;
    const Vec3 d = frame.to_world(local_[j][0], local_[j][1], local_[j][2]);
    set_occlusion_ray(rays[k], vertex.start.at, d, ground_distance(vertex.start.height_m, d));
    dir_z[k] = float(d.z);
    const bool up = dir_z[k] >= 0;
    tally.up += up;
    tally.up_z += up ? double(dir_z[k]) : 0.0;  // + 0.0 leaves a sum >= +0 as it is
  }
  tally.cast += kept;
  return kept;
}

void count_outcomes(const RTCRay* rays, const float* dir_z, std::uint32_t m, HemisphereTally& tally) {
  // Selects, not branches (an outcome is a coin toss at a partly blocked vertex); + 0.0 leaves a
  // sum >= +0 as it is, so the bits are those of skipping.
  for (std::uint32_t j = 0; j < m; ++j) {
    const bool free = rays[j].tfar != -std::numeric_limits<float>::infinity(), up = dir_z[j] >= 0;
    tally.ground += free && !up;
    tally.sky += free && up;
    tally.sky_z += free && up ? double(dir_z[j]) : 0.0;
  }
}

}  // namespace uvdose::visibility
