// The hemisphere rays of the view factors, one vertex at a time: where they start, which directions
// they take and in what order, and how their outcomes count. Casting them is the caller's: the
// view factors (view_factors.cpp) and the benchmark of the casts (bench/bench_view_factor_casts.cpp).
#pragma once

#include <embree3/rtcore.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/geometry/mesh.hpp"
#include "engine/geometry/vec3.hpp"
#include "engine/visibility/sampling.hpp"
#include "engine/visibility/view_factors.hpp"

namespace uvdose::visibility {

// The most rays produced at once for one vertex: one serpentine sweep over the disk orders them.
inline constexpr std::size_t kHemisphereBatch = 256;

// An occlusion ray from o along d, up to tfar, active in every mask.
void set_occlusion_ray(RTCRay& r, const geometry::Vec3& o, const geometry::Vec3& d, float tfar);

// Where a vertex's rays start, in the mesh frame, and how high above the world's ground it is.
struct RayStart {
  geometry::Vec3 at;       // the offset origin (exact float values)
  double vertex_height_m;  // world z of the vertex itself: < 0 is under the ground
  double height_m;         // world z of the origin, clamped at 0 (an on-ground vertex's origin may dip a few ULPs)
};
RayStart ray_start(const geometry::Mesh& mesh, std::span<const geometry::Vec3f> origins, std::size_t v);

// Distance to the ground plane along d from an origin at height h, infinite for rays that do not descend.
float ground_distance(double height_m, const geometry::Vec3& d);

// A vertex's ray counts so far; integers and sums taken in a fixed order, so the same rays give the same bits.
struct HemisphereTally {
  std::uint32_t cast = 0, up = 0, sky = 0, ground = 0;
  double up_z = 0, sky_z = 0;  // sums of cos(theta) over the rising rays, and over the free ones
};

struct HemisphereEstimate {
  float f_sky, f_gnd, moment;
};

// How a tally becomes factors (view_factors.hpp: HorizonSplit).
HemisphereEstimate estimate_of(const HemisphereTally& t, const TangentFrame& frame, HorizonSplit split);

// What a vertex's directions depend on: its start, its frame and the seeds of its scramble.
struct HemisphereVertex {
  RayStart start;
  TangentFrame frame;
  std::uint32_t seed0, seed1;
};
// `salt`: scramble_salt(SkySampling::scramble_seed), 0 for seed 0 (the sampler's own scrambles).
HemisphereVertex hemisphere_vertex(const geometry::Mesh& mesh, std::span<const geometry::Vec3f> origins, std::size_t v,
                                   std::uint32_t salt = 0);

// The two Sobol coordinates of the indices [0, count), bit-reversed as the Owen scramble takes them
// (the first dimension's reversed is the index itself), shared by all vertices (each scrambles them
// with its own seeds): building them per ray was a third of the time of a view-factor pass.
struct SobolTable {
  std::vector<std::uint32_t> reversed0, reversed1;
  explicit SobolTable(std::uint32_t count);
};

// Writes one vertex's rays; one per thread (it keeps the sweep's scratch).
class HemisphereRayWriter {
 public:
  explicit HemisphereRayWriter(const SobolTable& sobol) : sobol_(sobol) {}

  // The directions [first, first + m) of the vertex's sequence (m <= kHemisphereBatch) as rays
  // rays[0, w), in the order of a serpentine sweep over the disk (not in sequence order, which jumps
  // across the hemisphere: neighbouring rays then visit the same BVH nodes), their world z in
  // dir_z[0, w); counts the written ones into `tally` (cast, up, up_z) and returns w. A descending
  // direction of index >= `ground_end` is left out (SkySampling::ground_directions: the ground side
  // takes only a prefix of the sequence); the rays written are those, and in the order, that an
  // unlimited ground would write, less the ones left out.
  std::uint32_t write(const HemisphereVertex& vertex, std::uint32_t first, std::uint32_t m, RTCRay* rays, float* dir_z,
                      HemisphereTally& tally, std::uint32_t ground_end = UINT32_MAX);

 private:
  const SobolTable& sobol_;
  static constexpr int kSweep = 16;  // cells per side of the disk grid that orders a batch
  std::array<std::array<float, 3>, kHemisphereBatch> local_{};
  std::array<std::uint16_t, kHemisphereBatch> cell_{};
  std::array<std::uint32_t, kSweep * kSweep> cell_count_{};
};

// Counts the outcomes of m cast rays (an occluded ray has tfar = -inf) into `tally` (sky, ground,
// sky_z), in index order: a cast that leaves the same rays occluded gives the same bits.
void count_outcomes(const RTCRay* rays, const float* dir_z, std::uint32_t m, HemisphereTally& tally);

}  // namespace uvdose::visibility
